"""The workflow's speed: cold run, no-op run, one touched export, and sweeps of many cases.

Each figure is measured in this run, on this machine, side by side with its reference:

1. cold run of the bundled example (``snakemake --forceall``) against the floor, a no-op run
   of the same workflow plus ``python -c "import pandas, lmfit, matplotlib.pyplot"``
   (target: cold ≤ 2× floor);
2. no-op run against a no-op run of a one-rule Snakefile (target ≤ 1.3×);
3. the rerun after one of the 18 exports was touched (new mtime, same bytes) and after one
   changed (new content), against the cold run (target ≤ 0.8×);
4. cold runs of synthetic sweeps (the example generator with more α and Mach values): time,
   peak memory, the marginal cost per added case (target ≤ 5 ms) and how the time splits
   between Snakemake and the steps (from each rule's ``benchmark:`` file).

Run from the repository root: ``python -m bench.bench_workflow [--scale 180 1800 5400]``.
"""

from __future__ import annotations

import argparse
import csv
import itertools
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
WORKFLOW = ("Snakefile", "config.yaml", "workflow", "cfd_exports", "profiles")
STEPS = {"reduce_cases": "parsing and reduction", "products": "fit, tables and figures"}
SWEEPS = {180: (12, 15), 1800: (40, 45), 5400: (60, 90)}  # cases: (alphas, Mach numbers)


_MEASURE = (
    "import resource, subprocess, sys; subprocess.run(sys.argv[1:], check=True, "
    "capture_output=True); print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)"
)


def run(command: list[str], cwd: Path) -> tuple[float, int]:
    """Wall time [s] of one command and the peak memory [MB] of its largest process, measured
    in a fresh wrapper process so that earlier runs do not count."""
    start = time.perf_counter()
    result = subprocess.run(
        [sys.executable, "-c", _MEASURE, *command],
        cwd=cwd,
        check=True,
        capture_output=True,
        text=True,
    )
    elapsed = time.perf_counter() - start
    return elapsed, int(result.stdout.split()[-1]) // 1024


def snakemake(directory: Path, *args: str) -> float:
    return run([sys.executable, "-m", "snakemake", "--cores", "2", "--quiet", *args], directory)[0]


def copy_workflow(target: Path) -> Path:
    target.mkdir(parents=True)
    for name in WORKFLOW:
        source = ROOT / name
        if source.is_dir():
            shutil.copytree(source, target / name)
        else:
            shutil.copy2(source, target / name)
    return target


def step_times(directory: Path) -> dict[str, float]:
    times = {}
    for rule in STEPS:
        with (directory / "build" / "benchmarks" / f"{rule}.tsv").open() as handle:
            times[rule] = float(next(csv.DictReader(handle, delimiter="\t"))["s"])
    return times


def example_runs(scratch: Path) -> None:
    directory = copy_workflow(scratch / "example")
    snakemake(directory)  # warm caches (imports, font cache)
    cold = min(snakemake(directory, "--forceall") for _ in range(2))
    noop = min(snakemake(directory) for _ in range(5))
    imports = min(
        run([sys.executable, "-c", "import pandas, lmfit, matplotlib.pyplot"], directory)[0]
        for _ in range(3)
    )
    one_rule = scratch / "one-rule"
    one_rule.mkdir()
    (one_rule / "Snakefile").write_text('rule all:\n    output: "x"\n    shell: "touch {output}"\n')
    snakemake(one_rule)
    one_rule_noop = min(snakemake(one_rule) for _ in range(5))
    export = directory / "cfd_exports" / "alpha2.5_mach0.4.frp"
    touched, changed = [], []
    for _ in range(2):
        export.touch()  # a new mtime, the same bytes: Snakemake's checksum sees no change
        touched.append(snakemake(directory))
        export.write_text(export.read_text() + "\n")  # new content: a new CFD result
        changed.append(snakemake(directory))
    floor = noop + imports
    print(
        f"cold run {cold:.2f} s; floor {floor:.2f} s (no-op {noop:.2f} s + imports "
        f"{imports:.2f} s): ratio {cold / floor:.2f} (target <= 2)"
    )
    print(
        f"no-op run {noop:.2f} s; one-rule no-op {one_rule_noop:.2f} s: ratio "
        f"{noop / one_rule_noop:.2f} (target <= 1.3)"
    )
    print(
        f"one touched export (mtime only) {min(touched):.2f} s, one changed export "
        f"{min(changed):.2f} s; cold {cold:.2f} s: ratios {min(touched) / cold:.2f} and "
        f"{min(changed) / cold:.2f} (target <= 0.8)"
    )
    print(
        "cold run split: "
        + ", ".join(f"{STEPS[k]} {v:.2f} s" for k, v in step_times(directory).items())
    )


def sweep_runs(scratch: Path, sizes: list[int]) -> None:
    results = []
    for size in sizes:
        alphas, machs = SWEEPS[size]
        directory = copy_workflow(scratch / f"sweep{size}")
        exports = directory / "cfd_exports"
        shutil.rmtree(exports)
        alpha_values = [str(5 * i / (alphas - 1)) for i in range(alphas)]
        mach_values = [str(round(0.2 + 0.5 * i / (machs - 1), 6)) for i in range(machs)]
        subprocess.run(
            [
                sys.executable,
                "-m",
                "tvcaero.cli",
                "example",
                str(exports),
                "--alphas",
                *alpha_values,
                "--machs",
                *mach_values,
            ],
            check=True,
            capture_output=True,
        )
        elapsed, peak = run(
            [sys.executable, "-m", "snakemake", "--cores", "2", "--quiet"], directory
        )
        split = step_times(directory)
        results.append((size, elapsed, peak, split))
        print(
            f"sweep of {size} cases: cold {elapsed:.1f} s, peak memory {peak} MB; "
            + ", ".join(f"{STEPS[k]} {v:.1f} s" for k, v in split.items())
            + f", Snakemake and the rest {elapsed - sum(split.values()):.1f} s"
        )
    for (n0, t0, m0, _), (n1, t1, m1, _) in itertools.pairwise(results):
        print(
            f"{n0} -> {n1} cases: marginal cost {(t1 - t0) / (n1 - n0) * 1e3:.2f} ms per case "
            f"(target <= 5), memory {(m1 - m0) / (n1 - n0) * 1e3:.1f} kB per case"
        )


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--scale",
        type=int,
        nargs="*",
        default=[180, 1800, 5400],
        choices=sorted(SWEEPS),
        help="sweep sizes (none: skip the sweeps)",
    )
    args = parser.parse_args(argv)
    print(f"machine: {os.cpu_count()} cores, Python {sys.version.split()[0]}")
    with tempfile.TemporaryDirectory() as scratch:
        example_runs(Path(scratch))
        if args.scale:
            sweep_runs(Path(scratch), args.scale)


if __name__ == "__main__":
    main()
