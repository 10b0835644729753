"""The jobs: one module per command (``run``, ``compare``, ``montecarlo``, ``bench``, ``snapshot``),
called by :mod:`viz_sim.cli`, and what they share: :mod:`~viz_sim.jobs.common` (progress bar, output
folder, flying with observers and a recording) and :mod:`~viz_sim.jobs.study` (the Monte Carlo study,
for ``montecarlo`` and ``bench --montecarlo``). A job imports the shared modules and the layers
below, never another job; none imports click (tests/test_layers.py holds them to it)."""
