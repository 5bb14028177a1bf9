"""Port declarations, the Python analogue of BT.CPP's ``providedPorts()``.

A node class lists its ports in ``PORTS``::

    PORTS = (
        input_port("hz", float, default=10.0, description="tick rate of the child, Hz"),
        output_port("path", Path, description="the computed path"),
    )

An input port without a default is *required*: the loader rejects a tree that
neither sets it in the XML nor remaps it to a ``{key}``. Give ``default=None`` to
make a port optional. Defaults may themselves be ``"{key}"`` references (as in BT.CPP).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Any, Final


class PortDirection(enum.Enum):
    """Data direction of a port, as in BT.CPP."""

    INPUT = "input_port"
    """Read by the node: a literal from the XML or a ``{key}`` of the blackboard."""
    OUTPUT = "output_port"
    """Written by the node to a ``{key}`` of the blackboard."""
    INOUT = "inout_port"
    """Read and written through the same ``{key}``."""


class _NoDefault(enum.Enum):
    TOKEN = "no default"

    def __repr__(self) -> str:
        return "NO_DEFAULT"


#: Marker of a port without a default value.
NO_DEFAULT: Final = _NoDefault.TOKEN


@dataclass(frozen=True, slots=True)
class Port:
    """One port of a node class: name, direction, value type, default, description."""

    name: str
    direction: PortDirection
    type: Any
    default: object = NO_DEFAULT
    description: str = ""

    @property
    def has_default(self) -> bool:
        """True when the port declares a default value."""
        return self.default is not NO_DEFAULT

    @property
    def is_input(self) -> bool:
        """True for input and inout ports."""
        return self.direction is not PortDirection.OUTPUT

    @property
    def is_output(self) -> bool:
        """True for output and inout ports."""
        return self.direction is not PortDirection.INPUT

    @property
    def required(self) -> bool:
        """An input (or inout) port without default must be given in the XML."""
        return self.is_input and not self.has_default


def input_port(
    name: str, type: Any = str, *, default: object = NO_DEFAULT, description: str = ""
) -> Port:
    """Declare an input port (BT.CPP ``InputPort<T>(name, default, description)``)."""
    return Port(name, PortDirection.INPUT, type, default, description)


def output_port(
    name: str, type: Any = str, *, default: object = NO_DEFAULT, description: str = ""
) -> Port:
    """Declare an output port (BT.CPP ``OutputPort<T>``); ``default`` may be a ``"{key}"``."""
    return Port(name, PortDirection.OUTPUT, type, default, description)


def inout_port(
    name: str, type: Any = str, *, default: object = NO_DEFAULT, description: str = ""
) -> Port:
    """Declare a bidirectional port (BT.CPP ``BidirectionalPort<T>``)."""
    return Port(name, PortDirection.INOUT, type, default, description)


def blackboard_key(value: str, port_name: str) -> str | None:
    """The key of a ``{key}`` reference (``{=}`` means the port's own name), else ``None``."""
    if len(value) >= 2 and value[0] == "{" and value[-1] == "}":
        key = value[1:-1].strip()
        if key == "=":
            return port_name
        return key
    return None
