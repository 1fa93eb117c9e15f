"""A typed view of a (validated) coefficients document: what the regression tables and the
figures read of the fitted model, taken from the document's keys here, once, so that no product
reads the document by key.

The view is plain picklable data (the figures are drawn in a pool's processes).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from tvcaero.aero.models import ModelSpec, choice_of, resolve
from tvcaero.fit.uncertainty import Prediction


@dataclass(frozen=True)
class FittedCoefficient:
    """One fitted coefficient: its model as :func:`tvcaero.aero.models.resolve` takes it (a model's
    name, or a custom formula), its parameter values (in the document's order), its bootstrap
    ensemble (rows of parameter sets, columns in the model's parameter order; None for a file
    before schema 1.3.0), its prediction uncertainty of a new case (None before 1.4.0), and its
    relative errors over the cases (percent; the points counted, the cases left out)."""

    name: str
    model: str
    values: dict[str, float]
    sets: np.ndarray | None
    prediction: Prediction | None
    mre_percent: float
    max_relative_error_percent: float
    n_error_points: int
    error_excludes: str | None

    @property
    def spec(self) -> ModelSpec:
        return resolve(self.name, self.model)


@dataclass(frozen=True)
class FittedView:
    """The fitted model: each coefficient (C_L, C_D, C_M), the fitted range, the convergence
    limit its cases were checked against, and whether its data are the example's
    reconstruction rather than a solver's."""

    coefficients: dict[str, FittedCoefficient]
    mach_range: tuple[float, float]
    alpha_range: tuple[float, float]
    max_relative_drift: float
    reconstructed: bool

    @classmethod
    def of(cls, document: Mapping[str, Any]) -> FittedView:
        """The view of a coefficients document that passed its schema."""
        validity = document["validity"]
        provenance = document["provenance"]
        return cls(
            coefficients={
                name: _coefficient(name, block, validity)
                for name, block in document["coefficients"].items()
            },
            mach_range=(validity["mach"]["min"], validity["mach"]["max"]),
            alpha_range=(validity["alpha_deg"]["min"], validity["alpha_deg"]["max"]),
            max_relative_drift=provenance["convergence"]["max_relative_drift"],
            reconstructed=bool(provenance.get("example_data", {}).get("reconstructed")),
        )

    @property
    def data_label(self) -> str:
        """What the figures call the cases: "CFD", or "reconstructed CFD" for the example's
        data generated from the paper."""
        return "reconstructed CFD" if self.reconstructed else "CFD"


def _coefficient(name: str, block: Mapping[str, Any], validity: Mapping) -> FittedCoefficient:
    model = choice_of(block)
    prediction = block.get("prediction")
    return FittedCoefficient(
        name=name,
        model=model,
        values={p: v["value"] for p, v in block["parameters"].items()},
        sets=_ensemble(resolve(name, model), block),
        prediction=None if prediction is None else Prediction.from_block(prediction, validity),
        mre_percent=block["mre_percent"],
        max_relative_error_percent=block["max_relative_error_percent"],
        n_error_points=block["n_error_points"],
        error_excludes=block["error_excludes"],
    )


def _ensemble(spec: ModelSpec, block: Mapping[str, Any]) -> np.ndarray | None:
    """The bootstrap ensemble of a coefficient, columns in the order of its model `spec`'s
    parameters, or None (a file before schema 1.3.0)."""
    ensemble = block.get("ensemble")
    if ensemble is None:
        return None
    columns = [ensemble["parameters"].index(p) for p in spec.parameters]
    return np.asarray(ensemble["values"], float)[:, columns]
