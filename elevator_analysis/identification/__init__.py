"""Identification of an elevator from its own ride log (docs: theory/identification)."""
