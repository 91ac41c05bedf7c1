"""Helpers shared by every physics module and FMU adapter."""
