"""vinenav on the wire: the mission stack as a ROS 2 participant over DDS, no ROS install.

A ROS 2 node is, on the wire, a DDS participant: topic ``/scan`` is the DDS topic
``rt/scan`` of type ``sensor_msgs::msg::dds_::LaserScan_`` in XCDR1. This package
speaks exactly that through Cyclone DDS (DESIGN.md §1: a transport above
``mission``; the stack never knows which transport feeds it).

- :mod:`~vinenav.bridge.idl`: the Humble messages as IDL structs;
  :mod:`~vinenav.bridge.codec`: planar messages ↔ IDL, stamps ↔ ROS time.
- :mod:`~vinenav.bridge.topics`: names, types, QoS of the wire;
  :mod:`~vinenav.bridge.cyclone`: loopback by default, ``--interface``, ``CYCLONEDDS_URI``.
- :mod:`~vinenav.bridge.transport`: the participant, and the bus ↔ DDS link.
- :mod:`~vinenav.bridge.pacing`: the executor on wall time or ``/clock``, and its
  timing; :mod:`~vinenav.bridge.watchdog`: silent sensors and exits stop the robot.
- :mod:`~vinenav.bridge.drive`: ``vinenav drive``, the stack against a robot;
  :mod:`~vinenav.bridge.robot`: ``vinenav robot``, the simulator as one.
- :mod:`~vinenav.bridge.config`: ``BridgeConfig``, ``DriveSpec``, ``RobotSpec``.

docs/robot.md is the user's guide (Jackal names, what to launch, networks).
"""
