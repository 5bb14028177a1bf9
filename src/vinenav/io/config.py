"""Typed, validated configuration (STYLE.md §5).

Every component has one :class:`ConfigModel` subclass: the only home of its
defaults. Each field carries a description with unit, range and thesis section.
Unknown keys, wrong types and non-finite numbers are a :class:`ConfigError` whose
message is one line naming the file, the key and what is wrong — never a silent fix.

``params_table(Model)`` renders the README's parameter table from the model, so the
documentation cannot drift from the code.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any, TypeVar

import yaml
from pydantic import BaseModel, ConfigDict, ValidationError

from vinenav.core.errors import VinenavError, one_line

M = TypeVar("M", bound="ConfigModel")


class ConfigError(VinenavError):
    """A configuration value or file is invalid; the message is always one line."""

    def __init__(self, message: str) -> None:
        super().__init__(one_line(message))


class ConfigModel(BaseModel):
    """Base of every config: frozen, no unknown keys, no NaN or infinity."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


def _format_validation_error(err: ValidationError, source: str) -> str:
    first = err.errors()[0]
    key = ".".join(str(part) for part in first["loc"]) or "<root>"
    msg = first["msg"]
    if first["type"] == "extra_forbidden":
        msg = "unknown key"
    more = len(err.errors()) - 1
    tail = f" (and {more} more problem{'s' if more > 1 else ''})" if more else ""
    return f"{source}: {key}: {msg}{tail}"


def parse_config(model: type[M], data: Mapping[str, Any] | None, *, source: str = "config") -> M:
    """Validate a mapping into ``model``; errors name ``source`` and the key."""
    if data is None:
        data = {}
    if not isinstance(data, Mapping):
        raise ConfigError(
            f"{source}: expected a mapping at the top level, got {type(data).__name__}"
        )
    try:
        return model.model_validate(dict(data))
    except ValidationError as err:
        raise ConfigError(_format_validation_error(err, source)) from err


def load_yaml(path: str | Path) -> Any:
    """Read a YAML file; I/O and syntax problems become a one-line :class:`ConfigError`."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as err:
        raise ConfigError(f"{p}: cannot read file: {err.strerror or err}") from err
    except UnicodeDecodeError as err:
        raise ConfigError(
            f"{p}: not UTF-8 text (byte {err.object[err.start]:#04x} at offset {err.start})"
        ) from err
    try:
        return yaml.safe_load(text)
    except RecursionError as err:  # PyYAML composes nested collections recursively
        raise ConfigError(f"{p}: invalid YAML: collections nested too deep") from err
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f" line {mark.line + 1}" if mark is not None else ""
        problem = getattr(err, "problem", None) or str(err).splitlines()[0]
        raise ConfigError(f"{p}:{where}: invalid YAML: {problem}") from err


def load_config(model: type[M], path: str | Path) -> M:
    """Load and validate a YAML file into ``model``."""
    return parse_config(model, load_yaml(path), source=str(path))


def params_table(model: type[ConfigModel], *, prefix: str = "") -> str:
    """A markdown table (name, default, description) of ``model``'s fields, nested flattened.

    Defaults are read from an instance (``model()``), so a nested config whose
    parent gives it other defaults than its own class (the navigator's global
    costmap) shows the values a user actually gets.
    """
    rows = ["| parameter | default | description |", "| --- | --- | --- |"]
    rows.extend(_rows(model(), prefix))
    return "\n".join(rows)


def _rows(instance: ConfigModel, prefix: str) -> list[str]:
    out: list[str] = []
    for name, field in type(instance).model_fields.items():
        value = getattr(instance, name)
        full = f"{prefix}{name}"
        if isinstance(value, ConfigModel):
            out.extend(_rows(value, f"{full}."))
            continue
        default = value.model_dump() if isinstance(value, BaseModel) else value
        desc = (field.description or "").replace("|", "\\|")
        out.append(f"| `{full}` | `{default!r}` | {desc} |")
    return out
