"""viz-sim: a hybrid kinematic/kinetic airliner simulator (Fairley & McGovern, IMECE2008-66430)."""

__version__ = "0.1.0"
