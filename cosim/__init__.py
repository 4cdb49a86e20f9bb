"""cosim: fixed-step co-simulation of FMUs (FMI 2.0 / 3.0) with fmpy.

``cosim.load_system(path)`` reads a compact YAML system (or an SSP ``.ssd``),
``cosim.run(system)`` runs it and returns the recorded time series,
``cosim.load_result(path)`` reads a written result back (``.csv`` or ``.npz``);
``cosim.analysis`` holds the teleoperation analyses (python-control), the transparency metrics,
the plots (matplotlib, imported on use) and the report over the shipped scenarios.
"""

from .load import load_system
from .master import CosimError, FMUError, Result, run
from .results import ResultFileError, ResultTable, load_result, write_csv, write_npz
from .system import ComponentSpec, Connection, System, SystemError_

__all__ = [
    "ComponentSpec",
    "Connection",
    "CosimError",
    "FMUError",
    "Result",
    "ResultFileError",
    "ResultTable",
    "System",
    "SystemError_",
    "load_result",
    "load_system",
    "run",
    "write_csv",
    "write_npz",
]
