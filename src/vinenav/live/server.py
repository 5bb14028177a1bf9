"""The live view's server: vinenav's topics on a Foxglove WebSocket server.

:class:`LiveServer` starts a Foxglove SDK server (``foxglove-sdk``; the Foxglove
WebSocket protocol, subprotocol ``foxglove.sdk.v1``, docs/decisions.md "Live view")
on its own :class:`foxglove.Context`, advertises every channel at once (so a client
sees the whole list on connect), and maps bus messages onto them with
:mod:`~vinenav.live.convert`. It is fed from the mission's thread only:

- :meth:`publish` takes a bus message (what a bus tap gets) and its log time,
- :meth:`publish_tf` a TF update, :meth:`publish_ground_truth` the true pose,
- :meth:`service` (called between executor steps) re-sends to clients that
  subscribed since the last call what they would otherwise only see at the next
  change: the world scene, every transform (the static ones never change), the
  latest message of every topic.

Threading: the SDK's server runs on its own threads; :meth:`publish` hands an
encoded message to it and returns — each client has a bounded queue
(``client_backlog_messages``) whose oldest data message is dropped when full, so a
slow or vanished client loses messages and never blocks the run. A message is
converted only when some client subscribes to its channel (``has_sinks``). The SDK
calls the listener (:class:`~vinenav.live.clients.ClientListener`) on its threads;
the listener only records requests under a lock, the mission's thread acts on them
in :meth:`service`. The topic names are in :mod:`~vinenav.live.topics`.
"""

from __future__ import annotations

from collections.abc import Iterable

import foxglove
from foxglove import Channel, Context
from foxglove.channels import (
    FrameTransformsChannel,
    LaserScanChannel,
    LocationFixChannel,
    LogChannel,
    PointCloudChannel,
    PoseInFrameChannel,
    PosesInFrameChannel,
    SceneUpdateChannel,
)
from foxglove.messages import FrameTransforms, Log, LogLevel, SceneUpdate
from foxglove.websocket import Capability, PlaybackState, WebSocketServer

from vinenav.core.clock import seconds_to_ns
from vinenav.core.errors import VinenavError
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import (
    Bool,
    Header,
    LaserScan,
    NavSatFix,
    Odometry,
    Path,
    PointCloud2,
    PoseArray,
    RowLines,
    String,
    TransformStamped,
    Twist,
)
from vinenav.core.tf import TfBuffer, TfError
from vinenav.live import convert
from vinenav.live.bt_state import BT_STATE_SCHEMA, BtState
from vinenav.live.clients import ClientListener, PlaybackHandler
from vinenav.live.config import LiveConfig
from vinenav.live.json_schemas import (
    BOOL_SCHEMA,
    GPS_QUALITY_SCHEMA,
    ROW_OFFSET_SCHEMA,
    STRING_SCHEMA,
)
from vinenav.live.scene import WORLD_FRAME, world_scene
from vinenav.live.topics import (
    BT_TRACE_TOPIC,
    GPS_QUALITY_TOPIC,
    GPS_TOPIC,
    GROUND_TRUTH_TOPIC,
    LOG_TOPIC,
    MODE_TOPIC,
    ROW_LINES_TOPIC,
    ROW_OFFSET_TOPIC,
    TF_TOPIC,
    WORLD_TOPIC,
)
from vinenav.world import World


class LiveError(VinenavError):
    """The live server cannot start (address in use, bad host)."""


class LiveServer:
    """vinenav's channels on one Foxglove WebSocket server (see the module docstring)."""

    def __init__(
        self,
        config: LiveConfig,
        *,
        name: str,
        playback: PlaybackHandler | None = None,
        playback_range_ns: tuple[int, int] | None = None,
    ) -> None:
        self.config = config
        self._context = Context()
        self._sent: dict[str, int] = {}
        self._listener = ClientListener(playback, self._sent)
        capabilities = [Capability.Time]
        if playback is not None:
            capabilities.append(Capability.PlaybackControl)
        try:
            self._server: WebSocketServer = foxglove.start_server(
                name=name,
                host=config.host,
                port=config.port,
                capabilities=capabilities,
                server_listener=self._listener,
                context=self._context,
                message_backlog_size=config.client_backlog_messages,
                playback_time_range=playback_range_ns,
            )
        except (RuntimeError, ValueError, OSError) as err:
            raise LiveError(
                f"cannot serve on {config.host}:{config.port}: {err}".splitlines()[0]
            ) from err
        self._closed = False
        ctx = self._context
        self._scan = LaserScanChannel("/scan", context=ctx)
        self._tf = FrameTransformsChannel(TF_TOPIC, context=ctx)
        self._poses = {
            t: PoseInFrameChannel(t, context=ctx)
            for t in ("/odom", "/odometry/filtered", "/odometry/global", GROUND_TRUTH_TOPIC)
        }
        self._fix = LocationFixChannel(GPS_TOPIC, context=ctx)
        self._fix_quality = Channel(GPS_QUALITY_TOPIC, schema=GPS_QUALITY_SCHEMA, context=ctx)
        self._pose_lists = {t: PosesInFrameChannel(t, context=ctx) for t in ("/plan", "/goals")}
        self._clouds = {"/row_walls": PointCloudChannel("/row_walls", context=ctx)}
        self._scenes = {
            t: SceneUpdateChannel(t, context=ctx) for t in (ROW_LINES_TOPIC, "/row_lines_raw")
        }
        self._row_offset = Channel(ROW_OFFSET_TOPIC, schema=ROW_OFFSET_SCHEMA, context=ctx)
        self._strings = {MODE_TOPIC: Channel(MODE_TOPIC, schema=STRING_SCHEMA, context=ctx)}
        self._bools = {
            "/end_of_mission": Channel("/end_of_mission", schema=BOOL_SCHEMA, context=ctx)
        }
        self._bt = Channel(BT_TRACE_TOPIC, schema=BT_STATE_SCHEMA, context=ctx)
        self._world = SceneUpdateChannel(WORLD_TOPIC, context=ctx)
        self._log = LogChannel(LOG_TOPIC, context=ctx)
        self._scene: SceneUpdate | None = None
        self._bt_state = BtState()
        self._frames = TfBuffer()
        self._transforms: dict[str, TransformStamped] = {}
        self._latest: dict[str, tuple[object, int]] = {}
        self._last_log_ns = 0

    # ------------------------------------------------------------------ facts

    @property
    def port(self) -> int:
        """The TCP port the server listens on (the chosen one when ``port=0``)."""
        return self._server.port

    @property
    def url(self) -> str:
        """``ws://host:port``, what Foxglove's "Open connection" asks for."""
        return f"ws://{self.config.host}:{self.port}"

    @property
    def subscriptions(self) -> int:
        """Channel subscriptions made by clients so far."""
        with self._listener.lock:
            return self._listener.subscriptions

    @property
    def topics(self) -> tuple[str, ...]:
        """Every channel the server advertises."""
        return (
            "/scan",
            TF_TOPIC,
            *self._poses,
            GPS_TOPIC,
            GPS_QUALITY_TOPIC,
            *self._pose_lists,
            *self._clouds,
            *self._scenes,
            ROW_OFFSET_TOPIC,
            *self._strings,
            *self._bools,
            BT_TRACE_TOPIC,
            WORLD_TOPIC,
            LOG_TOPIC,
        )

    # ------------------------------------------------------------------ inputs

    def show_world(self, world: World) -> None:
        """Send ``world`` as the ``/world`` scene (and to every later subscriber)."""
        self._scene = world_scene(world)
        if not self._closed:
            self._world.log(self._scene, log_time=self._last_log_ns)

    def know_tree(self, node_paths: Iterable[str]) -> None:
        """The main tree's nodes in pre-order: ``/bt/trace`` lists them all from the start."""
        self._bt_state = BtState(node_paths)

    def publish(self, topic: str, msg: object, log_time_ns: int) -> None:
        """Send one bus message on its channel (topics without a channel are ignored)."""
        if self._closed:
            return
        self._last_log_ns = max(self._last_log_ns, log_time_ns)
        self._latest[topic] = (msg, log_time_ns)
        self._sent[topic] = self._sent.get(topic, 0) + 1
        if topic in (ROW_LINES_TOPIC, GPS_TOPIC):  # their derived channels
            derived = ROW_OFFSET_TOPIC if topic == ROW_LINES_TOPIC else GPS_QUALITY_TOPIC
            self._sent[derived] = self._sent[topic]
        self._send(topic, msg, log_time_ns)

    def publish_tf(self, transform: TransformStamped, is_static: bool = False) -> None:
        """Send one TF update on ``/tf`` (static ones too: re-sent to late subscribers)."""
        if self._closed:
            return
        parent, child = transform.header.frame_id, transform.child_frame_id
        try:
            self._frames.set_transform(
                parent, child, transform.transform, transform.header.stamp_s, static=is_static
            )
        except TfError:
            return  # a frame re-parented in a bag: keep the first tree, as TF does
        self._transforms[child] = transform
        if self._tf.has_sinks():
            log_ns = seconds_to_ns(transform.header.stamp_s)
            msg = FrameTransforms(transforms=[convert.frame_transform(transform)])
            self._tf.log(msg, log_time=log_ns)

    def publish_ground_truth(self, t_s: float, pose: Pose2D) -> None:
        """The true pose of base_link on ``/ground_truth/odom``, and TF ``world → map``.

        ``pose`` is in the world's true frame (the simulator's ``map``). The stack's
        ``map`` is its own estimate (for position agnostic, wheel odometry that drifts),
        so the scene and the truth go in a frame ``world`` above it, with
        ``T_world_map = T_true · T_map_base_link⁻¹``: drawn from base_link, the plants
        sit where the simulator has them and the scan falls on them, whatever the
        estimate; the estimate's error is the ``world → map`` transform.
        """
        stamp_ns = seconds_to_ns(t_s)
        self.publish(
            GROUND_TRUTH_TOPIC,
            Odometry(Header(t_s, WORLD_FRAME), "base_link", pose, Twist()),
            stamp_ns,
        )
        try:
            estimate = self._frames.lookup("map", "base_link")
        except TfError:
            return
        world_map = pose.compose(estimate.inverse())
        self.publish_tf(TransformStamped(Header(t_s, WORLD_FRAME), "map", world_map))

    def log(self, text: str, *, t_s: float, level: LogLevel = LogLevel.Info) -> None:
        """A line on ``/vinenav/log`` (the Log panel): run start, end, errors."""
        if self._closed:
            return
        stamp = seconds_to_ns(t_s)
        self._log.log(
            Log(timestamp=convert.timestamp_ns(stamp), level=level, message=text, name="vinenav"),
            log_time=stamp,
        )

    def broadcast_time(self, t_ns: int) -> None:
        """The server's clock (sim time) for the clients' playback bar."""
        if not self._closed:
            self._server.broadcast_time(t_ns)

    def broadcast_playback_state(self, state: PlaybackState) -> None:
        """Tell clients the replay's state (playing, paused, ended; time, speed)."""
        if not self._closed:
            self._server.broadcast_playback_state(state)

    def clear_session(self) -> None:
        """Make clients drop what they hold (after a seek backwards in a replay)."""
        if not self._closed:
            self._server.clear_session()
            with self._listener.lock:
                self._listener.resend.update(dict.fromkeys(self.topics, 0))

    def service(self) -> None:
        """Re-send the latched state to channels subscribed since the last call.

        A topic that got a new message since the subscription is skipped: the client
        has it already.
        """
        if self._closed:
            return
        for topic, sent_then in sorted(self._listener.take_resend().items()):
            if topic not in (WORLD_TOPIC, TF_TOPIC) and self._sent.get(topic, 0) > sent_then:
                continue
            if topic == WORLD_TOPIC and self._scene is not None:
                self._world.log(self._scene, log_time=self._last_log_ns)
            elif topic == TF_TOPIC and self._transforms:
                every = FrameTransforms(
                    transforms=[convert.frame_transform(t) for t in self._transforms.values()]
                )
                self._tf.log(every, log_time=self._last_log_ns)
            elif topic == ROW_OFFSET_TOPIC and ROW_LINES_TOPIC in self._latest:
                msg, log_ns = self._latest[ROW_LINES_TOPIC]
                if isinstance(msg, RowLines) and self._row_offset.has_sinks():
                    self._send_offset(msg, log_ns)
            elif topic == GPS_QUALITY_TOPIC and GPS_TOPIC in self._latest:
                self._send(GPS_TOPIC, *self._latest[GPS_TOPIC])
            elif topic in self._latest:
                self._send(topic, *self._latest[topic])

    def close(self) -> None:
        """Stop the server: clients are disconnected, the port is free."""
        if not self._closed:
            self._closed = True
            self._server.stop()

    # ------------------------------------------------------------------ dispatch

    def _send(self, topic: str, msg: object, log_ns: int) -> None:
        if isinstance(msg, LaserScan) and topic == "/scan":
            if self._scan.has_sinks():
                self._scan.log(convert.laser_scan(msg), log_time=log_ns)
        elif isinstance(msg, Odometry) and topic in self._poses:
            channel = self._poses[topic]
            if channel.has_sinks():
                channel.log(convert.odometry_pose(msg), log_time=log_ns)
        elif isinstance(msg, NavSatFix) and topic == GPS_TOPIC:
            if self._fix.has_sinks():
                self._fix.log(convert.location_fix(msg), log_time=log_ns)
            if self._fix_quality.has_sinks():
                self._fix_quality.log(convert.fix_quality(msg), log_time=log_ns)
        elif isinstance(msg, Path | PoseArray) and topic in self._pose_lists:
            channel_p = self._pose_lists[topic]
            if channel_p.has_sinks():
                h = msg.header
                channel_p.log(
                    convert.poses_in_frame(h.stamp_s, h.frame_id, msg.poses), log_time=log_ns
                )
        elif isinstance(msg, PointCloud2) and topic in self._clouds:
            channel_c = self._clouds[topic]
            if channel_c.has_sinks():
                channel_c.log(convert.point_cloud(msg), log_time=log_ns)
        elif isinstance(msg, RowLines) and topic in self._scenes:
            channel_s = self._scenes[topic]
            if channel_s.has_sinks():
                channel_s.log(convert.row_lines_scene(msg), log_time=log_ns)
            if topic == ROW_LINES_TOPIC and self._row_offset.has_sinks():
                self._send_offset(msg, log_ns)
        elif isinstance(msg, String) and topic == BT_TRACE_TOPIC:
            state = self._bt_state.apply(msg.data)  # folded even unwatched: state is cumulative
            if self._bt.has_sinks():
                self._bt.log(state, log_time=log_ns)
        elif isinstance(msg, String) and topic in self._strings:
            channel_j = self._strings[topic]
            if channel_j.has_sinks():
                channel_j.log({"data": msg.data}, log_time=log_ns)
        elif isinstance(msg, Bool) and topic in self._bools:
            channel_b = self._bools[topic]
            if channel_b.has_sinks():
                channel_b.log({"data": bool(msg.data)}, log_time=log_ns)

    def _send_offset(self, msg: RowLines, log_ns: int) -> None:
        try:
            robot = self._frames.lookup(msg.header.frame_id, "base_link")
        except TfError:
            return
        self._row_offset.log(convert.lateral_offset(msg, robot), log_time=log_ns)
