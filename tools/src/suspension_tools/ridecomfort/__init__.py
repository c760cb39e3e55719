"""Ride-comfort utilities for the Suzuki & Takahashi reproduction.

Modules
-------
iso8608  -- ISO 8608 road roughness classes, PSD and random road profiles (4 wheel tracks).
iso2631  -- ISO 2631-1:1997 frequency weightings Wk / Wd (analogue and digital) and RMS helpers.

``from suspension_tools.ridecomfort import iso8608, iso2631`` (README.md here: what these
re-derive independently of the ``ride`` crate, and from which sources).
"""
from . import iso2631, iso8608

__all__ = ["iso2631", "iso8608"]
