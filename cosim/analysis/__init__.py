"""Teleoperation analysis and reporting on top of the co-simulation.

Linear analyses with python-control (:mod:`.linear`: PD joint loop of Eqs. 48–49, impedances,
the hybrid matrix H of Eq. 68, transmitted impedance, Lawrence and force designs, delay
margins, delayed characteristic roots, wave-variable loop), the transparency metrics of
Definitions 2–5 (:mod:`.metrics`), the plots of results (:mod:`.plot`, matplotlib, imported on
use) and the report over the shipped scenarios (:mod:`.report`).  The linear analyses are
re-exported here: ``from cosim.analysis import hybrid_matrix``.
"""

from .linear import (
    check_force_design,
    delay_margin,
    delayed_characteristic_roots,
    delayed_closed_loop_poles,
    direct_force_reflection_loop,
    force_design,
    hybrid_matrix,
    impedance,
    is_transparent,
    lawrence_transparent,
    pd_joint_loop,
    routh_array,
    transmitted_impedance,
    transmitted_impedance_response,
    wave_variable_loop,
)

__all__ = [
    "check_force_design",
    "delay_margin",
    "delayed_characteristic_roots",
    "delayed_closed_loop_poles",
    "direct_force_reflection_loop",
    "force_design",
    "hybrid_matrix",
    "impedance",
    "is_transparent",
    "lawrence_transparent",
    "pd_joint_loop",
    "routh_array",
    "transmitted_impedance",
    "transmitted_impedance_response",
    "wave_variable_loop",
]
