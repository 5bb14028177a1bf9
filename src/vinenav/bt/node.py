"""``BtNode``: the base of every vinenav behavior-tree node, a py_trees ``Behaviour``.

The lifecycle is py_trees' (``setup`` / ``initialise`` / ``update`` / ``terminate``)
with BT.CPP's data model on top:

* ``__init__(name)`` has no side effects: a tree can be loaded and drawn with no
  simulator (``vinenav tree show``).
* ``setup(context=BtContext)`` stores the context and calls :meth:`BtNode.on_setup`,
  where a node fetches its services with ``context.require(ServiceType)``.
* ``initialise()`` runs on the first tick of an activation (BT.CPP ``onStart``),
  ``update()`` on every tick and returns the status, ``on_halt()`` runs when a
  RUNNING node is halted (BT.CPP ``onHalted``). ``terminate(new_status)`` is still
  called on every stop, as in py_trees.
* Ports declared in ``PORTS`` are bound by the loader (:mod:`~vinenav.bt.binding`);
  ``get_input(name)`` and ``set_output(name, value)`` read and write them.

Halting follows BT.CPP: only a RUNNING node is halted (``stop(INVALID)``); a node
that already finished keeps its status until it is ticked again.
"""

from __future__ import annotations

import enum
from collections.abc import Generator, Iterator, Mapping
from typing import Any, ClassVar

import py_trees

from vinenav.bt.binding import PortBinding, bind_ports
from vinenav.bt.blackboard import Blackboard
from vinenav.bt.context import BtContext
from vinenav.bt.convert import BUILTIN_CONVERTERS, Converter
from vinenav.bt.errors import MissingServiceError, PortError, TreeError
from vinenav.bt.ports import Port

Status = py_trees.common.Status

_RUNNING = Status.RUNNING
_INVALID = Status.INVALID
_COMPLETED = (Status.SUCCESS, Status.FAILURE)
_MISSING: Any = object()


class NodeKind(enum.Enum):
    """The BT.CPP node category, used for validation and Groot2 models."""

    ACTION = "Action"
    """A leaf that does something; may return RUNNING."""
    CONDITION = "Condition"
    """A leaf that checks something; returns SUCCESS or FAILURE."""
    CONTROL = "Control"
    """A node with one or more children."""
    DECORATOR = "Decorator"
    """A node with exactly one child."""
    SUBTREE = "SubTree"
    """The root of an instantiated ``<SubTree>``."""


class BtNode(py_trees.behaviour.Behaviour):
    """Base of every node: ports, context, BT.CPP halting; see the module docstring.

    Class attributes a node may set:
        PORTS: the ports, built with ``input_port`` / ``output_port`` / ``inout_port``.
        KIND: :class:`NodeKind` (``ACTION`` by default).
        MIN_CHILDREN / MAX_CHILDREN: allowed child count (``None`` = unbounded).
        NODE_ID: the XML tag (defaults to the class name).
    """

    PORTS: ClassVar[tuple[Port, ...]] = ()
    KIND: ClassVar[NodeKind] = NodeKind.ACTION
    MIN_CHILDREN: ClassVar[int] = 0
    MAX_CHILDREN: ClassVar[int | None] = 0
    NODE_ID: ClassVar[str | None] = None

    # Class-level defaults so that py_trees' ``Behaviour.__init__`` can assign ``status``.
    _status: Status = _INVALID
    #: Why the last tick's update() returned FAILURE, when the node said (:meth:`fail_with`);
    #: cleared at every tick. Read by the mission's error message, not by the tree.
    failure_detail: str | None = None
    _trace_sink: list[tuple[BtNode, Status, Status]] | None = None

    def __init__(self, name: str = "") -> None:
        super().__init__(name=name or self.node_id())
        self._bindings: dict[str, PortBinding] = {}
        self._given: tuple[str, ...] = ()
        self._blackboard: Blackboard | None = None
        self._context: BtContext | None = None
        #: The XML tag this node was loaded as (its registry ID).
        self.xml_tag: str = self.node_id()
        #: ``Tree/Parent/Node`` path, set by the loader.
        self.node_path: str = self.name
        #: XML file and line the node was loaded from (``None`` when built in Python).
        self.source_file: str | None = None
        self.source_line: int | None = None

    @property
    def status(self) -> Status:
        """py_trees status; INVALID plays BT.CPP's IDLE. Transitions go to the tree's trace."""
        return self._status

    @status.setter
    def status(self, value: Status) -> None:
        previous = self._status
        if value is not previous:
            self._status = value
            sink = self._trace_sink
            if sink is not None:
                sink.append((self, previous, value))

    # -- class-level description -------------------------------------------------
    @classmethod
    def node_id(cls) -> str:
        """The XML tag of the node (``NODE_ID`` or the class name)."""
        return cls.NODE_ID or cls.__name__

    @classmethod
    def port_map(cls) -> dict[str, Port]:
        """The declared ports by name."""
        return {port.name: port for port in cls.PORTS}

    # -- wiring (loader) -----------------------------------------------------------
    def bind(
        self,
        blackboard: Blackboard,
        attributes: Mapping[str, str] | None = None,
        converters: Mapping[Any, Converter] = BUILTIN_CONVERTERS,
    ) -> None:
        """Bind the ports to ``attributes`` (XML text values) on ``blackboard``.

        The loader does this for every node; call it yourself to use a node built in
        Python. Raises :class:`PortError` as :func:`~vinenav.bt.binding.bind_ports` does.
        """
        given = attributes or {}
        self._bindings = bind_ports(type(self), given, converters)
        self._given = tuple(name for name in self._bindings if name in given)
        self._blackboard = blackboard

    def add_child(self, child: py_trees.behaviour.Behaviour) -> None:
        """Append a child (controls and decorators only; checked by the loader)."""
        child.parent = self
        self.children.append(child)

    def fail_with(self, detail: str) -> Status:
        """FAILURE, with the reason a person reads when the main tree fails on it."""
        self.failure_detail = detail
        return Status.FAILURE

    def error(self, message: str) -> TreeError:
        """A :class:`TreeError` located at this node (file, line, path)."""
        return TreeError(
            message, file=self.source_file, line=self.source_line, node_path=self.node_path
        )

    # -- context -------------------------------------------------------------------
    def setup(self, **kwargs: Any) -> None:
        """py_trees setup: expects ``context=BtContext``; calls :meth:`on_setup`."""
        context = kwargs.get("context")
        if not isinstance(context, BtContext):
            raise self.error("setup() needs context=BtContext(...)")
        self._context = context
        try:
            self.on_setup(context)
        except MissingServiceError as err:
            raise MissingServiceError(
                err.message, file=self.source_file, line=self.source_line, node_path=self.node_path
            ) from err

    def on_setup(self, context: BtContext) -> None:
        """Fetch services from ``context`` (override; default does nothing)."""

    @property
    def context(self) -> BtContext:
        """The context given to ``setup``; an error before setup."""
        if self._context is None:
            raise self.error("node used before setup(context=...)")
        return self._context

    @property
    def blackboard(self) -> Blackboard:
        """The blackboard scope this node's ports resolve in."""
        if self._blackboard is None:
            self._blackboard = Blackboard()
        return self._blackboard

    # -- ports ---------------------------------------------------------------------
    def _binding(self, name: str) -> PortBinding:
        binding = self._bindings.get(name)
        if binding is None:
            port = self.port_map().get(name)
            if port is None:
                raise PortError(
                    f"{self.node_id()} has no port {name!r}",
                    file=self.source_file,
                    line=self.source_line,
                    node_path=self.node_path,
                )
            # Node built in Python and never bound: defaults only.
            self.bind(self.blackboard, {})
            binding = self._bindings[name]
        return binding

    def get_input(self, name: str) -> Any:
        """The value of input port ``name``: XML literal, blackboard value, or default.

        Strings read from the blackboard are converted to the port type (as BT.CPP does).

        Raises:
            PortError: unknown port, unset blackboard key, or a value that does not convert.
        """
        binding = self._binding(name)
        key = binding.key
        if key is None:
            return binding.value
        value = self.blackboard.get(key, _MISSING)
        if value is _MISSING:
            raise PortError(
                f"input port {name!r}: blackboard key {key!r} is not set",
                file=self.source_file,
                line=self.source_line,
                node_path=self.node_path,
            )
        if isinstance(value, str) and binding.convert is not None and binding.port.type is not str:
            try:
                return binding.convert(value)
            except (ValueError, TypeError) as err:
                raise PortError(
                    f"input port {name!r}: {err}",
                    file=self.source_file,
                    line=self.source_line,
                    node_path=self.node_path,
                ) from err
        return value

    def set_output(self, name: str, value: Any) -> bool:
        """Write ``value`` to the key output port ``name`` is remapped to.

        Returns False (and writes nothing) when the port is not connected to a key.
        """
        binding = self._binding(name)
        if binding.key is None:
            return False
        self.blackboard.set(binding.key, value)
        return True

    def port_text(self) -> str:
        """The ports set in the XML as ``name=value`` text (``{key}`` for references)."""
        parts = []
        for name in self._given:
            binding = self._bindings[name]
            if binding.key is not None:
                parts.append(f"{name}={{{binding.key}}}")
            else:
                parts.append(f"{name}={binding.value!r}")
        return ", ".join(parts)

    # -- ticking -------------------------------------------------------------------
    def update(self) -> Status:
        """Do one tick of work and return RUNNING, SUCCESS or FAILURE (override)."""
        raise self.error(f"{type(self).__name__} does not implement update()")

    def on_halt(self) -> None:
        """Called when the node is halted while RUNNING (override; default nothing)."""

    def tick(self) -> Iterator[py_trees.behaviour.Behaviour]:
        """py_trees tick of a leaf: initialise on entry, update, stop when finished."""
        if self.status is not _RUNNING:
            self.initialise()
        self.failure_detail = None
        new_status = self.update()
        if new_status is _RUNNING:
            self.status = new_status
        elif new_status in _COMPLETED:
            self.stop(new_status)
        else:
            raise self.error(
                f"update() returned {new_status!r}; expected RUNNING, SUCCESS or FAILURE"
            )
        yield self

    def stop(self, new_status: Status = _INVALID) -> None:
        """Finish (SUCCESS/FAILURE) or halt (INVALID) the node, BT.CPP style.

        Halting a node that is not RUNNING only resets its status to INVALID (IDLE).
        """
        if new_status is _INVALID:
            if self._status is not _RUNNING:
                self.status = _INVALID
                return
            self.on_halt()
        self.terminate(new_status)
        self.status = new_status

    def halt(self) -> None:
        """BT.CPP ``halt()``: stop the node if it is RUNNING, otherwise do nothing."""
        if self._status is _RUNNING:
            self.stop(_INVALID)

    def check(self) -> None:
        """Structural checks after the children are added (override; raise :class:`PortError`)."""


class BtControl(BtNode):
    """Base of control nodes: subclasses implement :meth:`tick_children`."""

    KIND: ClassVar[NodeKind] = NodeKind.CONTROL
    MIN_CHILDREN: ClassVar[int] = 1
    MAX_CHILDREN: ClassVar[int | None] = None

    def tick_children(self) -> Generator[py_trees.behaviour.Behaviour, None, Status]:
        """Tick the children (``yield from child.tick()``) and return this node's status."""
        raise self.error(f"{type(self).__name__} does not implement tick_children()")

    def tick(self) -> Iterator[py_trees.behaviour.Behaviour]:
        """Initialise on entry, run :meth:`tick_children`, stop when finished."""
        if self.status is not _RUNNING:
            self.initialise()
        new_status = yield from self.tick_children()
        if new_status is _RUNNING:
            self.status = new_status
        else:
            self.stop(new_status)
        yield self

    def halt_children(self, start: int = 0) -> None:
        """BT.CPP ``haltChildren``: :meth:`halt_child` of every child from ``start`` on."""
        children = self.children
        for index in range(start, len(children)):
            child = children[index]
            if child.status is _RUNNING:
                child.stop(_INVALID)
            else:
                child.status = _INVALID

    def halt_child(self, index: int) -> None:
        """BT.CPP ``haltChild``: halt child ``index`` if RUNNING, then reset it to INVALID."""
        child = self.children[index]
        if child.status is _RUNNING:
            child.stop(_INVALID)
        else:
            child.status = _INVALID

    def stop(self, new_status: Status = _INVALID) -> None:
        """Reset the children (halting the RUNNING ones), then finish or halt this node.

        Every BT.CPP/Nav2 control resets its children when it completes or is halted.
        """
        self.halt_children()
        super().stop(new_status)


class BtDecorator(BtControl):
    """Base of decorators: exactly one child, available as :attr:`child`."""

    KIND: ClassVar[NodeKind] = NodeKind.DECORATOR
    MIN_CHILDREN: ClassVar[int] = 1
    MAX_CHILDREN: ClassVar[int | None] = 1

    @property
    def child(self) -> py_trees.behaviour.Behaviour:
        """The decorated child."""
        return self.children[0]
