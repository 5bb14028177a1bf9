"""The thesis mission: world + simulator + stack + main BT, ticked at 10 Hz (§4.2.2).

- :mod:`~vinenav.mission.spec`: :class:`MissionSpec`, what one run is.
- :mod:`~vinenav.mission.scenarios`: ``standard`` / ``misaligned`` / ``teleop`` (§4.2.3–4.2.4).
- :mod:`~vinenav.mission.runner`: :func:`run_mission` → :class:`MissionResult`.
- :mod:`~vinenav.mission.record`: the :class:`RunRecord` the probes fill.
- :mod:`~vinenav.mission.nodes`: the registry of every BT node a main tree may use.

The mission writes no files: :mod:`vinenav.evaluation.output` does.
"""
