"""Geometry in LensCraft's conventions (NumPy only). See docs/conventions.md."""
