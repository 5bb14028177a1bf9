"""A minimal Foxglove WebSocket client for the tests, written from the protocol spec.

Speaks the Foxglove WebSocket protocol v1 (foxglove/ws-protocol, docs/spec.md), the
one the Foxglove SDK serves as subprotocol ``foxglove.sdk.v1`` (same messages as
``foxglove.websocket.v1``): JSON text frames ``serverInfo``, ``advertise``,
``subscribe``; binary frames opcode 1 (message data: u32 subscription id, u64 log
time ns, payload) and 2 (time: u64 ns), little endian. Messages are decoded by the
advertised channel's encoding and schema — ``json`` as JSON, ``protobuf`` with the
base64 FileDescriptorSet through the ``protobuf`` package — never through the
server's own code.
"""

from __future__ import annotations

import base64
import json
import struct
import threading
from dataclasses import dataclass, field
from typing import Any

from google.protobuf import descriptor_pb2, descriptor_pool, json_format, message_factory
from websockets.exceptions import ConnectionClosed
from websockets.sync.client import ClientConnection, connect
from websockets.typing import Subprotocol

#: What the Foxglove app offers: the SDK's name of the protocol and the original one.
SUBPROTOCOLS = [Subprotocol("foxglove.sdk.v1"), Subprotocol("foxglove.websocket.v1")]


def protobuf_class(schema_name: str, descriptor_set: bytes) -> Any:
    """The protobuf message class ``schema_name`` of a serialized FileDescriptorSet."""
    fds = descriptor_pb2.FileDescriptorSet.FromString(descriptor_set)
    pool = descriptor_pool.DescriptorPool()
    for fd in fds.file:
        pool.Add(fd)
    return message_factory.GetMessageClass(pool.FindMessageTypeByName(schema_name))


def to_dict(msg: Any) -> dict[str, Any]:
    """A protobuf message as a dict (field names as in the schema)."""
    out: dict[str, Any] = json_format.MessageToDict(msg, preserving_proto_field_name=True)
    return out


def decoded(foxglove_message: Any) -> dict[str, Any]:
    """A Foxglove SDK message decoded by its own schema, as a client would."""
    schema = type(foxglove_message).get_schema()
    cls = protobuf_class(schema.name, schema.data)
    return to_dict(cls.FromString(foxglove_message.encode()))


@dataclass
class Received:
    """One data message: channel topic, log time and the decoded payload."""

    topic: str
    log_time_ns: int
    payload: Any


@dataclass
class FoxgloveClient:
    """Connects, records serverInfo and channels, subscribes, decodes in a thread."""

    url: str
    server_info: dict[str, Any] = field(default_factory=dict)
    channels: dict[str, dict[str, Any]] = field(default_factory=dict)
    received: list[Received] = field(default_factory=list)
    times_ns: list[int] = field(default_factory=list)
    subprotocol: str | None = None
    _ws: ClientConnection | None = None
    _cm: Any = None
    _subs: dict[int, str] = field(default_factory=dict)
    _decoders: dict[str, Any] = field(default_factory=dict)
    _thread: threading.Thread | None = None

    def open(self, *, max_queue: int | None = 16) -> None:
        """Connect and read until the first advertisement."""
        self._cm = connect(
            self.url,
            subprotocols=SUBPROTOCOLS,
            compression=None,
            max_size=None,
            max_queue=max_queue,
            open_timeout=10,
        )
        self._ws = self._cm.__enter__()
        self.subprotocol = self._ws.subprotocol
        while not self.channels:
            self._handle(self._ws.recv(timeout=10))

    def subscribe(self, *topics: str) -> None:
        """Subscribe to ``topics`` (all advertised ones when none are given)."""
        assert self._ws is not None
        subs = []
        for topic in topics or tuple(self.channels):
            sub_id = len(self._subs) + 1
            self._subs[sub_id] = topic
            subs.append({"id": sub_id, "channelId": self.channels[topic]["id"]})
        self._ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))

    def read_in_background(self) -> None:
        """Decode every message in a thread until the server closes the connection."""
        self._thread = threading.Thread(target=self._loop, daemon=True)
        self._thread.start()

    def join(self, timeout_s: float = 60.0) -> None:
        """Wait for the reading thread (the server closes at the end of the run)."""
        assert self._thread is not None
        self._thread.join(timeout_s)
        assert not self._thread.is_alive(), "the server did not close the connection"

    def close(self) -> None:
        """Close the connection (a client that goes away)."""
        if self._cm is not None:
            self._cm.__exit__(None, None, None)

    def of(self, topic: str) -> list[Received]:
        """Messages received on ``topic``, in order."""
        return [m for m in self.received if m.topic == topic]

    # ------------------------------------------------------------------ internals

    def _loop(self) -> None:
        assert self._ws is not None
        try:
            while True:
                self._handle(self._ws.recv())
        except ConnectionClosed:
            return

    def _handle(self, frame: str | bytes) -> None:
        if isinstance(frame, str):
            msg = json.loads(frame)
            if msg["op"] == "serverInfo":
                self.server_info = msg
            elif msg["op"] == "advertise":
                for ch in msg["channels"]:
                    self.channels[ch["topic"]] = ch
            return
        opcode = frame[0]
        if opcode == 1:
            sub_id, log_ns = struct.unpack_from("<IQ", frame, 1)
            topic = self._subs[sub_id]
            self.received.append(Received(topic, log_ns, self._decode(topic, frame[13:])))
        elif opcode == 2:
            self.times_ns.append(struct.unpack_from("<Q", frame, 1)[0])

    def _decode(self, topic: str, payload: bytes) -> Any:
        ch = self.channels[topic]
        if ch["encoding"] == "json":
            return json.loads(payload)
        if ch["encoding"] != "protobuf":
            raise AssertionError(f"{topic}: unexpected encoding {ch['encoding']}")
        cls = self._decoders.get(topic)
        if cls is None:
            assert ch["schemaEncoding"] == "protobuf"
            cls = protobuf_class(ch["schemaName"], base64.b64decode(ch["schema"]))
            self._decoders[topic] = cls
        return to_dict(cls.FromString(payload))
