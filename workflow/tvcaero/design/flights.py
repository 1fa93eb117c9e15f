"""The envelope of flights: the example's closed-loop flight (the vehicle with TVC on, flown in
JSBSim, :mod:`tvcaero.control.closed_loop`) in a crosswind, or the Monte Carlo's first N
flights re-flown each from its row of runs.csv (:func:`tvcaero.control.montecarlo.fly_row`);
their recorded steps turned into weighted (α, Mach) points
(:func:`tvcaero.design.envelope.from_trace`), the Monte Carlo's pooled with an equal share per
flight (:func:`tvcaero.design.envelope.pool`)."""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np

from tvcaero.design.envelope import Envelope, from_trace, pool
from tvcaero.design.settings import EnvelopeSource
from tvcaero.errors import ConfigError


def _trace_envelope(record, spec: EnvelopeSource, source: str) -> Envelope:
    """The envelope of a flight's record (:class:`tvcaero.control.flight.Record`)."""
    return from_trace(
        record["time"],
        np.degrees(record["alpha"]),
        record["mach"],
        record["dynamic_pressure"],
        record["thrust"],
        weighting=spec.weighting,
        min_mach=spec.min_mach,
        source=source,
    )


def _weighted(spec: EnvelopeSource) -> str:
    return f"weighted by {spec.weighting.replace('_', ' ')}"


def flight_envelope(
    coefficients: str | Path, vehicle: str | Path, spec: EnvelopeSource
) -> Envelope:
    """Fly the TVC-on flight of `vehicle` with the model `coefficients` in `spec`'s crosswind
    [m/s] (toward the east, the launch northward; the example's thrust misalignment), and
    return its envelope."""
    from tvcaero.control import require_extra
    from tvcaero.control.closed_loop import plan, setup
    from tvcaero.control.flight import fly
    from tvcaero.export.vehicle import read_vehicle
    from tvcaero.model.evaluator import AeroModel

    require_extra()
    model = AeroModel.from_json(coefficients)
    with tempfile.TemporaryDirectory() as directory:
        p = plan(model, read_vehicle(vehicle), directory, str(coefficients))
        record = fly(setup(p, True, wind=(0.0, spec.crosswind)))
    return _trace_envelope(
        record, spec, f"the TVC-on flight in a {spec.crosswind:g} m/s crosswind, {_weighted(spec)}"
    )


def montecarlo_records(
    coefficients: str | Path, vehicle: str | Path, runs: str | Path, flights: int, roughness: float
) -> list:
    """The records of the first `flights` rows of the Monte Carlo's `runs` (runs.csv), each
    re-flown from the row alone (its drawn model, mass, motor, actuator, wind and
    misalignment) as :func:`~tvcaero.control.montecarlo.fly_row` flies it
    (:func:`~tvcaero.control.montecarlo.row_flight`), the wind's
    surface roughness `roughness` [m] (config ``montecarlo.roughness``); a ConfigError naming
    the file when it is missing or holds fewer rows."""
    from tvcaero.control import montecarlo, require_extra
    from tvcaero.control.closed_loop import plan
    from tvcaero.control.flight import fly
    from tvcaero.export.vehicle import read_vehicle
    from tvcaero.model.evaluator import AeroModel

    runs = Path(runs)
    if not runs.is_file():
        raise ConfigError(
            f"{runs}: no Monte Carlo runs to take the envelope from; run `snakemake "
            "montecarlo` first"
        )
    rows = montecarlo.read_runs(runs)[:flights]
    if len(rows) < flights:
        raise ConfigError(
            f"{runs}: {len(rows)} flights, fewer than design.envelope.flights = {flights}"
        )
    require_extra()
    records = []
    model = AeroModel.from_json(coefficients)
    with tempfile.TemporaryDirectory() as directory:
        p = plan(model, read_vehicle(vehicle), directory, str(coefficients))
        for row in rows:
            draws = {k: v for k, v in row.items() if k not in montecarlo.OUTCOMES}
            with montecarlo.row_flight(p, draws, str(coefficients), roughness) as (s, _):
                records.append(fly(s))
    return records


def montecarlo_envelope(
    coefficients: str | Path, vehicle: str | Path, spec: EnvelopeSource
) -> Envelope:
    """The pooled envelope of the Monte Carlo's first `spec.flights` flights
    (:func:`montecarlo_records`), each flight's powered steps weighted as the flight source's
    and each flight with a total weight of 1/N."""
    from tvcaero.control.montecarlo import MonteCarloConfig

    roughness = MonteCarloConfig().roughness if spec.roughness is None else spec.roughness
    records = montecarlo_records(coefficients, vehicle, spec.runs, spec.flights, roughness)
    return pool(
        [_trace_envelope(r, spec, f"{spec.runs} flight {i}") for i, r in enumerate(records)],
        f"the first {spec.flights} Monte Carlo flights of {spec.runs}, each an equal share, "
        f"{_weighted(spec)}",
    )
