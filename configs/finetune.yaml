# cogwam-rl finetune: closed-loop fine-tuning from a pretrained checkpoint.
# algo=ppo_gate (schema cogwam_rl.algos.ppo_gate.PPOGateConfig) | sb3 (cogwam_rl.algos.sb3_gate.SB3GateConfig)
defaults:
  - algo: ppo_gate
  - _self_
name: ${algo.name}      # out defaults to runs/<name>
checkpoint: ""          # required: the pretrained run or checkpoint folder (e.g. results/suite_tiny_v3_sep_seed0)
tasks: [sequence_press, handover, stack, fill_box, drawer]
variant: std
max_steps: 0            # control-step limit of an episode (0 = the task's)
out: ""
seed: 0
threads: 2              # one process on 2 cores
logger: csv             # csv | tensorboard | wandb | "" (none)
resume: false
noise_scale: 1.0        # flow-matching start noise in the collected rollouts (0 = deterministic chunks)
