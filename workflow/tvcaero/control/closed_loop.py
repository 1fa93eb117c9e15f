"""The issue's closed-loop example: the vehicle in a crosswind with a thrust misalignment,
flown three ways (fins only, TVC off; TVC on; TVC on without the aerodynamic model), drawn
as one figure with the numbers in a CSV (``examples/fly_jsbsim_tvc.py``, Snakemake ``tvc``).
"""

from __future__ import annotations

import csv
import io
import math
import tempfile
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from xml.etree.ElementTree import Element

from tvcaero.control.design import Gains, schedule
from tvcaero.control.fcs import controller_system, steps_per_sample
from tvcaero.control.flight import (
    ACTIVE_THRUST_FRACTION,
    DT,
    Outcome,
    Record,
    Reference,
    Setup,
    conditions_of,
    fly,
    outcome,
    reference_of,
)
from tvcaero.control.speed import shared_system
from tvcaero.errors import ConfigError
from tvcaero.export.jsbsim import write_root
from tvcaero.export.vehicle import Vehicle, read_vehicle
from tvcaero.files import write_atomic
from tvcaero.model.evaluator import AeroModel

#: The example's crosswind: toward the east [m/s] (from the west, across the northward
#: launch), and the thrust misalignment in pitch [rad].
CROSSWIND = (0.0, 3.0)
MISALIGNMENT = (math.radians(0.25), 0.0)
FLIGHTS = ("fins only, TVC off", "TVC on", "TVC on, no aerodynamics")


@dataclass(frozen=True)
class Plan:
    """What a controlled flight of the vehicle needs: the nominal model, roots without a
    controller (fins only), with the controller and with the vacuum one (no aerodynamics),
    the reference flight, the gain schedules designed for each and their controllers'
    JSBSim systems (:mod:`.fcs`; the TVC one written once beside the roots and loaded by
    reference, :func:`.speed.shared_system`: every Monte Carlo flight's root holds it)."""

    spec: Vehicle
    model: AeroModel
    root: str
    name: str
    tvc_root: str
    vacuum_root: str
    reference: Reference
    gains: list[Gains]
    vacuum_gains: list[Gains]
    controller: Element
    vacuum_controller: Element


def _controller(reference: Reference, gains: list[Gains], tvc) -> Element:
    steps = steps_per_sample(tvc.sample_rate, DT)
    return controller_system(reference, gains, tvc, steps, ACTIVE_THRUST_FRACTION)


def plan(model: AeroModel, spec: Vehicle, directory: str | Path, source: str) -> Plan:
    """Write the fins-only root under `directory`, fly the calm aligned fins-only reference
    off the rail, design the schedules on its burn (moment allowance: the weakest scheduled
    thrust at the limit), write the roots with the controllers."""
    tvc = spec.tvc
    if tvc is None:
        raise ConfigError(f"{spec.name}: the vehicle file has no tvc block; add one")
    root = Path(directory)
    name = write_root(model, spec, root / "aero", source)
    nominal = fly(Setup(str(root / "aero"), name, rail_length=spec.rail_length))
    reference = reference_of(nominal)
    conditions = conditions_of(nominal, tvc.gimbal_from_nose)
    moment_max = min(c.thrust * (c.x_gimbal - c.x_cg) for c in conditions) * tvc.gimbal_limit
    gains = schedule(model, conditions, moment_max, tvc)
    vacuum_gains = schedule(model, conditions, moment_max, tvc, aero=False)
    p = Plan(
        spec=spec,
        model=model,
        root=str(root / "aero"),
        name=name,
        tvc_root=str(root / "tvc"),
        vacuum_root=str(root / "vacuum"),
        reference=reference,
        gains=gains,
        vacuum_gains=vacuum_gains,
        controller=shared_system(_controller(reference, gains, tvc), root / "controller.xml"),
        vacuum_controller=_controller(reference, vacuum_gains, tvc),
    )
    write_root(model, spec, p.tvc_root, source, controller=p.controller)
    write_root(model, spec, p.vacuum_root, source, False, p.vacuum_controller)
    return p


def setup(p: Plan, tvc_on: bool, aero: bool = True, **overrides) -> Setup:
    """The Setup of a flight of plan `p` (keyword overrides: wind, misalignment, root)."""
    if not aero and not tvc_on:
        raise ValueError("the flight without aerodynamics is flown with TVC on")
    base = Setup(
        root=(p.tvc_root if tvc_on else p.root) if aero else p.vacuum_root,
        name=p.name,
        wind=CROSSWIND,
        misalignment=MISALIGNMENT,
        rail_length=p.spec.rail_length,
    )
    return replace(base, **overrides)


def three_flights(p: Plan) -> dict[str, tuple[Record, Outcome]]:
    """The example's three flights and their outcomes."""
    setups = (setup(p, False), setup(p, True), setup(p, True, aero=False))
    flights = {}
    for label, s in zip(FLIGHTS, setups, strict=True):
        record = fly(s)
        flights[label] = (record, outcome(record, p.spec.tvc, p.reference, p.model))
    return flights


def outcomes_csv(flights: dict[str, tuple[Record, Outcome]]) -> str:
    buffer = io.StringIO()
    fields = ["flight", *asdict(next(iter(flights.values()))[1])]
    writer = csv.DictWriter(buffer, fields, lineterminator="\n")
    writer.writeheader()
    for label, (_, result) in flights.items():
        writer.writerow({"flight": label, **{k: f"{v:.6g}" for k, v in asdict(result).items()}})
    return buffer.getvalue()


def run(coefficients: str | Path, vehicle: str | Path, output: str | Path) -> dict:
    """Fly the example's three flights; write ``closed_loop.png`` and ``closed_loop.csv``
    into `output` (each atomically)."""
    from tvcaero.control import require_extra
    from tvcaero.control.figure import closed_loop_figure

    require_extra()
    model = AeroModel.from_json(coefficients)
    spec = read_vehicle(vehicle)
    with tempfile.TemporaryDirectory() as directory:
        p = plan(model, spec, directory, str(coefficients))
        flights = three_flights(p)
    out = Path(output)
    write_atomic(out / "closed_loop.csv", outcomes_csv(flights))
    closed_loop_figure(flights, p, out / "closed_loop.png")
    return flights


def main(argv: list[str] | None = None) -> None:
    """``python -m tvcaero.control.closed_loop LOG COEFFICIENTS VEHICLE OUTPUT``: the
    workflow's tvc step (:func:`run`, errors as tvcaero's messages)."""
    import sys

    from tvcaero.logs import run_logged

    args = list(sys.argv[1:] if argv is None else argv)
    if len(args) != 4:
        raise SystemExit(
            "usage: python -m tvcaero.control.closed_loop LOG COEFFICIENTS VEHICLE OUTPUT"
        )
    run_logged(args[0], run, *args[1:])


if __name__ == "__main__":
    main()
