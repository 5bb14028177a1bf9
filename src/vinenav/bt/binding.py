"""Port bindings: how each port of one node instance gets its value.

The loader hands a node's XML attributes to :func:`bind_ports`, which checks them
against the node class's ``PORTS`` and turns each port into a :class:`PortBinding`:
a ``{key}`` reference to the blackboard, or an already converted literal (or the
default). :meth:`~vinenav.bt.node.BtNode.get_input` and
:meth:`~vinenav.bt.node.BtNode.set_output` read these bindings.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from vinenav.bt.convert import Converter
from vinenav.bt.errors import PortError
from vinenav.bt.ports import NO_DEFAULT, Port, PortDirection, blackboard_key

if TYPE_CHECKING:
    from vinenav.bt.node import BtNode


@dataclass(frozen=True, slots=True)
class PortBinding:
    """How one port of one node instance gets its value.

    ``key`` is the blackboard key for ``{key}`` references; otherwise ``value`` holds the
    already converted literal (or default). ``convert`` turns blackboard strings into the
    port type.
    """

    port: Port
    key: str | None
    value: Any
    convert: Converter | None


def bind_ports(
    cls: type[BtNode],
    attributes: Mapping[str, str],
    converters: Mapping[Any, Converter],
) -> dict[str, PortBinding]:
    """Bind the XML attributes of a node to its declared ports.

    Raises:
        PortError: unknown attribute, missing required input, literal that does not
            convert, or literal given to an output port (location filled in by the caller).
    """
    ports = cls.port_map()
    for attr in attributes:
        if attr not in ports:
            known = ", ".join(sorted(ports)) or "none"
            raise PortError(f"attribute {attr!r} is not a port of {cls.node_id()} (ports: {known})")
    bindings: dict[str, PortBinding] = {}
    for port in ports.values():
        convert = converters.get(port.type)
        text = attributes.get(port.name)
        if text is None:
            default = port.default
            if isinstance(default, str) and (key := blackboard_key(default, port.name)) is not None:
                bindings[port.name] = PortBinding(port, key, NO_DEFAULT, convert)
                continue
            if port.required:
                raise PortError(f"missing required input port {port.name!r}")
            bindings[port.name] = PortBinding(port, None, default, convert)
            continue
        key = blackboard_key(text, port.name)
        if key is not None:
            if not key:
                raise PortError(f"port {port.name!r}: empty blackboard key in {text!r}")
            bindings[port.name] = PortBinding(port, key, NO_DEFAULT, convert)
            continue
        if port.direction is PortDirection.OUTPUT:
            raise PortError(f"output port {port.name!r} needs a {{key}} reference, got {text!r}")
        if convert is None:
            raise PortError(
                f"port {port.name!r}: no converter from text to {port.type!r}; "
                "use a {key} reference or register a converter"
            )
        try:
            value = convert(text)
        except (ValueError, TypeError) as err:
            raise PortError(f"port {port.name!r}: {err}") from err
        bindings[port.name] = PortBinding(port, None, value, convert)
    return bindings
