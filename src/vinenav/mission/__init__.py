"""The thesis mission: world + simulator + stack + main BT, ticked at 10 Hz (§4.2.2).

- :mod:`~vinenav.mission.spec`: :class:`MissionSpec`, what one run is.
- :mod:`~vinenav.mission.config`: :class:`MissionConfig`, the mission's tuning.
- :mod:`~vinenav.mission.scenarios`: ``standard`` / ``misaligned`` / ``teleop``
  (§4.2.3–4.2.4) and ``gnss_degraded`` (DESIGN.md §4).
- :mod:`~vinenav.mission.stack`: sim + localization + navigator + main BT, wired.
- :mod:`~vinenav.mission.runner`: :func:`run_mission` → :class:`MissionResult`.
- :mod:`~vinenav.mission.probe`, :mod:`~vinenav.mission.record`: the
  :class:`RunRecord` and the probe that fills it.
- :mod:`~vinenav.mission.nodes`: the registry of every BT node a main tree may use.

The mission writes no files: :mod:`vinenav.evaluation.output` does.
"""
