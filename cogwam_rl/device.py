"""Where a model runs: ``device=`` of ``pretrain``, ``validate``, ``evaluate``, ``quickstart`` and ``bench
train``, checked before any work.

Every random draw of those commands stays on a CPU ``torch.Generator`` and is moved to the device
afterwards, so that a seed gives the same batches, noise and scheduled-sampling rows on any device, and a
run checkpointed on one device resumes on another.
"""

from __future__ import annotations

import torch


def resolve_device(name: str | torch.device) -> torch.device:
    """``name`` as a ``torch.device`` that this torch build can use now.

    Args:
        name: ``"cpu"``, ``"cuda"``, ``"cuda:<i>"`` or ``"mps"`` (or a ``torch.device``).

    Raises:
        ValueError: naming the device when it is not a device name, or when this machine cannot use it
            (no CUDA, a CUDA index beyond the visible GPUs, no MPS).
    """
    try:
        device = torch.device(name)
    except (RuntimeError, TypeError) as err:
        raise ValueError(
            f"device={name!r} is not a device name (use cpu, cuda, cuda:<i> or mps): {err}"
        ) from None
    if device.type == "cpu":
        return device
    if device.type == "cuda":
        if not torch.cuda.is_available():
            build = f"built with CUDA {torch.version.cuda}" if torch.version.cuda else "a CPU-only build"
            raise ValueError(
                f"device={name!r}: no CUDA GPU is usable here (torch {torch.__version__}, {build})"
            )
        count = torch.cuda.device_count()
        if device.index is not None and device.index >= count:
            raise ValueError(
                f"device={name!r}: only {count} CUDA device(s) are visible (cuda:0..cuda:{count - 1})"
            )
        return device
    if device.type == "mps":
        if not torch.backends.mps.is_available():
            raise ValueError(f"device={name!r}: MPS is not available on this machine")
        return device
    raise ValueError(
        f"device={name!r}: unsupported device type {device.type!r} (use cpu, cuda, cuda:<i> or mps)"
    )


def module_device(module: torch.nn.Module) -> torch.device:
    """The device of a module's first parameter (CPU for a module without parameters)."""
    param = next(module.parameters(), None)
    return param.device if param is not None else torch.device("cpu")
