"""Evaluation of controllers on (held-out) surfaces: metrics, tables, plots."""
