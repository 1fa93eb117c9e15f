"""The design loop on a known truth (issue 24; :mod:`tvcaero.design.loop`): the envelope-
weighted relative RMS error of the published fits of C_L and C_M against the number of CFD
cases, from a 6-case seed to 18, for the suggested sequence (:func:`tvcaero.design.suggest.
suggest`, one case at a time), a random one (uniform over the feasible region), and the
paper's 18-case grid, each the mean over the seeds; for each of the two fits the design can be
for (config ``design.fit_weighting``): ``none``, the paper's unweighted least squares, and
``envelope``, least squares weighted by each case's share of the envelope (docs/design.md).
The grid is always also fitted the paper's way. The envelope is the committed crosswind
flight's (tests/data/design/crosswind_envelope.csv). ``python -m bench.bench_design [SEEDS]``
(default 20; about half a minute per seed and fit on a loaded two-core machine). The tables
are written to ``bench/results/bench_design.json`` (the site's design page renders them).
"""

from __future__ import annotations

import logging
import sys
from pathlib import Path

import numpy as np

from bench.results import Recorder
from tvcaero.design import loop
from tvcaero.design.envelope import read_envelope
from tvcaero.design.suggest import DesignSettings, Region

ENVELOPE = Path(__file__).resolve().parent.parent / "tests/data/design/crosswind_envelope.csv"
#: The table of each fit_weighting in the result file.
TABLES = {"none": "curves", "envelope": "curves_weighted"}


def curves_of(fit_weighting: str, seeds: int) -> tuple[loop.Curves, dict]:
    """The loop with `fit_weighting`, its printed table and its recorded values."""
    settings = DesignSettings(fit_weighting=fit_weighting)
    curves = loop.run(
        loop.nonlinear_truth(), read_envelope(ENVELOPE), Region(), seeds=seeds, settings=settings
    )
    suggested, random = curves.suggested.mean(axis=0), curves.random.mean(axis=0)
    grid, same = float(curves.grid.mean()), float(curves.grid_same_fit.mean())
    print(f"design loop, fit_weighting {fit_weighting}, {seeds} seeds: envelope-weighted "
          "relative RMS error [%] (mean)")  # fmt: skip
    print(f"{'cases':>5} {'suggested':>10} {'random':>10} {'grid':>10}")
    for count, ours, theirs in zip(curves.counts, suggested, random, strict=True):
        print(f"{count:>5} {100 * ours:>10.2f} {100 * theirs:>10.2f} "
              f"{100 * grid if count == 18 else float('nan'):>10.2f}")  # fmt: skip
    reach = next((c for c, e in zip(curves.counts, suggested, strict=True) if e <= grid), None)
    print(
        f"the grid's 18 cases (the paper's fit): {100 * grid:.2f} %, fitted as the sequences "
        f"{100 * same:.2f} %; the suggested sequence reaches the paper's grid with "
        f"{reach if reach is not None else 'more than 18'} cases; at 18 cases it is "
        f"{grid / suggested[-1]:.2f}x more accurate than the grid, random "
        f"{grid / random[-1]:.2f}x (per-seed spread of the suggested at 18: "
        f"{100 * np.std(curves.suggested[:, -1]):.2f} %)"
    )
    values = dict(
        counts=[int(c) for c in curves.counts],
        suggested=[float(e) for e in suggested],
        random=[float(e) for e in random],
        grid=grid,
        grid_same_fit=same,
        reach=reach,
        spread_at_18=float(np.std(curves.suggested[:, -1])),
    )
    return curves, values


def main(argv: list[str] | None = None) -> None:
    args = sys.argv[1:] if argv is None else argv
    seeds = int(args[0]) if args else 20
    recorder = Recorder(
        "bench_design",
        args,
        ("numpy", "scipy", "lmfit"),
        f"not a time: envelope-weighted errors on a known truth, the mean over {seeds} seeds",
    )
    logging.getLogger("tvcaero").setLevel(logging.ERROR)  # the refits' convergence notes
    recorder.values["seeds"] = seeds
    for fit_weighting, table in TABLES.items():
        curves, values = curves_of(fit_weighting, seeds)
        recorder.table(
            table,
            ["cases", "suggested [%]", "random [%]", "paper's grid [%]"],
            [
                [
                    f"{count}{' (seed)' if count == curves.counts[0] else ''}",
                    f"{100 * ours:.2f}",
                    f"{100 * theirs:.2f}",
                    f"{100 * values['grid']:.2f}" if count == 18 else "",
                ]
                for count, ours, theirs in zip(
                    curves.counts, values["suggested"], values["random"], strict=True
                )
            ],
        )
        if fit_weighting == "none":
            recorder.values.update(values)
        else:
            recorder.values[fit_weighting] = values
    recorder.write()


if __name__ == "__main__":
    main()
