"""AeroModel.sample: the time per drawn model against building a model from the file.

``sample(n)`` gives n models with the static parameters of ensemble rows, sharing everything
else with the parent and re-validating nothing; a Monte Carlo run that built each model from the
JSON instead would pay the file read and the schema check every time. Both are measured here,
with the models' first evaluation, in one run: ``python -m bench.bench_sample [coefficients]``
(default ``fits/coefficients.json``, which must be of schema 1.3.0: written by this tvcaero).
The result is written to ``bench/results/bench_sample.json`` (the table of the site's Theory
page).
"""

from __future__ import annotations

import sys
from pathlib import Path

from bench.results import Recorder
from bench.timing import best_of
from tvcaero import AeroModel
from tvcaero.fit.document import load_json

COEFFICIENTS = Path(__file__).resolve().parent.parent / "fits" / "coefficients.json"


def main(argv: list[str] | None = None) -> None:
    args = sys.argv[1:] if argv is None else argv
    path = Path(args[0]) if args else COEFFICIENTS
    recorder = Recorder("bench_sample", args, ("jsonschema", "numpy"), "wall clock, fastest of 5")
    model = AeroModel.from_json(path)
    if "ensemble" not in model.document["coefficients"]["CL"]:
        print(f"sample: {path} has no ensemble (schema before 1.3.0): run snakemake first")
        return
    draws = 1000
    per_draw = best_of(lambda: model.sample(draws, seed=1), 5) / draws
    from_json = best_of(lambda: AeroModel.from_json(path), 5)
    document = load_json(path)
    validated = best_of(lambda: AeroModel(document), 5)
    print(
        f"AeroModel.sample: {per_draw * 1e6:.1f} us per drawn model; from the JSON file "
        f"{from_json * 1e3:.1f} ms per model (of which the schema check of the loaded document "
        f"{validated * 1e3:.1f} ms): ratio {from_json / per_draw:.0f}"
    )
    recorder.table(
        "speed",
        ["One model", "Time", "Ratio to a drawn model"],
        [
            [f"drawn by `sample({draws})`", f"{per_draw * 1e6:.1f} µs", "1"],
            [
                "built from the JSON file (`AeroModel.from_json`)",
                f"{from_json * 1e3:.1f} ms",
                f"{from_json / per_draw:.0f}",
            ],
            [
                "of which the schema check of the loaded document (`AeroModel(document)`)",
                f"{validated * 1e3:.1f} ms",
                f"{validated / per_draw:.0f}",
            ],
        ],
    )
    recorder.values.update(per_draw=per_draw, from_json=from_json, validated=validated)
    recorder.write()


if __name__ == "__main__":
    main()
