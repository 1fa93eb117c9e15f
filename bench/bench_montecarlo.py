"""The CPU time of one Monte Carlo flight against the bare-JSBSim floor, in one run.

``python -m bench.bench_montecarlo [pairs]`` (default 15):

- floor: the fins-only root (no controller, gimbal fixed at 0) loaded and stepped to apogee
  at the flights' step, reading only the height each step (the least a flight loop does);
- flight: a Monte Carlo flight (``Job.fly``) all of it: drawing its row and model, writing
  the root of the drawn vehicle with the controller's and the wind's components (in a folder
  of the workflow's chunk jobs' $TMPDIR, :func:`tvcaero.control.flight_tmpdir`), loading it,
  flying to apogee off the rail with the controller in JSBSim, recording and computing the
  outcomes;
- draw: :func:`tvcaero.control.montecarlo.draw` of flight 9,999 (O(1) in the index).

CPU time of this process (``time.process_time``), so a busy machine disturbs it less than the
wall clock. On a shared machine the CPU time of the same work still varies by ±20 % with the
load, so floor and flight are measured in alternation (`pairs` times one floor, one flight,
flights 0, 1, …): both see the same load; the minimum and the median of each are printed,
and the ratio flight/floor of the medians is what the issue's target (≤ 1.3) is about. The
result is written to ``bench/results/bench_montecarlo.json`` (the table of the site's Monte
Carlo page).
"""

from __future__ import annotations

import math
import statistics
import sys
import tempfile
import time
import warnings
from pathlib import Path

from bench.results import Recorder

ROOT = Path(__file__).resolve().parent.parent

COEFFICIENTS = ROOT / "fits" / "coefficients.json"
VEHICLE = ROOT / "examples" / "data" / "vehicle.yaml"


def cpu_best(function, repeats: int = 3) -> float:
    """The least CPU time of `repeats` calls of `function()` [s]."""
    times = []
    for _ in range(repeats):
        start = time.process_time()
        function()
        times.append(time.process_time() - start)
    return min(times)


def bare(root: str, name: str) -> None:
    from tvcaero.control.flight import start
    from tvcaero.settings.english_units import M_PER_FT

    fdm = start(root, name)
    height = fdm.get_property_manager().get_node("position/h-agl-ft").get_double_value
    top, drop = -math.inf, 3.0 / M_PER_FT
    while fdm.get_sim_time() < 60.0:
        fdm.run()
        h = height()
        if h > top:
            top = h
        elif h < top - drop:
            break


def main(argv: list[str] | None = None) -> None:
    args = sys.argv[1:] if argv is None else argv
    pairs = int(args[0]) if args else 15
    recorder = Recorder(
        "bench_montecarlo",
        args,
        ("jsbsim", "numpy"),
        f"CPU time of this process, {pairs} floor and flight pairs measured in alternation",
    )
    from tvcaero.control import flight_tmpdir, montecarlo
    from tvcaero.control.flight import DT
    from tvcaero.model.evaluator import ExtrapolationWarning

    warnings.simplefilter("ignore", ExtrapolationWarning)
    config = montecarlo.MonteCarloConfig()
    floors, flights = [], []
    tempfile.tempdir = flight_tmpdir()  # the flights' folders where the chunk jobs put them
    with tempfile.TemporaryDirectory() as directory:
        job = montecarlo.prepare(COEFFICIENTS, VEHICLE, config, directory)
        p = job.plan
        job.fly(0)  # the first flight's imports and caches are not a flight's cost
        for i in range(pairs):
            floors.append(cpu_best(lambda: bare(p.root, p.name), 1))
            flights.append(cpu_best(lambda i=i: job.fly(i), 1))
    draw = cpu_best(lambda: montecarlo.draw(job.model, 1, 9999, config.dispersions), 5)
    floor, flight = statistics.median(floors), statistics.median(flights)
    print(
        f"Monte Carlo flight at dt = {DT * 1e3:g} ms, {pairs} pairs: flight median "
        f"{flight:.3f} s CPU (min {min(flights):.3f}); bare-JSBSim floor median {floor:.3f} s "
        f"(min {min(floors):.3f}); ratio of the medians {flight / floor:.2f} (of the minima "
        f"{min(flights) / min(floors):.2f}; target <= 1.3); draw of flight 9999: "
        f"{draw * 1e3:.2f} ms"
    )
    recorder.table(
        "speed",
        ["", "CPU per flight: median (least)", "ratio to the floor: of the medians (of the least)"],
        [
            [
                "bare-JSBSim floor: the fins-only root loaded and stepped to apogee, reading only "
                "the height",
                f"{floor:.3f} s ({min(floors):.3f} s)",
                "1",
            ],
            [
                "a Monte Carlo flight, all of it: draw, write the drawn root, load, fly with the "
                "controller and the wind components, record, outcomes",
                f"{flight:.3f} s ({min(flights):.3f} s)",
                f"{flight / floor:.2f} ({min(flights) / min(floors):.2f})",
            ],
        ],
    )
    recorder.values.update(step=DT, floors=floors, flights=flights, draw=draw)
    recorder.write()


if __name__ == "__main__":
    main()
