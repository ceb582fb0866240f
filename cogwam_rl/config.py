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
    import yaml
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
    groups = _default_groups(folder / f"{name}.yaml")
    # A plain field named like a config folder (quickstart's ``model``) would read as a group choice.
    direct = [i for i in overrides if (k := i.split("=", 1)[0]) not in groups and (folder / k).is_dir()]
    overrides = [_force(item, schema, groups) for item in overrides if item not in direct]
    try:
        with initialize_config_dir(config_dir=str(folder), version_base="1.3", job_name=f"cogwam-rl-{name}"):
            cfg = hydra_compose(config_name=name, overrides=list(overrides))
    except HydraException as err:
        msg = str(err).splitlines()[0]
        match = re.match(r"Could not override '([^']+)'", msg)
        if match:
            msg = f"unknown key {match.group(1)!r}"
        raise ConfigError(f"{name}: {msg}; valid keys: {', '.join(field_names(schema))}") from None
    for item in direct:
        key, value = item.split("=", 1)
        OmegaConf.update(cfg, key, yaml.safe_load(value), force_add=True)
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


def _default_groups(path: Path) -> set[str]:
    """The config groups a YAML file's ``defaults`` list selects (``model``, ``experiment`` ...)."""
    import yaml

    defaults = (yaml.safe_load(path.read_text()) or {}).get("defaults", [])
    return {k.lstrip("+") for entry in defaults if isinstance(entry, dict) for k in entry}


def _force(item: str, schema: type, groups: set[str]) -> str:
    """``key=value`` -> ``++key=value`` for a schema field the YAML file leaves out (e.g.
    ``model.semantic=false`` when ``configs/model/small.yaml`` only lists sizes), so that every schema
    field can be overridden. Choices of the config's own groups (``pretrain``'s ``model=tiny``) and
    prefixed overrides stay as they are; where ``model`` is a plain field (``quickstart``) it is set."""
    key = item.split("=", 1)[0]
    if key[:1] in "+~" or key in groups:
        return item
    return f"++{item}" if _schema_has(schema, key) else item


def to_yaml(cfg: Any) -> str:
    from omegaconf import OmegaConf

    return OmegaConf.to_yaml(OmegaConf.structured(cfg))
