"""Wire names, types and QoS as DDS discovery reports them, against Humble's table.

A transport writes (and reads) every topic of the wire; a second participant on
the same loopback domain reads the built-in publication and subscription topics
(what ``ros2 topic list -t`` is built from) and checks each DDS topic name and
type name against :data:`tests.bridge.wire.HUMBLE_WIRE`, and the QoS rmw gives.
"""

from __future__ import annotations

import time

from cyclonedds.domain import DomainParticipant
from cyclonedds.qos import Policy
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic

from tests.bridge.wire import HUMBLE_WIRE, discovered, unique_domain_id
from vinenav.bridge import idl
from vinenav.bridge.cyclone import loopback_xml, select_config
from vinenav.bridge.topics import TOPICS, QosProfile, qos
from vinenav.bridge.transport import GRAPH_TOPIC, DdsTransport, take_samples

BEST_EFFORT = {"/scan", "/imu/data", "/gps/fix", "/clock"}


def test_discovery_reports_ros2_names_types_and_qos() -> None:
    domain = unique_domain_id()
    transport = DdsTransport(domain_id=domain, config=select_config(None, {}))
    writers = [transport.writer(name) for name in TOPICS]
    readers = [transport.reader(name) for name in ("/scan", "/odom", "/cmd_vel", "/tf_static")]
    observer = DomainParticipant(domain)
    want = {dds for dds, _ in HUMBLE_WIRE.values()}
    pubs = discovered(observer, want)
    assert set(TOPICS) == set(HUMBLE_WIRE)
    for name, (dds_name, dds_type) in HUMBLE_WIRE.items():
        ep = pubs[dds_name]
        assert ep.type_name == dds_type, name
        reliability = ep.qos[Policy.Reliability]
        if name in BEST_EFFORT:
            assert reliability == Policy.Reliability.BestEffort, name
        else:
            assert isinstance(reliability, Policy.Reliability.Reliable), name
        durability = ep.qos[Policy.Durability]
        expected = (
            Policy.Durability.TransientLocal if name == "/tf_static" else Policy.Durability.Volatile
        )
        assert durability == expected, name
    subs = discovered(observer, {"rt/scan", "rt/odom", "rt/cmd_vel"}, kind="subscription")
    # Sensors are read best effort: that matches a best-effort and a reliable writer.
    assert subs["rt/odom"].qos[Policy.Reliability] == Policy.Reliability.BestEffort
    assert isinstance(subs["rt/cmd_vel"].qos[Policy.Reliability], Policy.Reliability.Reliable)
    assert writers
    assert readers


def test_namespace_and_remap_change_the_dds_names() -> None:
    domain = unique_domain_id()
    transport = DdsTransport(
        domain_id=domain,
        config=select_config(None, {}),
        namespace="/j100_0000",
        remap={"/scan": "/front/scan", "/cmd_vel": "platform/cmd_vel_unstamped"},
    )
    writers = [transport.writer(name) for name in ("/scan", "/cmd_vel", "/odom")]
    observer = DomainParticipant(domain)
    want = {"rt/front/scan", "rt/j100_0000/platform/cmd_vel_unstamped", "rt/j100_0000/odom"}
    assert want <= set(discovered(observer, want))
    assert len(writers) == 3


def test_loopback_config_binds_127_0_0_1_without_multicast() -> None:
    xml = loopback_xml()
    assert '<NetworkInterface address="127.0.0.1"/>' in xml
    assert "<AllowMulticast>false</AllowMulticast>" in xml
    assert '<Peer address="127.0.0.1"/>' in xml
    assert select_config(None, {"CYCLONEDDS_URI": "file:///x.xml"}).xml is None
    iface = select_config("eth0", {"CYCLONEDDS_URI": "file:///x.xml"}).xml
    assert iface is not None
    assert 'name="eth0"' in iface


def test_the_participant_announces_a_ros_node_owning_its_endpoints() -> None:
    domain = unique_domain_id()
    transport = DdsTransport(domain_id=domain, config=select_config(None, {}), namespace="/farm")
    transport.announce("vinenav_drive")
    writer = transport.writer("/cmd_vel")
    reader = transport.reader("/scan")
    observer = DomainParticipant(domain)
    topic = Topic(observer, GRAPH_TOPIC, idl.ParticipantEntitiesInfo)
    graph = DataReader(observer, topic, qos=qos(QosProfile.TF_STATIC, reader=True))
    latest = None
    deadline = time.monotonic() + 20.0
    while time.monotonic() < deadline:
        for info in take_samples(graph, idl.ParticipantEntitiesInfo):
            latest = info
        if latest is not None and latest.node_entities_info_seq[0].writer_gid_seq:
            break
        time.sleep(0.05)
    assert latest is not None
    assert bytes(latest.gid.data) == transport.participant.guid.bytes + bytes(8)
    (node,) = latest.node_entities_info_seq
    assert (node.node_namespace, node.node_name) == ("/farm", "vinenav_drive")
    assert [bytes(g.data)[:16] for g in node.writer_gid_seq] == [writer.guid.bytes]
    assert [bytes(g.data)[:16] for g in node.reader_gid_seq] == [reader.guid.bytes]
