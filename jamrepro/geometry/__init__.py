"""Geometry: neighbor lists with pair identity, contact records and rattler bookkeeping."""
