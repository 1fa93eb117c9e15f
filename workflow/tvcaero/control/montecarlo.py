"""Monte Carlo of the closed-loop flight: ``tvcaero montecarlo``, ``snakemake montecarlo``.

Each of N flights draws, from its own stream (:func:`stream`: ``SeedSequence(seed,
spawn_key=(i,))``, the i-th child of ``SeedSequence(seed).spawn``, numpy's reproducible parallel
streams, built in O(1) whatever N):

- the static coefficients (CL, CD, CM) as one prediction-level joint row, drawn by
  ``AeroModel.sample(kind="prediction")`` (:func:`draw_parameters`): the parameters of one row
  of the fit's bootstrap ensembles in coefficients.json, the same row for the three (the
  bootstrap resamples whole cases: the estimation uncertainty of the fitted curves, jointly),
  and per coefficient what a new CFD case scatters by about its curve: a relative offset
  e = σ·T (σ the cases' relative residual scatter, T Student-t on the fit's degrees of
  freedom) and a model-form draw z (standard normal), the flight's C' = C·(1 + e +
  z·σ_mf(α, M)), σ_mf the file's model-form term (config ``fit.model_form_percent``, growing
  outside the fitted range; 0: z does not enter); runs.csv columns ``CL.A``, … and ``e.CL``,
  ``z.CL``, …. Not the covariance, which misstates the Prandtl–Glauert fits' spread (README
  "Bounds and uncertainty");
- then each dispersed input of :class:`Dispersions`, in its field order, from its configured
  distribution (normal: mean and σ; uniform: low and high; config.yaml ``montecarlo``): the
  wind at 20 ft, its direction and the surface roughness's log-law shear; a 1-cosine gust
  (amplitude, direction, onset, half-duration; :class:`~tvcaero.control.fcs.Wind`); the motor's
  total impulse and burn time (relative); the airframe's dry mass (relative), axial CG
  (offset, positive aft) and transverse inertia (relative); the actuator's time constant and
  rate limit (relative); the thrust misalignment in pitch and in yaw.

The controller and its reference are those of the nominal model and vehicle
(:func:`tvcaero.control.closed_loop.plan`): the draws test it against what it was not
designed on. Every flight leaves the launch rail (``launch.rail_length``). The aerodynamics are
JSBSim functions of the drawn model, evaluated beyond the fitted α/Mach range too: nothing
silences :class:`~tvcaero.model.evaluator.ExtrapolationWarning`, and each flight's outcome
``outside_fit_fraction`` (summary.md) is the fraction of its powered time above q̄ = 1 kPa
spent outside that range. ``runs.csv``
holds one row per flight (its index, seed, every draw and the :class:`~.flight.Outcome`);
:func:`fly_row` re-flies a row from its draws alone. The flights run in chunks
(:func:`fly_chunk`, one Snakemake job each: ``montecarlo.chunk`` flights) gathered by
:func:`gather` into runs.csv, summary.md (:mod:`.statistics`), dispersions.png and
sensitivity.png; ``tvcaero montecarlo`` runs them in parallel processes with a progress bar.
Every file is written atomically; SIGTERM and SIGINT end the workers and remove their
temporary folders.
"""

from __future__ import annotations

import copy
import csv
import io
import math
import shutil
import signal
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path
from typing import Any

import numpy as np

from tvcaero.control.closed_loop import Plan, plan, setup
from tvcaero.control.dispersions import (
    DISPERSIONS,
    INPUTS,
    POSITIVE,
    Dispersions,
    Distribution,
    normal,
    uniform,
)
from tvcaero.control.fcs import Wind, wind_system
from tvcaero.control.flight import COAST_COLUMNS, OUTCOME_COLUMNS, Outcome, Setup, fly, outcome
from tvcaero.errors import ConfigError
from tvcaero.export.jsbsim import write_root
from tvcaero.export.vehicle import Vehicle, read_vehicle
from tvcaero.files import write_atomic
from tvcaero.model.evaluator import AeroModel

STATIC = ("CL", "CD", "CM")  # the static coefficients drawn


@dataclass(frozen=True)
class MonteCarloConfig:
    """config.yaml's ``montecarlo`` section in SI: number of flights, flights per chunk
    (one Snakemake job), seed, the wind's surface roughness z0 and the dispersions."""

    flights: int = 100
    chunk: int = 50
    seed: int = 1
    roughness: float = 0.15 * 0.3048  # m (MIL-F-8785C's 0.15 ft, "other flight phases")
    dispersions: Dispersions = DISPERSIONS


def _relative(value: Any, where: str) -> float:
    """A relative change: a number (0.01) or a percentage string ("1 %")."""
    if isinstance(value, bool) or not isinstance(value, int | float | str):
        raise ConfigError(f"{where}: expected a fraction such as 0.01 or '1 %', got {value!r}")
    if isinstance(value, str):
        text = value.strip()
        try:
            return float(text[:-1]) / 100.0 if text.endswith("%") else float(text)
        except ValueError:
            raise ConfigError(
                f"{where}: cannot read {value!r}; write a fraction such as 0.01 or '1 %'"
            ) from None
    return float(value)


def read_config(section: dict[str, Any], at=str) -> MonteCarloConfig:
    """The :class:`MonteCarloConfig` of a (schema-validated) ``montecarlo`` section; `at`
    gives a key's file and line for the messages."""
    from tvcaero.settings.units import to_si

    base = MonteCarloConfig()
    chosen: dict[str, Distribution] = {}
    for name, entry in (section.get("dispersions") or {}).items():
        where = at(f"montecarlo.dispersions.{name}")
        if name not in INPUTS:
            raise ConfigError(f"{where}: unknown dispersion {name!r}; known: {', '.join(INPUTS)}")
        kind = INPUTS[name][0]

        def value(key: str, kind=kind, entry=entry, where=where) -> float:
            if key not in entry:
                raise ConfigError(f"{where}: {entry.get('distribution')} needs {key!r}")
            if kind == "relative":
                return _relative(entry[key], f"{where}.{key}")
            if isinstance(entry[key], int | float) and entry[key] == 0:
                return 0.0
            return to_si(entry[key], kind, f"{where}.{key}")

        if entry.get("distribution") == "normal":
            mean = value("mean") if "mean" in entry else 0.0
            dist = normal(value("sigma"), mean)
            if dist.b < 0:
                raise ConfigError(f"{where}.sigma: must be ≥ 0")
        else:
            dist = uniform(value("low"), value("high"))
            if dist.b < dist.a:
                raise ConfigError(f"{where}: high is below low")
        if kind == "relative" and dist.kind == "normal" and dist.a - 5 * dist.b <= -1:
            raise ConfigError(f"{where}: σ too large for a relative change (5σ reaches −100 %)")
        if name in POSITIVE and (dist.kind == "normal" or dist.a < 0):
            raise ConfigError(f"{where}: give a uniform distribution with low ≥ 0")
        if name == "gust_half_duration" and dist.a <= 0:
            raise ConfigError(f"{where}: the gust's half-duration must be above 0 s")
        chosen[name] = dist
    config = MonteCarloConfig(
        flights=int(section.get("flights", base.flights)),
        chunk=int(section.get("chunk", base.chunk)),
        seed=int(section.get("seed", base.seed)),
        roughness=(
            to_si(section["roughness"], "length", at("montecarlo.roughness"))
            if "roughness" in section
            else base.roughness
        ),
        dispersions=replace(base.dispersions, **chosen),
    )
    if config.flights < 1 or config.chunk < 1:
        raise ConfigError(f"{at('montecarlo')}: flights and chunk must be at least 1")
    return config


def draw_parameters(
    model: AeroModel, rng: np.random.Generator
) -> tuple[dict[str, float], AeroModel]:
    """``{"CL.A": …, …, "e.CL": …, "z.CL": …, …}`` and the model flown: one prediction-level
    joint row drawn by ``AeroModel.sample(1, rng, kind="prediction")`` (module docstring), e
    and z to :data:`DIGITS` significant digits (the model flies them as written, so a row
    re-flies from runs.csv exactly)."""
    (drawn,) = model.sample(1, seed=rng, kind="prediction")
    values = {f"{n}.{p}": float(v) for n in STATIC for p, v in drawn.parameters[n].items()}
    scatter = {n: (_digits(e), _digits(z)) for n, (e, z) in drawn.scatter.items()}
    for term, column in enumerate(SCATTER):
        values.update({f"{column}.{n}": scatter[n][term] for n in STATIC})
    return values, drawn.scattered(scatter)


#: The scatter terms of a prediction draw per coefficient (runs.csv ``e.CL``, ``z.CL``, …):
#: the relative offset e and the model-form draw z.
SCATTER = ("e", "z")


def stream(seed: int, index: int) -> np.random.Generator:
    """Flight `index`'s generator: the `index`-th spawned child of ``SeedSequence(seed)``."""
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(index,)))


def draw(
    model: AeroModel, seed: int, index: int, d: Dispersions
) -> tuple[dict[str, Any], AeroModel]:
    """Flight `index`'s draws from its stream of `seed` (:func:`stream`): the row (its
    runs.csv columns) and the drawn aerodynamic model."""
    rng = stream(seed, index)
    parameters, drawn = draw_parameters(model, rng)
    row: dict[str, Any] = {"index": index, "seed": seed, **parameters}
    for f in fields(d):
        _, column, factor = INPUTS[f.name]
        row[column] = _digits(getattr(d, f.name).draw(rng) * factor)
    return row, drawn


#: Significant digits of the dispersed inputs (the flight uses the value as written, so a
#: row re-flies exactly) and of the outcomes in runs.csv: 10,000 rows are 4.7 MB.
DIGITS = 7


def _digits(value: float) -> float:
    return float(f"{value:.{DIGITS}g}")


def _model_of(document: dict, row: dict[str, Any], source: str) -> AeroModel:
    """The model of a runs.csv row: the document with the row's parameters, scattered by its
    e and z (:func:`draw_parameters`)."""
    missing = [f"{t}.{n}" for t in SCATTER for n in STATIC if f"{t}.{n}" not in row]
    if missing:
        raise ConfigError(
            f"{source}: row {row['index']} has no {', '.join(missing)}: a runs.csv of an "
            "estimation-level Monte Carlo (before the prediction-level draws); run it again"
        )
    drawn = copy.deepcopy(document)
    for name in STATIC:
        for p, entry in drawn["coefficients"][name]["parameters"].items():
            entry["value"] = float(row[f"{name}.{p}"])
    model = AeroModel(drawn, f"{source} (draw {row['index']})")
    return model.scattered({n: (float(row[f"e.{n}"]), float(row[f"z.{n}"])) for n in STATIC})


@dataclass
class _Held:
    """SIGTERM while a flight's folder is made or removed: held (`depth` > 0) and raised
    when the folder's bookkeeping is done (:func:`_flight_folder`)."""

    depth: int = 0
    signum: int | None = None

    def release(self) -> None:
        self.depth -= 1
        if self.depth == 0 and self.signum is not None:
            signum, self.signum = self.signum, None
            raise SystemExit(128 + signum)


_HELD = _Held()


@contextmanager
def _flight_folder() -> Iterator[str]:
    """A temporary folder for one flight's root, removed however the flight ends. A SIGTERM
    (:func:`exit_on_sigterm`) is held from before the folder is made until the block that
    removes it is entered, and again while it is removed, then raised, so it can neither fall
    between making the folder and the block that removes it nor cut the removal short
    (:class:`tempfile.TemporaryDirectory` leaves both gaps: a worker ended in its cleanup left
    a half-removed folder). Held by a flag the handler reads, not by blocking the signal: the
    kernel may deliver a process's signal to any thread (NumPy's BLAS threads among them),
    and Python runs its handler in the main thread whichever received it."""
    _HELD.depth += 1
    directory = tempfile.mkdtemp(prefix="tvcaero-flight-")
    try:
        _HELD.release()  # a SIGTERM held so far is raised here, inside the try
        yield directory
    finally:
        _HELD.depth += 1
        shutil.rmtree(directory, ignore_errors=True)
        _HELD.release()


def _si(row: dict[str, Any], name: str) -> float:
    _, column, factor = INPUTS[name]
    return float(row[column]) / factor


def fly_row(
    p: Plan,
    row: dict[str, Any],
    source: str,
    roughness: float,
    model: AeroModel | None = None,
    document: dict | None = None,
) -> dict[str, Any]:
    """The outcomes of the flight of `row`'s draws (a copy of `row` with them added); the
    drawn `model`, or (re-flying a row alone) the model rebuilt from the row's parameters and
    the coefficients `document`."""
    with row_flight(p, row, source, roughness, model, document) as (s, flown):
        result = outcome(fly(s), flown.tvc, p.reference, p.model)
    return {**row, **{k: _digits(v) for k, v in asdict(result).items()}}


@contextmanager
def row_flight(
    p: Plan,
    row: dict[str, Any],
    source: str,
    roughness: float,
    model: AeroModel | None = None,
    document: dict | None = None,
) -> Iterator[tuple[Setup, Vehicle]]:
    """For the block: the set-up of the flight of `row`'s draws, ready to :func:`fly` (its
    root in a temporary folder, removed after the block), and the dispersed vehicle it flies
    (:func:`fly_row`'s model and arguments)."""
    if model is None:
        model = _model_of(document or dict(p.model.document), row, source)
    spec, tvc = p.spec, p.spec.tvc
    assert tvc is not None
    rel = {name: 1.0 + _si(row, name) for name in ("dry_mass", "inertia")}
    i11, i22, i33 = spec.airframe_inertia
    flown = replace(
        spec,
        airframe_mass=spec.airframe_mass * rel["dry_mass"],
        airframe_cg=spec.airframe_cg + _si(row, "cg"),
        airframe_inertia=(i11 * rel["inertia"], i22 * rel["inertia"], i33),
        tvc=replace(
            tvc,
            time_constant=tvc.time_constant * (1.0 + _si(row, "actuator_lag")),
            rate_limit=tvc.rate_limit * (1.0 + _si(row, "rate_limit")),
        ),
    )
    wind = Wind(
        speed_20ft=_si(row, "wind_speed"),
        toward=_si(row, "wind_toward"),
        roughness=roughness,
        gust_amplitude=_si(row, "gust_amplitude"),
        gust_toward=_si(row, "gust_toward"),
        gust_onset=_si(row, "gust_onset"),
        gust_half_duration=_si(row, "gust_half_duration"),
    )
    motor = (1.0 + _si(row, "impulse"), 1.0 + _si(row, "burn_time"))
    with _flight_folder() as directory:
        write_root(
            model, flown, directory, source,
            controller=p.controller, systems=(wind_system(wind),), motor_scale=motor,
        )  # fmt: skip
        yield (
            setup(
                p,
                True,
                root=directory,
                wind=(0.0, 0.0),  # the wind system's
                misalignment=(_si(row, "misalignment_pitch"), _si(row, "misalignment_yaw")),
                columns=OUTCOME_COLUMNS,
                coast=COAST_COLUMNS,
            ),
            flown,
        )


#: The outcome columns of runs.csv (:class:`~.flight.Outcome`'s fields).
OUTCOMES = tuple(f.name for f in fields(Outcome))
#: Columns of runs.csv that hold integers.
INTEGERS = ("index", "seed")


def runs_csv(rows: list[dict[str, Any]], header: bool = True) -> str:
    """One row per flight, every value with repr's round-trip digits (re-flown exactly; the
    dispersed inputs and outcomes have :data:`DIGITS` significant digits)."""
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, list(rows[0]), lineterminator="\n")
    if header:
        writer.writeheader()
    for row in rows:
        writer.writerow({k: repr(v) if isinstance(v, float) else v for k, v in row.items()})
    return buffer.getvalue()


def read_runs(path: str | Path) -> list[dict[str, Any]]:
    """The rows of a runs.csv, every value as it was written (repr round-trips floats)."""
    with Path(path).open(encoding="utf-8", newline="") as stream_:
        rows = list(csv.DictReader(stream_))
    return [{k: (int(v) if k in INTEGERS else float(v)) for k, v in r.items()} for r in rows]


# ------------------------------------------------------------------------------ running


@dataclass(frozen=True)
class Job:
    """What every flight of a run shares: the plan, the nominal model and its document, the
    coefficients' name and the configuration."""

    plan: Plan
    model: AeroModel
    document: dict
    source: str
    config: MonteCarloConfig

    def fly(self, index: int) -> dict[str, Any]:
        row, drawn = draw(self.model, self.config.seed, index, self.config.dispersions)
        return fly_row(self.plan, row, self.source, self.config.roughness, model=drawn)


def _raise_exit(signum, frame) -> None:
    """SIGTERM as SystemExit: unwinds the flight, so its temporary folder is removed (held
    while the folder is made or removed, :func:`_flight_folder`)."""
    if _HELD.depth:
        _HELD.signum = signum
        return
    raise SystemExit(128 + signum)


def exit_on_sigterm() -> None:
    signal.signal(signal.SIGTERM, _raise_exit)


def prepare(coefficients: str | Path, vehicle: str | Path, config: MonteCarloConfig, directory):
    """The :class:`Job` of a run, its plan's roots under `directory`."""
    from tvcaero.control import require_extra

    require_extra()
    model = AeroModel.from_json(coefficients)
    p = plan(model, read_vehicle(vehicle), directory, str(coefficients))
    return Job(p, model, copy.deepcopy(dict(model.document)), str(coefficients), config)


def fly_chunk(
    coefficients: str | Path, vehicle: str | Path, config: MonteCarloConfig, chunk: int, output
) -> None:
    """Chunk `chunk`'s flights (indices chunk·config.chunk up to the next chunk or N), one
    process: its rows, without the header, written to `output` (atomically)."""
    exit_on_sigterm()
    start = chunk * config.chunk
    stop = min(config.flights, start + config.chunk)
    if start >= stop:
        raise ConfigError(f"chunk {chunk}: beyond the {config.flights} flights")
    with tempfile.TemporaryDirectory(prefix="tvcaero-plan-") as directory:
        job = prepare(coefficients, vehicle, config, directory)
        rows = [job.fly(i) for i in range(start, stop)]
    write_atomic(output, runs_csv(rows, header=False))


def chunk_count(config: MonteCarloConfig) -> int:
    return -(-config.flights // config.chunk)


def header(coefficients: str | Path, config: MonteCarloConfig) -> str:
    """runs.csv's header line (the columns of a row: draws and outcomes)."""
    model = AeroModel.from_json(coefficients)
    row, _ = draw(model, config.seed, 0, config.dispersions)
    return ",".join([*row, *OUTCOMES]) + "\n"


def gather(
    coefficients: str | Path,
    vehicle: str | Path,
    config: MonteCarloConfig,
    chunks: list[str | Path],
    output: str | Path,
) -> list[dict[str, Any]]:
    """runs.csv (the header, then the chunks' rows in order), summary.md, dispersions.png and
    sensitivity.png into `output`."""
    text = header(coefficients, config) + "".join(
        Path(c).read_text(encoding="utf-8") for c in chunks
    )
    out = Path(output)
    write_atomic(out / "runs.csv", text)
    rows = read_runs(out / "runs.csv")
    if [r["index"] for r in rows] != list(range(config.flights)):
        raise ConfigError(
            f"{out / 'runs.csv'}: the chunks do not hold flights 0–{config.flights - 1}"
        )
    publish_results(rows, coefficients, vehicle, config, out)
    return rows


def publish_results(rows, coefficients, vehicle, config: MonteCarloConfig, out: Path) -> None:
    """summary.md, dispersions.png and sensitivity.png of `rows` into `out`; the sensitivity
    leaves out the model-form draws z of coefficients whose file has no model-form term
    (they do not enter the flight)."""
    from tvcaero.control.figure import dispersions_figure, sensitivity_figure
    from tvcaero.control.statistics import summary

    tvc = read_vehicle(vehicle).tvc
    assert tvc is not None
    blocks = AeroModel.from_json(coefficients).document["coefficients"]
    unused = {f"z.{n}" for n in STATIC if blocks[n]["prediction"]["model_form_percent"] == 0}
    inputs = [c for c in rows[0] if c not in OUTCOMES and c not in INTEGERS and c not in unused]
    aero = {n: blocks[n]["prediction"] for n in STATIC}
    write_atomic(out / "summary.md", summary(rows, config, inputs, tvc, aero))
    dispersions_figure(rows, math.degrees(tvc.gimbal_limit), out / "dispersions.png")
    sensitivity_figure(rows, inputs, out / "sensitivity.png")


_JOB: list[Job] = []


def _worker_init() -> None:
    exit_on_sigterm()
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent ends the pool


def _fly_index(index: int) -> dict[str, Any]:
    return _JOB[0].fly(index)


def run(
    coefficients: str | Path,
    vehicle: str | Path,
    output: str | Path,
    config: MonteCarloConfig = MonteCarloConfig(),
    workers: int | None = None,
    progress: bool = False,
) -> list[dict[str, Any]]:
    """Fly config.flights flights in `workers` processes (default: every core); write
    runs.csv, summary.md and the figures into `output`. SIGTERM and SIGINT end the workers
    (and their flights' temporary folders) and write nothing."""
    import os
    from multiprocessing import get_all_start_methods, get_context

    exit_on_sigterm()
    workers = workers or os.cpu_count() or 1
    with tempfile.TemporaryDirectory(prefix="tvcaero-plan-") as directory:
        _JOB[:] = [prepare(coefficients, vehicle, config, directory)]
        context = get_context("fork" if "fork" in get_all_start_methods() else None)
        pool = context.Pool(workers, _worker_init)
        try:
            flights = pool.imap(_fly_index, range(config.flights))
            if progress:
                from tqdm import tqdm

                flights = tqdm(flights, total=config.flights, unit="flight", smoothing=0.05)
            rows = list(flights)
            pool.close()
        except BaseException:
            pool.terminate()  # SIGTERM to each worker: its flight unwinds, its folder goes
            raise
        finally:
            pool.join()
            _JOB.clear()
    out = Path(output)
    write_atomic(out / "runs.csv", runs_csv(rows))
    publish_results(rows, coefficients, vehicle, config, out)
    return rows


def run_command(args) -> str:
    """``tvcaero montecarlo`` (its argparse namespace): run, return summary.md's text."""
    from tvcaero.settings.config import validate_config
    from tvcaero.settings.configfile import read_config as read_files

    merged, locator = read_files(args.config) if args.config else ({}, None)
    section = merged.get("montecarlo", {})
    if args.config:
        validate_config(merged, locator.at)
    config = read_config(section, locator.at if locator else str)
    overrides = {k: getattr(args, k) for k in ("flights", "seed") if getattr(args, k) is not None}
    config = replace(config, **overrides)
    if config.flights < 1:
        raise ConfigError(f"--flights {config.flights}: the number of flights must be at least 1")
    run(args.coefficients, args.vehicle, args.output, config, args.workers, progress=True)
    return (Path(args.output) / "summary.md").read_text(encoding="utf-8")


def main(argv: list[str] | None = None) -> None:
    """The workflow's steps: ``python -m tvcaero.control.montecarlo chunk LOG COEFFICIENTS
    VEHICLE SETTINGS INDEX OUTPUT`` and ``… gather LOG COEFFICIENTS VEHICLE SETTINGS OUTPUT
    CHUNK…`` (SETTINGS: the ``montecarlo`` section as JSON)."""
    import json
    import sys

    from tvcaero.logs import run_logged

    args = list(sys.argv[1:] if argv is None else argv)
    usage = (
        "usage: python -m tvcaero.control.montecarlo chunk LOG COEFFICIENTS VEHICLE SETTINGS"
        " INDEX OUTPUT | gather LOG COEFFICIENTS VEHICLE SETTINGS OUTPUT CHUNK..."
    )
    if len(args) < 6 or args[0] not in ("chunk", "gather"):
        raise SystemExit(usage)
    command, log, coefficients, vehicle, settings, *rest = args

    def step():
        config = read_config(json.loads(settings), lambda key: f"config {key}")
        if command == "chunk":
            fly_chunk(coefficients, vehicle, config, int(rest[0]), rest[1])
        else:
            gather(coefficients, vehicle, config, rest[1:], rest[0])

    run_logged(log, step)


if __name__ == "__main__":
    main()
