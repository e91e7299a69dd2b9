"""Fitting the twin to recordings of its machine (numpy/scipy only)."""
