"""Backtracking: from the selected form to the cases that generate it, and their parameters.

This is the papers' "future work (i)": given a form, find which of its cases the data
support. One module per concern, in the order of the data flow:

* :mod:`.candidates`: which cases of a form, grouped by parameterisation (cases whose matrices
  mean the same, :class:`~motionforms.derivation.semantics.Semantics`), in which order;
* :mod:`.model`: a parameterisation's compiled model, its matrix as a polynomial in its
  parameters (from the symbolic derivation), fitted by the compiled Levenberg-Marquardt of
  :mod:`motionforms.estimation.lm` with analytic Jacobians;
* :mod:`.screening`: a cheap fit to the data linearised at the form's estimate;
* :mod:`.fitting`: the fit to the matches (Sampson residuals), its covariance;
* :mod:`.search`: :func:`interpret`, which parameterisations are screened and fitted;
* :mod:`.physical`: rotation angle and axis, translation direction, focal lengths, principal
  point and skew, in pixels and degrees, with standard errors;
* :mod:`.choice`: which of the cases that explain the data to report (plausibility);
* :mod:`.backtrack`: the whole step for an analysis, :func:`backtrack`.

The numbers they use are :class:`motionforms.options.BacktrackOptions`.
"""

from __future__ import annotations

from .candidates import form_of_kind, parameter_count
from .fitting import CaseFit, fit_case
from .model import CaseModel, case_model
from .physical import physical_parameters, raw_parameters
from .search import Backtracking, interpret

__all__ = [
    "Backtracking",
    "CaseFit",
    "CaseModel",
    "case_model",
    "fit_case",
    "form_of_kind",
    "interpret",
    "parameter_count",
    "physical_parameters",
    "raw_parameters",
]
