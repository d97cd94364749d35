"""Engines behind one protocol: the reference (refmodel), Pinocchio and MuJoCo.

Adapters only convert conventions and translate errors; no physics lives here.
"""

from adapters.protocol import Engine
from adapters.registry import available_engines, make_engine

__all__ = ["Engine", "available_engines", "make_engine"]
