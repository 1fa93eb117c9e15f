"""The evaluator of the coefficients file in simulations: :class:`~.evaluator.AeroModel` (the fitted
static models with the damping terms, its uncertainty draws and its range checks).
``from tvcaero.model import AeroModel`` (the path of earlier versions) still works."""

from tvcaero.model.evaluator import AeroModel, EvaluationError, ExtrapolationWarning

__all__ = ["AeroModel", "EvaluationError", "ExtrapolationWarning"]
