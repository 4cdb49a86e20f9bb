"""Numbers from a derived model: CasADi evaluation, property checks, base parameters, summaries.

Every function here takes a :class:`~modelgen.derivation.SymbolicModel`; none is a method of it.
:func:`numeric` (CasADi callables, :mod:`.numeric`), :func:`run_checks` (Eqs. 4, 8, 12;
:mod:`.checks`), :func:`base_parameters` (Gautier's numerical method, :mod:`.base_parameters`),
:func:`summary_dict` / :func:`latex_report` (:mod:`.summary`).
"""

from .base_parameters import BaseParameters, base_parameters
from .checks import CheckResult, ModelCheckError, require_passed, run_checks
from .numeric import NumericModel, numeric
from .summary import latex_report, summary_dict, summary_text

__all__ = [
    "BaseParameters",
    "CheckResult",
    "ModelCheckError",
    "NumericModel",
    "base_parameters",
    "latex_report",
    "numeric",
    "require_passed",
    "run_checks",
    "summary_dict",
    "summary_text",
]
