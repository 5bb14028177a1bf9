"""Live view: a mission or a recorded bag served to Foxglove over WebSocket.

A transport above :mod:`vinenav.mission` (DESIGN.md §1): it taps the bus and TF
like the recorder and never changes the run. ``vinenav run --live`` serves a
running mission, ``vinenav replay BAG --live`` a bag, and ``vinenav live layout``
prints the packaged Foxglove layout.

Channels (Foxglove well-known schemas where one fits, JSON otherwise):

=======================  ============================  =====================================
topic                    schema                        from
=======================  ============================  =====================================
``/scan``                foxglove.LaserScan            bus (1081 beams, laser frame)
``/tf``                  foxglove.FrameTransforms      TF: map → odom → base_link → laser,
                                                       map → local; world → map (truth)
``/odom``                foxglove.PoseInFrame          bus (wheel odometry, odom)
``/odometry/filtered``   foxglove.PoseInFrame          bus (EKF, odom; also /odometry/global)
``/ground_truth/odom``   foxglove.PoseInFrame          the simulator's true pose, world
``/gps/fix``             foxglove.LocationFix          bus (the Map panel)
``/gps/quality``         JSON vinenav.FixQuality       /gps/fix: status, σ (m)
``/plan``                foxglove.PosesInFrame         bus (the navigator's path)
``/goals``               foxglove.PosesInFrame         bus (the goals of §3.2.3)
``/row_lines``           foxglove.SceneUpdate          bus: both walls as lines (also _raw)
``/row_walls``           foxglove.PointCloud           bus: the artificial wall cloud
``/row_offset``          JSON vinenav.RowOffset        /row_lines + TF: offset to the row
``/navigation_mode``     JSON std_msgs/String          bus (inrow / endrow)
``/end_of_mission``      JSON std_msgs/Bool            bus
``/bt/trace``            JSON vinenav.BtState          bus: every node's status per tick
``/world``               foxglove.SceneUpdate          the world: plants, posts, obstacles,
                                                       row numbers, waypoints
``/vinenav/log``         foxglove.Log                  run start and end
=======================  ============================  =====================================
"""

from vinenav.live.config import LiveConfig
from vinenav.live.pacing import Pacer
from vinenav.live.server import LiveError, LiveServer

__all__ = ["LiveConfig", "LiveError", "LiveServer", "Pacer"]
