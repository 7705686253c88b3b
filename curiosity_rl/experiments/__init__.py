"""Experiments at scale: multi-seed sweeps on Ray, result tables and plots, evaluation and video.

* :mod:`curiosity_rl.experiments.sweep` (``scripts/sweep.py``): the cross product of a grid
  of dotted overrides and seeds, one ``scripts/train.py`` run directory per trial, as plain
  Ray tasks, resumable.
* :mod:`curiosity_rl.experiments.report` (``scripts/report.py``): ``report.md``,
  ``report.csv`` (mean, std, IQM with 95% stratified-bootstrap CIs by ``rliable``, the
  report's "% improvement of Dual over baseline") and PNG learning curves.
* :mod:`curiosity_rl.experiments.evaluate` (``scripts/evaluate.py``): deterministic
  evaluation of a run's checkpoint, optionally with an MP4 of one episode.

The submodules are imported on use: ``sweep`` needs ``ray``, ``report`` needs ``rliable``
and ``matplotlib`` (the ``experiments`` extra of the package).
"""
