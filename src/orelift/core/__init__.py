"""Compiled time integration: packed parameters, Dormand-Prince 5(4), contact events."""
