"""The DDS transport: the bus's topics as ROS 2 topics on one DDS participant.

::

    stack ── Bus / TfBuffer ── BusLink ── DdsTransport ── DDS (RTPS) ── robot / ROS 2

:class:`DdsTransport` owns the participant and makes readers and writers for the
topics of :data:`~vinenav.bridge.topics.TOPICS` with their ROS 2 names, types and
QoS. :class:`BusLink` moves messages: bus topics it *forwards* are encoded and
written as they are published; topics it *receives* are taken by :meth:`BusLink.pump`
(called by the owner's loop, never from a DDS thread, so the stack stays
single-threaded) and published on the bus, or set in the TF buffer for ``/tf``
and ``/tf_static``. The participant carries ``enclave=/;`` in its user data, as
an rmw participant does, and :meth:`DdsTransport.announce` names it a ROS node on
``ros_discovery_info``.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from typing import Any

from cyclonedds.core import DDSException
from cyclonedds.domain import Domain, DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.qos import Policy, Qos
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic

from vinenav.bridge import idl
from vinenav.bridge.codec import IDL_TYPES, Codec
from vinenav.bridge.cyclone import DdsConfig
from vinenav.bridge.topics import TOPICS, QosProfile, dds_topic_name, qos, resolve_name
from vinenav.core.bus import Bus
from vinenav.core.errors import VinenavError
from vinenav.core.messages import TFMessage, TransformStamped
from vinenav.core.tf import TfBuffer, TfError

#: The ROS graph's DDS topic (rmw_dds_common; no ``rt/`` prefix).
GRAPH_TOPIC = "ros_discovery_info"
#: DDS domain ids ROS 2 allows (ports 7400 + 250·id must fit below 65535).
MAX_DOMAIN_ID = 232
#: Samples taken per reader per pump.
TAKE_BATCH = 64
TF_TOPIC = "/tf"
TF_STATIC_TOPIC = "/tf_static"


#: The Cyclone domains this process created, by id: a domain exists once per process
#: (a second ``dds_create_domain`` for the same id is refused), so participants of
#: the same id share it, and its configuration is the first one's.
_DOMAINS: dict[int, Domain] = {}


class DdsTransportError(VinenavError):
    """The participant could not be created, or a topic is not part of the wire."""


class DdsTransport:
    """One DDS participant with ROS 2 named topics."""

    def __init__(
        self,
        *,
        domain_id: int,
        config: DdsConfig,
        namespace: str = "",
        remap: Mapping[str, str] | None = None,
    ) -> None:
        if not 0 <= domain_id <= MAX_DOMAIN_ID:
            raise DdsTransportError(f"--domain-id {domain_id}: must be in 0..{MAX_DOMAIN_ID}")
        self.domain_id = domain_id
        self.namespace = namespace
        self.remap = dict(remap or {})
        for name in self.remap:
            if name not in TOPICS:
                raise DdsTransportError(
                    f"--remap {name}: not a topic of vinenav ({', '.join(TOPICS)})"
                )
        self.wire_names = {name: resolve_name(name, namespace, self.remap) for name in TOPICS}
        try:
            if config.xml is not None and domain_id not in _DOMAINS:
                _DOMAINS[domain_id] = Domain(domain_id, config.xml)
            self.participant = DomainParticipant(
                domain_id, qos=Qos(Policy.Userdata(data=b"enclave=/;"))
            )
        except DDSException as err:
            raise DdsTransportError(f"DDS ({config.source}): {err}") from err
        self._topics: dict[str, Topic[Any]] = {}
        self._node: tuple[str, str] | None = None
        self._graph: DataWriter[Any] | None = None
        self._readers: list[DataReader[Any]] = []
        self._writers: list[DataWriter[Any]] = []

    def announce(self, node_name: str) -> None:
        """Tell the ROS graph that this participant is node ``node_name`` (under the
        namespace) owning its readers and writers, as rmw does on ``ros_discovery_info``
        (rmw_dds_common ``ParticipantEntitiesInfo``), so ``ros2 node list`` and
        ``ros2 node info`` show it. Re-sent whenever an endpoint is added."""
        ns = "/" + self.namespace.strip("/")
        self._node = (ns, node_name)
        topic = Topic(self.participant, GRAPH_TOPIC, idl.ParticipantEntitiesInfo)
        self._graph = DataWriter(self.participant, topic, qos=qos(QosProfile.TF_STATIC))
        self._announce()

    def _announce(self) -> None:
        if self._graph is None or self._node is None:
            return
        info = idl.NodeEntitiesInfo(
            node_namespace=self._node[0],
            node_name=self._node[1],
            reader_gid_seq=[gid_of(r) for r in self._readers],
            writer_gid_seq=[gid_of(w) for w in self._writers],
        )
        self._graph.write(
            idl.ParticipantEntitiesInfo(gid=gid_of(self.participant), node_entities_info_seq=[info])
        )

    def _topic(self, name: str) -> Topic[Any]:
        topic = self._topics.get(name)
        if topic is None:
            if name not in TOPICS:
                raise DdsTransportError(f"topic {name!r} is not part of the wire")
            wire = TOPICS[name]
            dds_name = dds_topic_name(self.wire_names[name])
            topic = Topic(self.participant, dds_name, IDL_TYPES[wire.ros_type])
            self._topics[name] = topic
        return topic

    def writer(self, name: str) -> DataWriter[Any]:
        """A writer of ROS topic ``name`` (our name, before namespace and remapping)."""
        writer = DataWriter(self.participant, self._topic(name), qos=qos(TOPICS[name].writer_qos))
        self._writers.append(writer)
        self._announce()
        return writer

    def reader(self, name: str) -> DataReader[Any]:
        """A reader of ROS topic ``name``; it ignores this participant's own writers."""
        reader = DataReader(
            self.participant, self._topic(name), qos=qos(TOPICS[name].reader_qos, reader=True)
        )
        self._readers.append(reader)
        self._announce()
        return reader


def gid_of(entity: Any) -> idl.Gid:
    """rmw's GID of a DDS entity: its 16-byte GUID, zero-padded to 24 (rmw_cyclonedds)."""
    return idl.Gid(data=list(entity.guid.bytes) + [0] * 8)


def take_samples(reader: DataReader[Any], cls: type) -> list[Any]:
    """Every valid sample waiting in ``reader`` (dispose/unregister notices dropped)."""
    out: list[Any] = []
    while True:
        batch = reader.take(N=TAKE_BATCH)
        out.extend(s for s in batch if isinstance(s, cls))
        if len(batch) < TAKE_BATCH:
            return out


Receipt = Callable[[str, object], None]


class BusLink:
    """Forwards bus topics and TF to DDS and pumps DDS topics onto the bus and TF."""

    def __init__(self, transport: DdsTransport, codec: Codec, bus: Bus, tf: TfBuffer) -> None:
        self.transport = transport
        self.codec = codec
        self.bus = bus
        self.tf = tf
        self._writers: dict[str, DataWriter[Any]] = {}
        self._readers: list[tuple[str, DataReader[Any], type]] = []
        self._statics: dict[str, TransformStamped] = {}
        self._tf_skip: frozenset[str] = frozenset()
        self.on_receive: Receipt | None = None
        """Called with (topic, message) for every message pumped in (the watchdog)."""
        self.tf_errors = 0

    # ------------------------------------------------------------------ out

    def _writer(self, topic: str) -> DataWriter[Any]:
        writer = self._writers.get(topic)
        if writer is None:
            writer = self._writers[topic] = self.transport.writer(topic)
        return writer

    def send(self, topic: str, msg: object) -> None:
        """Encode ``msg`` and write it on ``topic`` (types without a ROS form are refused)."""
        encoded = self.codec.encode(msg)
        if encoded is None:
            raise DdsTransportError(f"{type(msg).__name__} on {topic} has no ROS 2 form")
        self._writer(topic).write(encoded[1])

    def write_sample(self, topic: str, sample: Any) -> None:
        """Write an IDL sample as it is (``/clock``)."""
        self._writer(topic).write(sample)

    def forward(self, topics: Iterable[str]) -> None:
        """Write every future bus message of ``topics`` to DDS."""
        for topic in topics:
            self._writer(topic)
            self.bus.subscribe(topic, self._sender(topic))

    def _sender(self, topic: str) -> Callable[[object], None]:
        def send(msg: object) -> None:
            self.send(topic, msg)

        return send

    def forward_tf(self, children: Iterable[str]) -> None:
        """Write TF transforms into ``children`` set from now on: ``/tf``, or ``/tf_static``
        (all static transforms in one latched message, as tf2's static broadcaster)."""
        wanted = frozenset(children)
        self._writer(TF_TOPIC)
        self._writer(TF_STATIC_TOPIC)

        def listener(msg: TransformStamped, static: bool) -> None:
            if msg.child_frame_id not in wanted:
                return
            if static:
                self._statics[msg.child_frame_id] = msg
                self.send(TF_STATIC_TOPIC, TFMessage(tuple(self._statics.values())))
            else:
                self.send(TF_TOPIC, TFMessage((msg,)))

        self.tf.listen(listener)
        for t in self.tf.transforms():
            if t.child_frame_id in wanted and self.tf.is_static(t.child_frame_id):
                listener(t, True)

    # ------------------------------------------------------------------ in

    def receive(self, topics: Iterable[str]) -> None:
        """Pump ``topics`` from DDS onto the bus."""
        for topic in topics:
            cls = IDL_TYPES[TOPICS[topic].ros_type]
            self._readers.append((topic, self.transport.reader(topic), cls))

    def receive_tf(self, *, skip_children: Iterable[str] = ()) -> None:
        """Pump ``/tf`` and ``/tf_static`` into the TF buffer, except transforms into
        ``skip_children`` (the frames this side computes itself)."""
        self._tf_skip = frozenset(skip_children)
        self.receive((TF_TOPIC, TF_STATIC_TOPIC))

    def publishers(self, topic: str) -> int:
        """How many writers the readers of ``topic`` are matched with (0 if not received)."""
        status = [
            reader.get_subscription_matched_status()  # type: ignore[no-untyped-call]  # untyped in cyclonedds
            for name, reader, _cls in self._readers
            if name == topic
        ]
        return sum(int(s.current_count) for s in status)

    def pump(self) -> int:
        """Take every waiting sample, publish it; returns how many were taken."""
        n = 0
        for topic, reader, cls in self._readers:
            for sample in take_samples(reader, cls):
                msg = self.codec.decode(sample)
                if msg is None:
                    continue
                n += 1
                if isinstance(msg, TFMessage):
                    self._set_tf(msg, static=topic == TF_STATIC_TOPIC)
                else:
                    self.bus.publish(topic, msg)
                if self.on_receive is not None:
                    self.on_receive(topic, msg)
        return n

    def _set_tf(self, msg: TFMessage, *, static: bool) -> None:
        for t in msg.transforms:
            if t.child_frame_id in self._tf_skip:
                continue
            try:
                self.tf.set_transform(
                    t.header.frame_id,
                    t.child_frame_id,
                    t.transform,
                    t.header.stamp_s,
                    static=static,
                )
            except TfError:
                self.tf_errors += 1

    def flush(self, topic: str, timeout_s: float) -> bool:
        """Wait until every sample written on ``topic`` was acknowledged by the matched
        reliable readers, at most ``timeout_s``; False on timeout."""
        writer = self._writers.get(topic)
        return True if writer is None else bool(writer.wait_for_acks(round(timeout_s * 1e9)))
