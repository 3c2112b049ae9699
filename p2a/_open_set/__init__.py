"""Bundled open-set rules (p2a.skills.open_set), fitted by python -m experiments.open_set."""
