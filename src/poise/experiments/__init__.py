"""Experiments: running scenarios, their metrics, figures and reports.

One run: :mod:`~poise.experiments.run` (simulate, measure, write),
:mod:`~poise.experiments.metrics`, :mod:`~poise.experiments.plots`,
:mod:`~poise.experiments.video`. The reproduction of the paper:
:mod:`~poise.experiments.paper` (its figures and numbers, as data),
:mod:`~poise.experiments.reproduce` (runs them), :mod:`~poise.experiments.verdict`
and :mod:`~poise.experiments.why` (judge and explain them),
:mod:`~poise.experiments.figures`, :mod:`~poise.experiments.summary` and
:mod:`~poise.experiments.report` (draw and write them). Beyond it:
:mod:`~poise.experiments.capacity` (the largest push survived, beside the
bounds of :mod:`poise.physics`), :mod:`~poise.experiments.sweep` (grids of
runs on Dask into SQLite, with :mod:`~poise.experiments.cluster`,
:mod:`~poise.experiments.claims` and :mod:`~poise.experiments.columns`) and
the studies read from a sweep's rows (:mod:`~poise.experiments.versus_open_loop`,
:mod:`~poise.experiments.no_harm`, :mod:`~poise.experiments.robust_vs_penalty`).
No module here imports one that leads back to it (``tests/test_layout.py``).
"""
