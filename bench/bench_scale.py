"""The workflow at scale, this checkout side by side with another (the previous main): cold runs
of force-table sweeps of the example, the marginal cost per added case, the rerun after one
export got a new CFD result (the case cache), and the size of Snakemake's ``.snakemake/metadata``.

``python -m bench.bench_scale --against CHECKOUT [--sizes 180 1800 5400]`` (CHECKOUT: a
worktree of the commit to compare with, e.g. ``git worktree add /tmp/previous <commit>``).
Each size's sweep is generated once per checkout by that checkout's own generator
(``tvcaero example --alphas … --machs …``, as ``bench.bench_workflow`` makes its sweeps), then
run from nothing, this checkout and the other in turn at each size so that both see the same
load, each importing its own tvcaero (``PYTHONPATH``). Printed and written to
``bench/results/bench_scale.json`` (the table of the site's workflow page), with the issue's
targets: 1,800 cases cold ≤ 8 s, ≤ 3 ms per added case, the rewritten export ≤ 0.5× the cold
run at 1,800 cases, metadata ≤ 4 MB at 5,400 exports.
"""

from __future__ import annotations

import argparse
import itertools
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from bench.bench_workflow import SWEEPS, copy_workflow, new_cfd_result, run
from bench.results import Recorder

ROOT = Path(__file__).resolve().parent.parent


def sweep(directory: Path, size: int, env: dict[str, str]) -> None:
    """The force-table sweep of `size` cases in `directory`'s cfd_exports/, by its tvcaero."""
    alphas, machs = SWEEPS[size]
    exports = directory / "cfd_exports"
    shutil.rmtree(exports)
    subprocess.run(
        [sys.executable, "-m", "tvcaero.cli", "example", str(exports), "--alphas"]
        + [str(5 * i / (alphas - 1)) for i in range(alphas)]
        + ["--machs"]
        + [str(round(0.2 + 0.5 * i / (machs - 1), 6)) for i in range(machs)],
        check=True,
        capture_output=True,
        env=env,
    )


def metadata_bytes(directory: Path) -> int:
    """The bytes of the files under `directory`'s ``.snakemake/metadata``."""
    folder = directory / ".snakemake" / "metadata"
    return sum(p.stat().st_size for p in folder.iterdir() if p.is_file())


def measure(directory: Path, env: dict[str, str]) -> dict[str, float]:
    """A cold run from nothing (wall and CPU time [s]), the metadata it left [bytes], and the
    rerun after one export got new numbers [s]."""
    for name in ("fits", "build", ".snakemake"):
        shutil.rmtree(directory / name, ignore_errors=True)
    command = [sys.executable, "-m", "snakemake", "--cores", "2", "--quiet"]
    cold, _, cpu = run(command, directory, env)
    metadata = metadata_bytes(directory)
    new_cfd_result(directory / "cfd_exports", "force tables", 1)
    rerun, _, _ = run(command, directory, env)
    return {"cold": cold, "cpu": cpu, "metadata": metadata, "rerun": rerun}


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m bench.bench_scale")
    parser.add_argument("--against", type=Path, required=True, help="the checkout to compare")
    parser.add_argument("--sizes", type=int, nargs="+", default=[180, 1800, 5400])
    args = parser.parse_args(argv)
    trees = {"this": ROOT, "previous": args.against.resolve()}
    envs = {n: {**os.environ, "PYTHONPATH": str(r / "workflow")} for n, r in trees.items()}
    results: dict[str, dict[int, dict[str, float]]] = {name: {} for name in trees}
    with tempfile.TemporaryDirectory() as scratch:
        for size in args.sizes:
            for name, root in trees.items():
                directory = copy_workflow(Path(scratch) / f"{name}-{size}", root)
                sweep(directory, size, envs[name])
                results[name][size] = measure(directory, envs[name])
                r = results[name][size]
                print(
                    f"{size} cases, {name}: cold {r['cold']:.1f} s (CPU {r['cpu']:.1f} s), "
                    f"metadata {r['metadata'] / 1e6:.2f} MB, rerun after a new result "
                    f"{r['rerun']:.1f} s ({r['rerun'] / r['cold']:.2f} of cold)"
                )
                shutil.rmtree(directory)
    sizes = sorted(args.sizes)

    def cells(key, form, scale=1.0):
        return [" / ".join(format(results[n][s][key] * scale, form) for n in trees) for s in sizes]

    def marginal(name):
        pairs = itertools.pairwise(sizes)
        return [
            (results[name][b]["cold"] - results[name][a]["cold"]) / (b - a) * 1e3 for a, b in pairs
        ]

    rows = [
        [f"cold run from nothing [s], {s} cases", c, "≤ 8 s at 1,800" if s == 1800 else ""]
        for s, c in zip(sizes, cells("cold", ".1f"), strict=True)
    ]
    rows += [
        [f"CPU of the cold run [s], {s} cases", c, ""]
        for s, c in zip(sizes, cells("cpu", ".1f"), strict=True)
    ]
    rows += [
        [
            f"marginal cost per added case [ms], {a} → {b}",
            " / ".join(f"{marginal(n)[i]:.2f}" for n in trees),
            "≤ 3 ms",
        ]
        for i, (a, b) in enumerate(itertools.pairwise(sizes))
    ]
    rows += [
        [
            f"rerun after one export got a new result, of the cold run, {s} cases",
            " / ".join(f"{results[n][s]['rerun'] / results[n][s]['cold']:.2f}" for n in trees),
            "≤ 0.5 at 1,800" if s == 1800 else "",
        ]
        for s in sizes
    ]
    rows += [
        [f".snakemake/metadata [MB], {s} exports", c, "≤ 4 MB at 5,400" if s == 5400 else ""]
        for s, c in zip(sizes, cells("metadata", ".2f", 1e-6), strict=True)
    ]
    recorder = Recorder(
        "bench_scale",
        sys.argv[1:] if argv is None else argv,
        ("snakemake", "numpy", "pandas"),
        f"wall and CPU time of one run each, this checkout and {args.against} in turn",
    )
    recorder.table("scale", ["Benchmark", f"this / previous ({args.against.name})", "Target"], rows)
    recorder.values.update(
        results={n: {str(s): v for s, v in r.items()} for n, r in results.items()}
    )
    print("\n".join(" | ".join(row) for row in rows))
    recorder.write()


if __name__ == "__main__":
    main()
