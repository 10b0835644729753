"""Sinks: consume states and results, write files. The simulation core never imports these."""
