"""Hydra-style configuration: YAML files in ``configs/`` composed with ``key=value`` overrides and
checked against a dataclass schema, so a typo or a wrong type fails at compose time with a message
that names it. Library code receives the dataclass, never a raw ``DictConfig``."""

from __future__ import annotations

import dataclasses
import re
from importlib import resources
from pathlib import Path
from typing import Any, TypeVar

T = TypeVar("T")


class ConfigError(ValueError):
    """A config could not be composed (unknown key, wrong type, malformed override)."""


def config_dir() -> Path:
    """The installed ``configs/`` folder (``cogwam_rl.configs``)."""
    return Path(str(resources.files("cogwam_rl.configs")))


def field_names(schema: type) -> list[str]:
    return [f.name for f in dataclasses.fields(schema)]


def compose(name: str, overrides: list[str], schema: type[T]) -> T:
    """Composes ``configs/<name>.yaml`` with ``overrides`` and returns an instance of ``schema``.

    Args:
        name: config name (file stem under ``configs/``).
        overrides: Hydra override strings, e.g. ``["size=128", "tasks=[handover]"]``.
        schema: the dataclass the config must match.

    Raises:
        ConfigError: naming the offending override or key, and listing the valid keys.
    """
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir
    from hydra.errors import HydraException
    from omegaconf import OmegaConf
    from omegaconf.errors import OmegaConfBaseException

    folder = config_dir()
    if not (folder / f"{name}.yaml").is_file():
        known = sorted(p.stem for p in folder.glob("*.yaml"))
        raise ConfigError(f"no config named {name!r} in {folder}; known: {', '.join(known)}")
    for item in overrides:
        if "=" not in item:
            raise ConfigError(
                f"override {item!r} is not key=value; valid keys: {', '.join(field_names(schema))}"
            )
    try:
        with initialize_config_dir(config_dir=str(folder), version_base="1.3", job_name=f"cogwam-rl-{name}"):
            cfg = hydra_compose(config_name=name, overrides=list(overrides))
    except HydraException as err:
        msg = str(err).splitlines()[0]
        match = re.match(r"Could not override '([^']+)'", msg)
        if match:
            msg = f"unknown key {match.group(1)!r}"
        raise ConfigError(f"{name}: {msg}; valid keys: {', '.join(field_names(schema))}") from None
    try:
        merged = OmegaConf.merge(OmegaConf.structured(schema), cfg)
        return OmegaConf.to_object(merged)  # type: ignore[return-value]
    except OmegaConfBaseException as err:
        msg = str(err).splitlines()[0]
        raise ConfigError(f"{name}: {msg}; valid keys: {', '.join(field_names(schema))}") from None


def to_yaml(cfg: Any) -> str:
    from omegaconf import OmegaConf

    return OmegaConf.to_yaml(OmegaConf.structured(cfg))
