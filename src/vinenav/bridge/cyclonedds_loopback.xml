<?xml version="1.0" encoding="UTF-8"?>
<!-- vinenav's default Cyclone DDS configuration: everything stays on this machine.
     The loopback interface only, no multicast (discovery by unicast to the peer
     list), so two vinenav processes (or a ROS 2 node started with the same file in
     CYCLONEDDS_URI) find each other and nothing leaves the host. For a robot
     network use `vinenav drive --interface IFACE` or your own CYCLONEDDS_URI
     (docs/robot.md). -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="127.0.0.1"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
