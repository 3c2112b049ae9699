"""Bundled open-set rules (p2a.open_set), fitted by python -m experiments.open_set."""
