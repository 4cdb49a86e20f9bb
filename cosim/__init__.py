"""cosim: fixed-step co-simulation of FMUs (FMI 2.0 / 3.0) with fmpy.

``cosim.load_system(path)`` reads a compact YAML system (or an SSP ``.ssd``),
``cosim.run(system)`` runs it and returns the recorded time series.
"""

from .master import CosimError, Result, run
from .system import ComponentSpec, Connection, System, SystemError_, load_system

__all__ = ["ComponentSpec", "Connection", "CosimError", "Result", "System", "SystemError_", "load_system", "run"]
