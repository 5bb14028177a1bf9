"""Evaluation: the thesis metrics (§4.3), run outputs, plots, campaigns and reports.

- :mod:`~vinenav.evaluation.record`: :class:`RunRecord`, what a run leaves behind.
- :mod:`~vinenav.evaluation.metrics`: :func:`compute_metrics` (the ``metrics.json`` schema).
- :mod:`~vinenav.evaluation.trajectory_plot`: the trajectory over the world drawing.
- :mod:`~vinenav.evaluation.output`: :func:`write_run`, every file of one run.

Only this layer (and tests) reads ground truth.
"""
