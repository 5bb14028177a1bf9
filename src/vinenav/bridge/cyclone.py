"""Which Cyclone DDS configuration a bridge process uses.

In order: ``--interface IFACE`` (a network interface name or address: discovery by
multicast on it, as a ROS 2 robot network expects); else the user's
``CYCLONEDDS_URI`` (Cyclone reads it itself); else the packaged loopback
configuration (``cyclonedds_loopback.xml``: 127.0.0.1 only, multicast off, unicast
discovery to the peer 127.0.0.1), so nothing leaves the machine by default.
"""

from __future__ import annotations

import ipaddress
from collections.abc import Mapping
from dataclasses import dataclass
from importlib.resources import files

from vinenav.core.errors import VinenavError

LOOPBACK_FILE = "cyclonedds_loopback.xml"
ENV_VAR = "CYCLONEDDS_URI"


class DdsConfigError(VinenavError):
    """A network interface option that cannot become a Cyclone configuration."""


@dataclass(frozen=True, slots=True)
class DdsConfig:
    """The configuration to create the domain with (None: Cyclone's own, from the env)."""

    xml: str | None
    source: str
    """What it is, for the start-up line (``loopback 127.0.0.1``, ``interface eth0``)."""


def loopback_xml() -> str:
    """The packaged loopback configuration."""
    return (files("vinenav.bridge") / LOOPBACK_FILE).read_text(encoding="ascii")


def interface_xml(interface: str) -> str:
    """A configuration that binds ``interface`` (name or IP address), multicast on."""
    if not interface or not all(c.isalnum() or c in "._-:" for c in interface):
        raise DdsConfigError(
            f"--interface {interface!r}: expected a network interface name or address"
        )
    try:
        ipaddress.ip_address(interface)
        attr = "address"
    except ValueError:
        attr = "name"
    return (
        '<CycloneDDS xmlns="https://cdds.io/config"><Domain Id="any"><General>'
        f'<Interfaces><NetworkInterface {attr}="{interface}"/></Interfaces>'
        "</General></Domain></CycloneDDS>"
    )


def select_config(interface: str | None, environ: Mapping[str, str]) -> DdsConfig:
    """The configuration for ``--interface`` and the environment (module docstring)."""
    if interface is not None:
        return DdsConfig(interface_xml(interface), f"interface {interface}")
    uri = environ.get(ENV_VAR, "").strip()
    if uri:
        return DdsConfig(None, f"{ENV_VAR}={uri}")
    return DdsConfig(loopback_xml(), "loopback 127.0.0.1")
