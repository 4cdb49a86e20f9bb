"""A small fmpy low-level driver for the tests (FMI 2.0 and 3.0 co-simulation FMUs)."""

from __future__ import annotations

import shutil
from pathlib import Path

import fmpy
import numpy as np
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave
from fmpy.model_description import read_model_description


class FmuDriver:
    """Instantiate, initialise (with start values; ``initialize=False`` stays in initialization mode), set/get by
    name, step, close."""

    def __init__(
        self,
        path: Path,
        start: dict[str, float] | None = None,
        initialize: bool = True,
        unzipped: str | Path | None = None,
        md: object | None = None,
        name: str = "plant",
    ):
        """``unzipped``: an already extracted FMU (kept on close); otherwise the FMU is extracted here and the
        folder removed on close.  ``md``: its model description, if already read."""
        self.md = md if md is not None else read_model_description(str(path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self._owns_unzipped = unzipped is None
        self.unzipped = fmpy.extract(str(path)) if unzipped is None else str(unzipped)
        cls = FMU2Slave if self.md.fmiVersion == "2.0" else FMU3Slave
        self.fmu = cls(
            guid=self.md.guid,
            unzipDirectory=self.unzipped,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.fmi3 = self.md.fmiVersion == "3.0"
        self.fmu.instantiate()
        if self.fmi3:
            self.fmu.enterInitializationMode(startTime=0.0)
        else:
            self.fmu.setupExperiment(startTime=0.0)
            self.fmu.enterInitializationMode()
        if start:
            self.set(start)
        self.t = 0.0
        if initialize:
            self.fmu.exitInitializationMode()

    def exit_initialization(self) -> None:
        """Leave initialization mode (for a driver made with ``initialize=False``)."""
        self.fmu.exitInitializationMode()

    def set(self, values: dict[str, float]) -> None:
        refs = [self.vr[k] for k in values]
        (self.fmu.setFloat64 if self.fmi3 else self.fmu.setReal)(refs, [float(x) for x in values.values()])

    def get(self, names: list[str]) -> np.ndarray:
        refs = [self.vr[k] for k in names]
        return np.array((self.fmu.getFloat64 if self.fmi3 else self.fmu.getReal)(refs))

    def step(self, h: float) -> None:
        self.fmu.doStep(currentCommunicationPoint=self.t, communicationStepSize=h)
        self.t += h

    def close(self) -> None:
        try:
            self.fmu.terminate()
        except FMICallException:  # refused in Initialization Mode and after an error (FMI 2/3): free anyway
            pass
        self.fmu.freeInstance()
        if self._owns_unzipped:
            shutil.rmtree(self.unzipped, ignore_errors=True)
