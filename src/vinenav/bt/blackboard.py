"""The blackboard: a key/value store owned by one tree, with BT.CPP subtree scopes.

Unlike py_trees' blackboard (one class-level store shared by the whole process),
a :class:`Blackboard` is an instance: two trees never see each other's keys, and a
test builds a fresh one. Subtrees get a *child scope*, isolated as in BT.CPP 4:

* a key remapped in the ``<SubTree>`` element (``port="{parent_key}"``) reads and
  writes the parent's ``parent_key``;
* a key given a literal in the ``<SubTree>`` element holds that string locally;
* with ``_autoremap="true"`` every other key is shared with the parent under the
  same name, except private keys starting with ``_``;
* otherwise the key is local to the subtree and invisible to the parent.

``@key`` always addresses the root blackboard (BT.CPP 4).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from typing import Any

from vinenav.core.errors import VinenavError


class BlackboardKeyError(VinenavError, KeyError):
    """A key was read that no scope holds."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else "missing blackboard key"


_UNSET: Any = object()


class Blackboard:
    """Key/value store of a tree, or a subtree scope remapped onto its parent."""

    __slots__ = ("_autoremap", "_data", "_parent", "_remapping", "_root")

    def __init__(
        self,
        initial: Mapping[str, Any] | None = None,
        *,
        parent: Blackboard | None = None,
        remapping: Mapping[str, str] | None = None,
        autoremap: bool = False,
    ) -> None:
        self._data: dict[str, Any] = dict(initial) if initial else {}
        self._parent = parent
        self._remapping: dict[str, str] = dict(remapping) if remapping else {}
        self._autoremap = autoremap and parent is not None
        self._root: Blackboard = parent._root if parent is not None else self

    def scope(
        self, remapping: Mapping[str, str] | None = None, *, autoremap: bool = False
    ) -> Blackboard:
        """A child scope for a subtree: ``remapping`` maps child keys to keys of this scope."""
        return Blackboard(parent=self, remapping=remapping, autoremap=autoremap)

    @property
    def parent(self) -> Blackboard | None:
        """The enclosing scope (``None`` for the root)."""
        return self._parent

    def _owner(self, key: str) -> tuple[Blackboard, str] | None:
        """Where ``key`` lives for reading, following remaps; ``None`` if nowhere."""
        board, name, found = self._resolve(key)
        return (board, name) if found else None

    def _target(self, key: str) -> tuple[Blackboard, str]:
        """Where a write of ``key`` goes (BT.CPP: remap, then local entry, then autoremap)."""
        board, name, _found = self._resolve(key)
        return board, name

    def _resolve(self, key: str) -> tuple[Blackboard, str, bool]:
        """Follow ``@`` root keys, local entries, remaps and autoremap from this scope.

        Returns the scope and key reached, and whether an entry exists there; when
        none does, the scope is the one a write would create the entry in.
        """
        board: Blackboard = self
        while True:
            if key.startswith("@"):
                board, key = board._root, key[1:]
                continue
            if key in board._data:
                return board, key, True
            mapped = board._remapping.get(key)
            if mapped is not None and board._parent is not None:
                board, key = board._parent, mapped
                continue
            if board._autoremap and board._parent is not None and not key.startswith("_"):
                board = board._parent
                continue
            return board, key, False

    def has(self, key: str) -> bool:
        """True if ``key`` is readable from this scope."""
        return self._owner(key) is not None

    def get(self, key: str, default: Any = _UNSET) -> Any:
        """The value of ``key``; ``default`` if given and the key is missing, else an error."""
        found = self._owner(key)
        if found is None:
            if default is not _UNSET:
                return default
            raise BlackboardKeyError(f"blackboard key {key!r} is not set")
        board, name = found
        return board._data[name]

    def set(self, key: str, value: Any) -> None:
        """Write ``key`` (through remaps, as BT.CPP does)."""
        board, name = self._target(key)
        board._data[name] = value

    def set_local(self, key: str, value: Any) -> None:
        """Write ``key`` in this scope only, shadowing any remap (SubTree literal values)."""
        self._remapping.pop(key, None)
        self._data[key] = value

    def unset(self, key: str) -> None:
        """Remove ``key`` where it lives; missing keys are ignored."""
        found = self._owner(key)
        if found is not None:
            board, name = found
            del board._data[name]

    def keys(self) -> list[str]:
        """Keys stored in this scope itself (not the remapped ones), sorted."""
        return sorted(self._data)

    def __iter__(self) -> Iterator[str]:
        return iter(self.keys())

    def __contains__(self, key: object) -> bool:
        return isinstance(key, str) and self.has(key)

    def as_dict(self) -> dict[str, Any]:
        """A shallow copy of this scope's own entries."""
        return dict(self._data)

    def __repr__(self) -> str:
        return f"Blackboard({self._data!r})"
