"""Fly the example vehicle closed loop in JSBSim: fins only, TVC on, TVC on without
aerodynamics, in a 3 m/s crosswind with a 0.25° thrust misalignment.

    python examples/fly_jsbsim_tvc.py [--coefficients fits/coefficients.json]
                                      [--vehicle examples/data/vehicle.yaml] [--output fits/tvc]

Needs the optional extra: ``pip install -e '.[tvc]'`` (without it, the script says so).
Writes ``closed_loop.png`` (pitch attitude, α, the gimbal angles and their limit against
time) and ``closed_loop.csv`` (each flight's apogee, peak α and q̄·α, peak gimbal, time at
the gimbal and rate limits, peak attitude error, pointing at burnout, fraction outside the
fitted range: docs/montecarlo.md) into the output folder, each file atomically; prints the
CSV.
``snakemake tvc`` builds the same under ``build/tvc/`` and publishes them into ``fits/tvc/``.
See :mod:`tvcaero.control` for the model, the controller and the flight.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--coefficients", default=ROOT / "fits" / "coefficients.json")
    parser.add_argument("--vehicle", default=ROOT / "examples" / "data" / "vehicle.yaml")
    parser.add_argument("--output", default=ROOT / "fits" / "tvc")
    args = parser.parse_args(argv)
    from tvcaero.control.closed_loop import run  # says how to install jsbsim and control
    from tvcaero.errors import TvcaeroError
    from tvcaero.model.evaluator import ExtrapolationWarning

    warnings.simplefilter("ignore", ExtrapolationWarning)  # α beyond 5° at lift-off
    try:
        run(args.coefficients, args.vehicle, args.output)
    except TvcaeroError as e:
        print(e, file=sys.stderr)
        return 1
    print((Path(args.output) / "closed_loop.csv").read_text(encoding="utf-8"), end="")
    return 0


if __name__ == "__main__":
    sys.exit(main())
