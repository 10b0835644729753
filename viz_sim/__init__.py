"""viz-sim: a hybrid kinematic/kinetic airliner simulator (Fairley & McGovern, IMECE2008-66430)."""

from viz_sim.numba_cache import configure as _configure_numba_cache

__version__ = "0.1.0"
_configure_numba_cache()  # before any module compiles anything (see viz_sim.numba_cache)
