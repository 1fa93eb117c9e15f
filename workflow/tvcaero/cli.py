"""The ``tvcaero`` command line: a number from the model without writing code.

``tvcaero eval --coefficients fits/coefficients.json --alpha 3 --velocity 180 --altitude 1500``
prints the coefficients and loads at one flight state (``--json`` for a machine-readable
object); ``tvcaero example DIR`` writes the bundled example's Fluent exports.
"""

from __future__ import annotations

import argparse
import json
import sys
import warnings
from collections.abc import Sequence

from .errors import TvcaeroError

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


def evaluate(args: argparse.Namespace) -> dict[str, float]:
    """Coefficients and loads at the state the arguments describe."""
    from .model import AeroModel

    model = AeroModel.from_json(args.coefficients)
    loads = model.loads(
        args.alpha, args.velocity, args.altitude, args.pitch_rate, args.roll_rate, args.x_cg
    )
    coefficients = model.coefficients(
        args.alpha, loads["mach"], args.pitch_rate, args.roll_rate, args.velocity, args.x_cg
    )
    return {key: float(value) for key, value in (coefficients | loads).items()}


def _print_table(values: dict[str, float], args: argparse.Namespace) -> None:
    print(
        f"alpha = {args.alpha:g} deg, V = {args.velocity:g} m/s, altitude = {args.altitude:g} m, "
        f"q = {args.pitch_rate:g} rad/s, p = {args.roll_rate:g} rad/s"
    )
    for key, label, unit in _ROWS:
        print(f"  {label:<36} {values[key]:>14.6g} {unit}")


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="tvcaero", description=__doc__.split("\n\n")[0])
    commands = parser.add_subparsers(dest="command", required=True)
    ev = commands.add_parser("eval", help="coefficients and loads at one flight state")
    ev.add_argument("--coefficients", default="fits/coefficients.json", help="coefficients JSON")
    ev.add_argument("--alpha", type=float, required=True, help="angle of attack [deg]")
    ev.add_argument("--velocity", type=float, required=True, help="airspeed [m/s]")
    ev.add_argument("--altitude", type=float, required=True, help="geometric altitude [m]")
    ev.add_argument("--pitch-rate", type=float, default=0.0, help="pitch rate q [rad/s]")
    ev.add_argument("--roll-rate", type=float, default=0.0, help="roll rate p [rad/s]")
    ev.add_argument(
        "--x-cg",
        type=float,
        default=None,
        help="CG from the nose tip [m] (default: the fitted one)",
    )
    ev.add_argument("--json", action="store_true", help="print one JSON object")
    ex = commands.add_parser("example", help="write the bundled example's Fluent exports")
    ex.add_argument("directory", nargs="?", default="cfd_exports")
    ex.add_argument("--alphas", type=float, nargs="+", help="angles of attack [deg]")
    ex.add_argument("--machs", type=float, nargs="+", help="Mach numbers")
    args = parser.parse_args(argv)
    try:
        if args.command == "example":
            from .example import ALPHAS_DEG, MACHS, write_example

            grid = (args.alphas or ALPHAS_DEG, args.machs or MACHS)
            for path in write_example(args.directory, *grid):
                print(path)
            return 0
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            values = evaluate(args)
        for warning in caught:
            print(f"tvcaero: warning: {warning.message}", file=sys.stderr)
    except (TvcaeroError, OSError) as e:
        print(f"tvcaero: error: {e}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(values, indent=2))
    else:
        _print_table(values, args)
    return 0


if __name__ == "__main__":
    sys.exit(main())
