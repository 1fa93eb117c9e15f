"""The ``tvcaero`` command line: a number from the model without writing code.

``tvcaero eval --coefficients fits/coefficients.json --alpha 3 --velocity 180 --altitude 1500``
prints the coefficients and loads at one flight state (``--json`` for a machine-readable
object, :func:`json_document`); ``tvcaero example DIR`` writes the bundled example's Fluent
exports; ``tvcaero export jsbsim --output DIR`` writes a JSBSim root (:mod:`tvcaero.export.jsbsim`);
``tvcaero envelope`` and ``tvcaero suggest --n K`` say where the model is used and which CFD
cases to run next (:mod:`tvcaero.design`).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import warnings
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

from tvcaero.errors import TvcaeroError

if TYPE_CHECKING:  # the model imports NumPy: only `eval` needs it
    from tvcaero.model.evaluator import AeroModel

_ROWS = (
    ("mach", "Mach number", "-"),
    ("density", "air density", "kg/m^3"),
    ("dynamic_pressure", "dynamic pressure", "Pa"),
    ("CL", "CL (static, Eq 3)", "-"),
    ("CD", "CD (static, Eq 4)", "-"),
    ("CM", "CM (static, Eq 6, restoring +)", "-"),
    ("CL_q", "CL_q (pitch rate, Eq 12)", "-"),
    ("CM_q", "CM_q (pitch rate, Eq 13)", "-"),
    ("Cl_p", "Cl_p (roll rate, Eq 14; opposes p)", "-"),
    ("CL_total", "CL total (Eq 1a)", "-"),
    ("CD_total", "CD total (Eq 1b)", "-"),
    ("CM_total", "CM total (Eq 1c)", "-"),
    ("Cl_total", "Cl total (Eq 1d)", "-"),
    ("lift", "lift", "N"),
    ("drag", "drag", "N"),
    ("pitching_moment", "pitching moment (restoring +)", "N*m"),
    ("rolling_moment", "rolling moment", "N*m"),
)


#: The state's inputs: (argument, JSON key = the AeroModel argument, unit).
_INPUTS = (
    ("alpha", "alpha_deg", "deg"),
    ("velocity", "velocity", "m/s"),
    ("altitude", "altitude", "m"),
    ("pitch_rate", "pitch_rate", "rad/s"),
    ("roll_rate", "roll_rate", "rad/s"),
    ("x_cg", "x_cg", "m"),
)


def json_document(values: dict[str, float], args: argparse.Namespace, x_cg: float) -> dict:
    """What ``eval --json`` prints: ``{"coefficients": file, "inputs": {...}, "values": {...},
    "units": {...}}``. ``inputs`` and ``values`` are keyed by AeroModel's argument and result
    names, ``units`` holds the unit of every key of both ("1" for a dimensionless one);
    ``inputs.x_cg`` is the moment centre used (the fitted CG when --x-cg is not given)."""
    inputs = {key: float(getattr(args, name)) for name, key, _ in _INPUTS if name != "x_cg"}
    inputs["x_cg"] = x_cg
    units = {key: unit for _, key, unit in _INPUTS}
    units.update({key: "1" if unit == "-" else unit for key, _, unit in _ROWS})
    return {
        "coefficients": str(args.coefficients),
        "inputs": inputs,
        "values": {key: values[key] for key, _, _ in _ROWS},
        "units": units,
    }


def finite_float(text: str) -> float:
    """An argparse type: a finite number (``nan``, ``inf`` are refused with argparse's
    message naming the option)."""
    value = float(text)
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r} is not a finite number")
    return value


def evaluate(model: AeroModel, args: argparse.Namespace) -> dict[str, float]:
    """Coefficients and loads of `model` at the state the arguments describe."""
    loads = model.loads(
        args.alpha, args.velocity, args.altitude, args.pitch_rate, args.roll_rate, args.x_cg
    )
    coefficients = model.coefficients(
        args.alpha, loads["mach"], args.pitch_rate, args.roll_rate, args.velocity, args.x_cg
    )
    values = {key: float(value) for key, value in (coefficients | loads).items()}
    bad = [key for key, value in values.items() if not math.isfinite(value)]
    if bad:  # finite inputs inside max_mach give finite numbers: this is a bug, not bad input
        raise RuntimeError(
            f"the model returned non-finite {', '.join(bad)} at a valid state: a bug in tvcaero; "
            "please report it with this command line"
        )
    return values


def _print_table(values: dict[str, float], args: argparse.Namespace) -> None:
    print(
        f"alpha = {args.alpha:g} deg, V = {args.velocity:g} m/s, altitude = {args.altitude:g} m, "
        f"q = {args.pitch_rate:g} rad/s, p = {args.roll_rate:g} rad/s"
    )
    for key, label, unit in _ROWS:
        print(f"  {label:<36} {values[key]:>14.6g} {unit}")


def main(argv: Sequence[str] | None = None) -> int:
    from tvcaero.version import version

    parser = argparse.ArgumentParser(prog="tvcaero", description=__doc__.split("\n\n")[0])
    parser.add_argument("--version", action="version", version=f"%(prog)s {version()}")
    commands = parser.add_subparsers(dest="command", required=True)
    _add_eval(commands)
    _add_example(commands)
    _add_export(commands)
    _add_montecarlo(commands)
    _add_design(commands)
    args = parser.parse_args(argv)
    try:
        if args.command == "envelope":
            from tvcaero.design.command import envelope_command

            paths = envelope_command(args)
            return _output(lambda: print(*paths, sep="\n"))
        if args.command == "suggest":
            from tvcaero.design.command import suggest_command

            report = suggest_command(args)
            return _output(lambda: print(report, end=""))
        if args.command == "montecarlo":
            from tvcaero.control.montecarlo import run_command

            summary = run_command(args)
            return _output(lambda: print(summary, end=""))
        if args.command == "export":
            from tvcaero.export.jsbsim import write_jsbsim

            name = write_jsbsim(args.coefficients, args.vehicle, args.output)
            return _output(lambda: print(name))
        if args.command == "example":
            paths = _write_example(args)
            return _output(lambda: print(*paths, sep="\n"))
        from tvcaero.model.evaluator import AeroModel

        model = AeroModel.from_json(args.coefficients)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            values = evaluate(model, args)
        for warning in caught:
            print(f"tvcaero: warning: {warning.message}", file=sys.stderr)
    except (TvcaeroError, OSError, RuntimeError) as e:
        print(f"tvcaero: error: {e}", file=sys.stderr)
        return 2
    if args.json:
        x_cg = model.cg_from_nose if args.x_cg is None else args.x_cg
        text = json.dumps(json_document(values, args, x_cg), indent=2, allow_nan=False)
        return _output(lambda: print(text))
    return _output(lambda: _print_table(values, args))


def _add_eval(commands) -> None:
    """``tvcaero eval --alpha … --velocity … --altitude …``."""
    ev = commands.add_parser("eval", help="coefficients and loads at one flight state")
    ev.add_argument("--coefficients", default="fits/coefficients.json", help="coefficients JSON")
    number = finite_float
    ev.add_argument("--alpha", type=number, required=True, help="angle of attack [deg]")
    ev.add_argument("--velocity", type=number, required=True, help="airspeed [m/s]")
    ev.add_argument("--altitude", type=number, required=True, help="geometric altitude [m]")
    ev.add_argument("--pitch-rate", type=number, default=0.0, help="pitch rate q [rad/s]")
    ev.add_argument("--roll-rate", type=number, default=0.0, help="roll rate p [rad/s]")
    ev.add_argument(
        "--x-cg",
        type=number,
        default=None,
        help="CG from the nose tip [m] (default: the fitted one)",
    )
    ev.add_argument(
        "--json",
        action="store_true",
        help="print one JSON object: coefficients (file), inputs, values, units",
    )


def _add_example(commands) -> None:
    """``tvcaero example [DIRECTORY] [--form fluent|openfoam|su2]``."""
    ex = commands.add_parser("example", help="write the bundled example's CFD exports")
    ex.add_argument("directory", nargs="?", default="cfd_exports")
    ex.add_argument("--alphas", type=float, nargs="+", help="angles of attack [deg]")
    ex.add_argument("--machs", type=float, nargs="+", help="Mach numbers")
    ex.add_argument(
        "--form",
        choices=("fluent", "openfoam", "su2"),
        default="fluent",
        help="fluent: force tables and report files (default); openfoam: OpenFOAM case folders, "
        "into DIRECTORY/openfoam; su2: SU2 histories and cfgs, into DIRECTORY/su2",
    )


def _write_example(args) -> list:
    """The example's files in the form `args.form`, written into `args.directory`."""
    from tvcaero.example.openfoam import write_openfoam_example
    from tvcaero.example.su2 import write_su2_example
    from tvcaero.example.table2 import ALPHAS_DEG, MACHS, write_example

    write = {
        "fluent": write_example,
        "openfoam": write_openfoam_example,
        "su2": write_su2_example,
    }[args.form]
    return write(args.directory, args.alphas or ALPHAS_DEG, args.machs or MACHS)


def _add_export(commands) -> None:
    """``tvcaero export jsbsim --coefficients … --vehicle … --output DIR``."""
    export = commands.add_parser("export", help="write the model for another tool")
    tools = export.add_subparsers(dest="tool", required=True)
    jsb = tools.add_parser(
        "jsbsim", help="a JSBSim root directory (aircraft, engine); prints its name"
    )
    jsb.add_argument("--coefficients", default="fits/coefficients.json", help="coefficients JSON")
    jsb.add_argument("--vehicle", default="examples/data/vehicle.yaml", help="vehicle YAML")
    jsb.add_argument("--output", required=True, help="the JSBSim root directory to write")


def _add_montecarlo(commands) -> None:
    """``tvcaero montecarlo``: closed-loop JSBSim flights over the fit's uncertainty."""
    mc = commands.add_parser(
        "montecarlo", help="N closed-loop JSBSim flights over the fit's uncertainty"
    )
    mc.add_argument("--coefficients", default="fits/coefficients.json", help="coefficients JSON")
    mc.add_argument("--vehicle", default="examples/data/vehicle.yaml", help="vehicle YAML")
    mc.add_argument("--output", default="fits/montecarlo", help="folder for runs.csv, …")
    mc.add_argument(
        "--config",
        default="config.yaml",
        help="config file whose montecarlo section sets N, the seed and the dispersions "
        "(default config.yaml; '' for the defaults)",
    )
    mc.add_argument("--flights", type=int, default=None, help="number of flights (overrides)")
    mc.add_argument("--seed", type=int, default=None, help="seed of every draw (overrides)")
    mc.add_argument("--workers", type=int, default=None, help="processes (default: all cores)")


def _add_design(commands) -> None:
    """``tvcaero envelope`` and ``tvcaero suggest --n K`` (:mod:`tvcaero.design`)."""
    for name, text in (
        ("envelope", "where the model is used: envelope.csv and envelope.png"),
        ("suggest", "the next CFD cases and why: suggested.csv, suggested.md"),
    ):
        sub = commands.add_parser(name, help=text)
        sub.add_argument("--config", default="config.yaml", help="config file ('' for defaults)")
        sub.add_argument("--cases", default="fits/cases.csv", help="the cases table")
        sub.add_argument("--output", default="fits/design", help="folder to write into")
        if name == "envelope":
            sub.add_argument("--coefficients", default="fits/coefficients.json")
            sub.add_argument("--vehicle", default="examples/data/vehicle.yaml")
        else:
            sub.add_argument("--n", type=int, default=3, help="number of cases (default 3)")
            sub.add_argument("--envelope", default="fits/design/envelope.csv")


def _output(write: Callable[[], None]) -> int:
    """Run `write` (printing to stdout) and flush; a reader that closed the pipe early
    (``| head -1``) ends the command quietly, as Python's documentation of SIGPIPE recommends:
    stdout goes to devnull so that the flush at exit cannot raise again."""
    try:
        write()
        sys.stdout.flush()
    except BrokenPipeError:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
