"""The TF buffer: a tree of planar frames with lookups between any two (REP 105).

Frames: ``map`` → ``odom`` → ``base_link`` → ``laser``, plus ``local`` (child of
``map``), the dynamic navigation frame of the position-agnostic algorithm (§3.4.3).
Each child has one parent; ``set_transform`` replaces the latest value (no
interpolation: every consumer runs on the same deterministic clock). Lookups and
the oldest stamps of their chains are memoised until the next ``set_transform``
(the same arithmetic, done once).

``lookup(target, source)`` returns ``T_target_source``: the pose of ``source`` in
``target``, which maps points from ``source`` into ``target``.
"""

from __future__ import annotations

from collections.abc import Callable

from vinenav.core.errors import VinenavError
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Header, TransformStamped

TfListener = Callable[[TransformStamped, bool], None]


class TfError(VinenavError):
    """A lookup between frames that are not connected, or a frame with two parents."""


class TfBuffer:
    """Latest transforms between named frames."""

    def __init__(self) -> None:
        self._parent: dict[str, str] = {}
        self._transform: dict[str, Pose2D] = {}
        self._stamp_s: dict[str, float] = {}
        self._static: dict[str, bool] = {}
        self._listeners: list[TfListener] = []
        # Chains to the root, computed once per frame between two set_transform calls.
        self._chains: dict[str, tuple[str, Pose2D]] = {}
        self._lookups: dict[tuple[str, str], Pose2D] = {}
        self._oldest: dict[tuple[str, str], float] = {}

    def set_transform(
        self, parent: str, child: str, pose: Pose2D, stamp_s: float, *, static: bool = False
    ) -> None:
        """Set ``T_parent_child``; a child cannot change parent."""
        if parent == child:
            raise TfError(f"frame {child!r} cannot be its own parent")
        known = self._parent.get(child)
        if known is not None and known != parent:
            raise TfError(f"frame {child!r} already has parent {known!r}, not {parent!r}")
        if known is None and self._is_ancestor(child, parent):
            raise TfError(f"making {parent!r} the parent of {child!r} would close a loop")
        if not pose.is_finite():
            raise TfError(f"transform {parent!r} -> {child!r} is not finite: {pose}")
        self._chains.clear()
        self._lookups.clear()
        self._oldest.clear()
        self._parent[child] = parent
        self._transform[child] = pose
        self._stamp_s[child] = stamp_s
        self._static[child] = static
        if self._listeners:
            msg = TransformStamped(Header(stamp_s, parent), child, pose)
            for listener in self._listeners:
                listener(msg, static)

    def shift_stamps(self, delta_s: float) -> None:
        """Add ``delta_s`` to the stamps of the non-static transforms: the same instants
        on a time base whose zero moved by −``delta_s``."""
        for child, static in self._static.items():
            if not static:
                self._stamp_s[child] += delta_s
        self._oldest.clear()

    def listen(self, listener: TfListener) -> None:
        """Call ``listener(transform, is_static)`` on every future ``set_transform``."""
        self._listeners.append(listener)

    def has_frame(self, frame: str) -> bool:
        """True if ``frame`` appears in the tree (as parent or child)."""
        return frame in self._parent or frame in self._parent.values()

    def can_transform(self, target: str, source: str) -> bool:
        """True if both frames are connected."""
        try:
            self.lookup(target, source)
        except TfError:
            return False
        return True

    def oldest_stamp_s(self, target: str, source: str) -> float:
        """Stamp (s) of the oldest non-static transform between two frames (inf: none).

        What ``T_target_source`` is only as fresh as: Nav2's ``transform_tolerance``
        compares this age with the clock.
        """
        key = (target, source)
        cached = self._oldest.get(key)
        if cached is not None:
            return cached
        self.lookup(target, source)  # raises if not connected
        up = self._ancestors(source)
        down = self._ancestors(target)
        common = set(up) & set(down)
        oldest = float("inf")
        for chain in (up, down):
            for child in chain:
                if child in common:
                    break
                if child in self._parent and not self._static[child]:
                    oldest = min(oldest, self._stamp_s[child])
        self._oldest[key] = oldest
        return oldest

    def _ancestors(self, frame: str) -> list[str]:
        """``frame`` and every frame above it, to the root."""
        out = [frame]
        while out[-1] in self._parent:
            out.append(self._parent[out[-1]])
        return out

    def stamp_s(self, parent: str, child: str) -> float:
        """Stamp (s) of the direct transform ``parent`` -> ``child``."""
        if self._parent.get(child) != parent:
            raise TfError(f"no direct transform {parent!r} -> {child!r}")
        return self._stamp_s[child]

    def lookup(self, target: str, source: str) -> Pose2D:
        """Return ``T_target_source``."""
        if target == source:
            return Pose2D()
        key = (target, source)
        cached = self._lookups.get(key)
        if cached is not None:
            return cached
        root_from_source = self._chain_to_root(source)
        root_from_target = self._chain_to_root(target)
        if root_from_source[0] != root_from_target[0]:
            raise TfError(f"frames {target!r} and {source!r} are not connected")
        out = root_from_target[1].inverse().compose(root_from_source[1])
        self._lookups[key] = out
        return out

    def is_static(self, child: str) -> bool:
        """True if the transform into ``child`` was last set with ``static=True``."""
        if child not in self._parent:
            raise TfError(f"frame {child!r} has no parent")
        return self._static[child]

    def transforms(self) -> list[TransformStamped]:
        """Every direct transform currently held."""
        return [
            TransformStamped(Header(self._stamp_s[c], p), c, self._transform[c])
            for c, p in self._parent.items()
        ]

    def _chain_to_root(self, frame: str) -> tuple[str, Pose2D]:
        cached = self._chains.get(frame)
        if cached is not None:
            return cached
        chain = self._compose_chain(frame)
        self._chains[frame] = chain
        return chain

    def _compose_chain(self, frame: str) -> tuple[str, Pose2D]:
        if not self.has_frame(frame):
            raise TfError(f"unknown frame {frame!r}")
        pose = Pose2D()
        current = frame
        while current in self._parent:
            pose = self._transform[current].compose(pose)
            current = self._parent[current]
        return current, pose

    def _is_ancestor(self, frame: str, of: str) -> bool:
        current = of
        while current in self._parent:
            if current == frame:
                return True
            current = self._parent[current]
        return current == frame
