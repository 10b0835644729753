"""BADA 3 performance: file parsing, the model table, thrust, drag, configurations, Vv and av."""
