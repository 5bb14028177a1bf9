"""The runtime context handed to every node in ``setup``: sim clock, services, blackboard.

Nodes never construct their dependencies; the mission (or a test) registers the
objects a tree needs — the navigator, the TF buffer, the bus, a row-line detector —
and each node fetches them once in ``on_setup`` with :meth:`BtContext.require`.
Time-based nodes read ``context.clock`` (the sim :class:`~vinenav.core.clock.Clock`),
never the wall clock (DESIGN.md §1).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, TypeVar

from vinenav.bt.blackboard import Blackboard
from vinenav.bt.errors import MissingServiceError
from vinenav.core.clock import Clock

T = TypeVar("T")


@dataclass(frozen=True, slots=True)
class BtContext:
    """What a tree's nodes may use at run time.

    Attributes:
        clock: the sim clock; the only source of time for nodes.
        services: objects keyed by the type under which nodes ask for them.
        blackboard: the tree's root blackboard (filled in by ``BtTree.setup`` if ``None``).
    """

    clock: Clock
    services: Mapping[type, object] = field(default_factory=dict)
    blackboard: Blackboard | None = None

    @classmethod
    def of(cls, clock: Clock, *services: object, blackboard: Blackboard | None = None) -> BtContext:
        """A context whose services are keyed by their own classes."""
        return cls(clock=clock, services={type(s): s for s in services}, blackboard=blackboard)

    def get(self, service_type: type[T]) -> T | None:
        """The service registered for ``service_type`` (or an instance of it), else ``None``."""
        found: Any = self.services.get(service_type)
        if found is None:
            for candidate in self.services.values():
                if isinstance(candidate, service_type):
                    found = candidate
                    break
        return found  # type: ignore[no-any-return]

    def require(self, service_type: type[T]) -> T:
        """The service registered for ``service_type``; a clear error if there is none."""
        found = self.get(service_type)
        if found is None:
            held = ", ".join(sorted(t.__name__ for t in self.services)) or "none"
            raise MissingServiceError(
                f"needs service {service_type.__name__}, which the context does not hold "
                f"(it holds: {held})"
            )
        return found

    def with_blackboard(self, blackboard: Blackboard) -> BtContext:
        """A copy of this context bound to ``blackboard``."""
        return BtContext(clock=self.clock, services=self.services, blackboard=blackboard)
