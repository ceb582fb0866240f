"""cogwam-rl: closed-loop fine-tuning of CogWAM-style semantic-state robot policies with TorchRL."""

__version__ = "0.1.0"
