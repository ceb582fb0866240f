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
    overrides = [_force(item, schema, folder) for item in overrides]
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


def _schema_has(schema: type, dotted: str) -> bool:
    """Whether ``a.b.c`` names a field of the (nested) dataclass ``schema``."""
    node: Any = schema
    for part in dotted.split("."):
        if not dataclasses.is_dataclass(node):
            return False
        fields = {f.name: f for f in dataclasses.fields(node)}
        if part not in fields:
            return False
        node = fields[part].type
        if isinstance(node, str):  # postponed annotations: resolve through the default value
            default = (
                fields[part].default_factory
                if fields[part].default_factory is not dataclasses.MISSING
                else None
            )
            node = type(default()) if default is not None else None
    return True


def _force(item: str, schema: type, folder: Path) -> str:
    """``key=value`` -> ``++key=value`` for a schema field the YAML file leaves out (e.g.
    ``model.semantic=false`` when ``configs/model/small.yaml`` only lists sizes), so that every schema
    field can be overridden. Config-group choices (``model=tiny``) and prefixed overrides stay as they are."""
    key = item.split("=", 1)[0]
    if key[:1] in "+~" or (("." not in key) and (folder / key).is_dir()):
        return item
    return f"++{item}" if _schema_has(schema, key) else item


def to_yaml(cfg: Any) -> str:
    from omegaconf import OmegaConf

    return OmegaConf.to_yaml(OmegaConf.structured(cfg))
