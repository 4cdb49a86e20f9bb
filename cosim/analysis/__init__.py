"""Teleoperation analysis and reporting on top of the co-simulation.

Linear analyses with python-control (:mod:`.linear`: PD joint loop of Eqs. 48–49, impedances,
the hybrid matrix H of Eq. 68, transmitted impedance, Lawrence and force designs, delay
margins, delayed characteristic roots, wave-variable loop), the transparency metrics of
Definitions 2–5 (:mod:`.metrics`) and the plots of results (:mod:`.plot`, matplotlib, imported on
use); the report over the shipped scenarios is :mod:`cosim.verify.scenario_report`.  The linear analyses are
re-exported here: ``from cosim.analysis import hybrid_matrix``.
"""

from . import linear
from .linear import *  # noqa: F403  (the python-control analyses; their list is linear.__all__)

__all__ = list(linear.__all__)
