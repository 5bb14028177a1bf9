"""String → value converters for port values, following BT.CPP's ``convertFromString``.

Literal port values in the XML are converted once, at load time, by the port's
declared type; string values found on the blackboard are converted when read (as
BT.CPP does). Built-in types: ``bool`` (``true``/``false``/``1``/``0``, any case of
the words), ``int``, ``float``, ``str``, and ``list[float]`` / ``list[int]`` /
``list[str]`` written ``;``-separated. Other types get a converter through
:meth:`vinenav.bt.registry.NodeRegistry.register_converter`.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Mapping
from types import MappingProxyType
from typing import Any

#: A converter turns the text of a port value into a typed value, raising ValueError.
Converter = Callable[[str], Any]

_INT_RE = re.compile(r"[-+]?[0-9]+")
_TRUE = frozenset({"true", "True", "TRUE", "1"})
_FALSE = frozenset({"false", "False", "FALSE", "0"})


def parse_bool(text: str) -> bool:
    """BT.CPP booleans: ``true``/``false`` (lower, title or upper case), ``1``/``0``."""
    value = text.strip()
    if value in _TRUE:
        return True
    if value in _FALSE:
        return False
    raise ValueError(f"{text!r} is not a bool (true/false/1/0)")


def parse_int(text: str) -> int:
    """A decimal integer."""
    value = text.strip()
    if not _INT_RE.fullmatch(value):
        raise ValueError(f"{text!r} is not an integer")
    return int(value)


def parse_float(text: str) -> float:
    """A finite decimal number."""
    try:
        value = float(text.strip())
    except ValueError as err:
        raise ValueError(f"{text!r} is not a number") from err
    if not math.isfinite(value):
        raise ValueError(f"{text!r} is not a finite number")
    return value


def parse_str(text: str) -> str:
    """Strings are taken as written."""
    return text


def _split(text: str) -> list[str]:
    stripped = text.strip()
    if not stripped:
        return []
    return [part for part in (p.strip() for p in stripped.split(";")) if part]


def parse_float_list(text: str) -> list[float]:
    """``"1.0;2.5;-3"`` → ``[1.0, 2.5, -3.0]`` (BT.CPP ``std::vector<double>``)."""
    return [parse_float(part) for part in _split(text)]


def parse_int_list(text: str) -> list[int]:
    """``"1;2;3"`` → ``[1, 2, 3]``."""
    return [parse_int(part) for part in _split(text)]


def parse_str_list(text: str) -> list[str]:
    """``"a;b"`` → ``["a", "b"]``."""
    return _split(text)


#: The converters every registry starts with (read-only; registries copy it).
BUILTIN_CONVERTERS: Mapping[Any, Converter] = MappingProxyType(
    {
        bool: parse_bool,
        int: parse_int,
        float: parse_float,
        str: parse_str,
        list[float]: parse_float_list,
        list[int]: parse_int_list,
        list[str]: parse_str_list,
    }
)

_TYPE_NAMES: Mapping[Any, str] = MappingProxyType(
    {
        bool: "bool",
        int: "int",
        float: "double",
        str: "std::string",
        list[float]: "std::vector<double>",
        list[int]: "std::vector<int>",
        list[str]: "std::vector<std::string>",
    }
)


def type_name(value_type: Any) -> str:
    """The C++-style type name Groot2 shows for a port type."""
    name = _TYPE_NAMES.get(value_type)
    if name is not None:
        return name
    return str(getattr(value_type, "__name__", value_type))
