"""The workflow's speed: cold run, no-op run, one touched export, and sweeps of many cases.

Each figure is measured in this run, on this machine, side by side with its reference:

1. cold run of the bundled example from nothing (no ``fits/``, ``build/`` or ``.snakemake/``:
   every case is parsed and reduced) against the floor, a no-op run of the same workflow in a
   process that also imports pandas, lmfit and matplotlib.pyplot (target: ≤ 1.5× the floor),
   with where its time goes and what the floor plus the steps' work alone would
   take (tvcaero's bytecode is written first: :func:`compile_package`); and the forced rerun
   (``snakemake --forceall``, every case reduced again), also without the exit-timer release
   (``--no-hooks``);
2. no-op run against a no-op run of a one-rule Snakefile (target ≤ 1.3×);
3. the rerun after one of the 18 exports was touched (new mtime, same bytes) and after one
   case got a new CFD result (new numbers), against the cold run (target ≤ 0.8×);
4. cold runs of synthetic sweeps (the example generator with more α and Mach values, as
   force tables and, smaller, as report files with convergence histories): time,
   peak memory, the marginal cost per added case (target ≤ 5 ms), how the time splits
   between Snakemake and the steps (from the step rules' ``benchmark:`` files), and the rerun
   after one export of the sweep changed.

Run from the repository root: ``python -m bench.bench_workflow [--scale 180 1800 5400]
[--report-file-scale 180 1800] [--repeats 5]`` (an empty list skips those sweeps). The result
is written to ``bench/results/bench_workflow.json`` (the tables of the site's workflow page): a
run with fewer sweeps writes fewer rows. ``--against CHECKOUT`` measures only the cold run
from nothing, of this checkout and of another (a branch, each with its own tvcaero),
alternating, and prints the ratio (:func:`against`).
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import itertools
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bench.results import Recorder

ROOT = Path(__file__).resolve().parent.parent
WORKFLOW = ("Snakefile", "config.yaml", "workflow", "cfd_exports", "profiles")
SWEEPS = {180: (12, 15), 1800: (40, 45), 5400: (60, 90)}  # cases: (alphas, Mach numbers)


#: The wrapper of a measured command: a subreaper (Linux ``PR_SET_CHILD_SUBREAPER``), so that a
#: process the command leaves behind (the figure pool's forkserver, tvcaero.products.drawer,
#: outlives Snakemake by a moment) is reaped here and its CPU time counted.
_MEASURE = (
    "import ctypes, os, resource, subprocess, sys; ctypes.CDLL(None).prctl(36, 1); "
    "subprocess.run(sys.argv[1:], check=True, capture_output=True)\n"
    "while True:\n"
    "    try: os.waitpid(-1, 0)\n"
    "    except ChildProcessError: break\n"
    "usage = resource.getrusage(resource.RUSAGE_CHILDREN); "
    "print(usage.ru_maxrss, usage.ru_utime + usage.ru_stime)"
)


def run(
    command: list[str], cwd: Path, env: dict[str, str] | None = None
) -> tuple[float, int, float]:
    """Wall time [s] of one command, the peak memory [MB] of its largest process and the CPU
    time [s] (user + system) of all its processes, measured in a fresh wrapper process so that
    earlier runs do not count (in the environment `env`, else this one's). The CPU time
    depends less on other load than the wall time."""
    start = time.perf_counter()
    result = subprocess.run(
        [sys.executable, "-c", _MEASURE, *command],
        cwd=cwd,
        env=env,
        check=True,
        capture_output=True,
        text=True,
    )
    elapsed = time.perf_counter() - start
    peak, cpu = result.stdout.split()[-2:]
    return elapsed, int(peak) // 1024, float(cpu)


def snakemake(directory: Path, *args: str) -> float:
    return run([sys.executable, "-m", "snakemake", "--cores", "2", "--quiet", *args], directory)[0]


#: The floor: a no-op run of the workflow in a process that has imported the steps'
#: libraries, the least any run that fits and draws must cost.
_FLOOR = (
    "import sys; import pandas, lmfit, matplotlib.pyplot; from snakemake.cli import main; "
    "main(['--cores', '2', '--quiet'])"
)


def floor(directory: Path) -> tuple[float, float]:
    """Wall and CPU time [s] of the floor."""
    elapsed, _, cpu = run([sys.executable, "-c", _FLOOR], directory)
    return elapsed, cpu


def from_nothing(directory: Path, env: dict[str, str] | None = None) -> tuple[float, float]:
    """Wall and CPU time [s] of a cold run of `directory` with no results, build files or
    Snakemake state left (in the environment `env`, else this one's)."""
    for name in ("fits", "build", ".snakemake"):
        shutil.rmtree(directory / name, ignore_errors=True)
    command = [sys.executable, "-m", "snakemake", "--cores", "2", "--quiet"]
    elapsed, _, cpu = run(command, directory, env)
    return elapsed, cpu


def copy_workflow(target: Path, root: Path = ROOT) -> Path:
    """A copy of the workflow of the checkout `root` in `target`."""
    target.mkdir(parents=True)
    for name in WORKFLOW:
        source = root / name
        if source.is_dir():
            shutil.copytree(source, target / name)
        else:
            shutil.copy2(source, target / name)
    return target


#: The step rules (workflow/rules/products.smk) by the name of their part of the run.
STEPS = {
    "parsing and reduction": "reduce",
    "fit": "fit",
    "regression tables": "tables",
    "lookup tables": "lookup_tables",
    "figures": "figures",
    "convergence figure": "convergence_figure",
}


def step_times(directory: Path) -> dict[str, float]:
    """Seconds of each step's job in the last run, from its rule's ``benchmark:`` file (the
    jobs run in threads of the Snakemake process, so a step's time includes the imports it is
    the first to make, and the tables, lookup tables and figures overlap); a step the run did
    not run (the convergence figure without histories) is left out."""
    times = {}
    for part, rule in STEPS.items():
        path = directory / "build" / "benchmarks" / f"{rule}.tsv"
        if path.is_file():
            with path.open() as handle:
                times[part] = float(next(csv.DictReader(handle, delimiter="\t"))["s"])
    return times


#: The parts of the run that are its work, not the imports the floor counts (with the steps'
#: own imports: see step_times).
WORK = tuple(STEPS)


def split_text(times: dict[str, float], total: float) -> str:
    parts = [f"{name} {seconds:.2f} s" for name, seconds in times.items()]
    return ", ".join([*parts, f"Snakemake and the rest {total - sum(times.values()):.2f} s"])


def new_cfd_result(exports: Path, form: str, step: int) -> None:
    """Write new exports for the first case of the manifest, as a rerun of that CFD case would:
    the example generator's coefficients for its α and Mach, raised by `step` × 0.1 %."""
    from tvcaero.example.table2 import example_cases, half_model_histories, half_model_tables

    with (exports / "cases.csv").open() as handle:
        row = next(csv.DictReader(handle))
    (case,) = example_cases([float(row["alpha_deg"])], [float(row["mach"])])
    factor = 1.0 + 1e-3 * step
    case = dataclasses.replace(
        case, file=row["file"], CL=case.CL * factor, CD=case.CD * factor, CM=case.CM * factor
    )
    if form == "force tables":
        (exports / case.file).write_text(half_model_tables(case), newline="\n")
        return
    folder = exports / "report_files" / case.file.removesuffix(".frp")
    for name, text in half_model_histories(case).items():
        (folder / name).write_text(text, newline="\n")


def example_runs(scratch: Path, repeats: int = 5) -> dict:
    """The example's runs, interleaved so that each figure and its reference see the same
    machine load; the shortest of `repeats` runs of each is the least disturbed one. Returns
    the shortest wall time of each run [s] (and ``"cpu from nothing"``, ``"cpu floor"``: the
    least CPU times) and the split of the fastest cold run from nothing."""
    directory = copy_workflow(scratch / "example")
    one_rule = scratch / "one-rule"
    one_rule.mkdir()
    (one_rule / "Snakefile").write_text('rule all:\n    output: "x"\n    shell: "touch {output}"\n')
    snakemake(directory)  # warm caches (imports, font cache)
    snakemake(one_rule)
    export = directory / "cfd_exports" / "alpha2.5_mach0.4.frp"
    runs: dict[str, list[float]] = {}
    splits = []

    def measure(name: str, time_taken: float) -> None:
        runs.setdefault(name, []).append(time_taken)

    for repeat in range(1, repeats + 1):
        elapsed, used = from_nothing(directory)
        measure("from nothing", elapsed)
        measure("cpu from nothing", used)
        splits.append((elapsed, step_times(directory)))
        elapsed, used = floor(directory)
        measure("floor", elapsed)
        measure("cpu floor", used)
        measure("cold", snakemake(directory, "--forceall"))
        measure("cold without the exit fix", snakemake(directory, "--forceall", "--no-hooks"))
        measure("no-op", snakemake(directory))
        measure("one-rule no-op", snakemake(one_rule))
        export.touch()  # a new mtime, the same bytes: Snakemake's checksum sees no change
        measure("touched", snakemake(directory))
        new_cfd_result(directory / "cfd_exports", "force tables", repeat)
        measure("changed", snakemake(directory))
    best = {name: min(times) for name, times in runs.items()}
    cold, noop, nothing = best["cold"], best["no-op"], best["from nothing"]
    print(
        f"cold run from nothing {nothing:.2f} s; floor {best['floor']:.2f} s (a no-op run "
        f"importing pandas, lmfit, matplotlib.pyplot; no-op alone {noop:.2f} s): ratio "
        f"{nothing / best['floor']:.2f} (target <= 1.5)"
    )
    print(
        f"  CPU time (user + system of every process, least of {repeats}): from nothing "
        f"{best['cpu from nothing']:.2f} s, floor {best['cpu floor']:.2f} s"
    )
    total, times = min(splits)
    print(f"  fastest cold run from nothing, split: {split_text(times, total)}")
    work = sum(times.get(part, 0.0) for part in WORK)
    print(
        f"  its work (reduction, fit, tables, lookup tables, figures) {work:.2f} s: the floor "
        f"plus that work alone is {(best['floor'] + work) / best['floor']:.2f}x the floor"
    )
    print(
        f"forced rerun (--forceall, every case reduced again) {cold:.2f} s; without "
        f"releasing Snakemake's exit timer (--no-hooks) {best['cold without the exit fix']:.2f} s"
    )
    print(
        f"no-op run {noop:.2f} s; one-rule no-op {best['one-rule no-op']:.2f} s: ratio "
        f"{noop / best['one-rule no-op']:.2f} (target <= 1.3)"
    )
    print(
        f"one touched export (mtime only) {best['touched']:.2f} s, one changed export "
        f"{best['changed']:.2f} s; cold {cold:.2f} s: ratios {best['touched'] / cold:.2f} and "
        f"{best['changed'] / cold:.2f} (target <= 0.8)"
    )
    return {"best": best, "split": {"total": total, "parts": times}}


#: The example's two forms: the extra Snakemake arguments that select each.
FORMS = {
    "force tables": (),
    "report files": ("--configfile", "cfd_exports/report_files/config.yaml"),
}


def sweep_runs(scratch: Path, sizes: list[int], form: str = "force tables") -> list[dict]:
    """Cold runs of the sweeps in one form of the example, and a rerun of each after one
    export changed: for each size, the cases, the cold run's wall time [s] and peak memory
    [MB], and the rerun's wall time [s]."""
    arguments = FORMS[form]
    results = []
    for size in sizes:
        alphas, machs = SWEEPS[size]
        directory = copy_workflow(scratch / f"sweep{size}-{form.replace(' ', '-')}")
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
        config = ROOT / "cfd_exports" / "report_files" / "config.yaml"
        shutil.copy2(config, exports / "report_files" / "config.yaml")
        elapsed, peak, _ = run(
            [sys.executable, "-m", "snakemake", "--cores", "2", "--quiet", *arguments], directory
        )
        print(f"sweep of {size} cases ({form}): cold {elapsed:.1f} s, peak memory {peak} MB")
        print(f"  split: {split_text(step_times(directory), elapsed)}")
        new_cfd_result(exports, form, 1)
        rerun = snakemake(directory, *arguments)
        print(
            f"  rerun after one export changed {rerun:.1f} s: ratio {rerun / elapsed:.2f} "
            "to the cold run"
        )
        results.append({"cases": size, "cold": elapsed, "peak_mb": peak, "rerun": rerun})
    for (n0, t0, m0), (n1, t1, m1) in itertools.pairwise(
        (r["cases"], r["cold"], r["peak_mb"]) for r in results
    ):
        print(
            f"{n0} -> {n1} cases: marginal cost {(t1 - t0) / (n1 - n0) * 1e3:.2f} ms per case "
            f"(target <= 5), memory {(m1 - m0) / (n1 - n0) * 1e3:.1f} kB per case"
        )
    return results


def against(scratch: Path, other: Path, repeats: int) -> dict:
    """Cold runs from nothing of this checkout's workflow and of the checkout `other` (another
    branch), alternating, each importing its own tvcaero (``PYTHONPATH``), so that both see the
    same machine load: the shortest and the median wall and CPU time of each [s], printed with
    their ratios (this checkout's to the other's)."""
    import statistics

    trees = {"this": ROOT, "other": other.resolve()}
    directories = {
        name: copy_workflow(scratch / f"against-{name}", root) for name, root in trees.items()
    }
    environments = {
        name: {**os.environ, "PYTHONPATH": str(root / "workflow")} for name, root in trees.items()
    }
    runs: dict[str, dict[str, list[float]]] = {name: {"wall": [], "cpu": []} for name in trees}
    for name in trees:  # warm caches (imports, font cache)
        from_nothing(directories[name], environments[name])
    for repeat in range(repeats):
        for name in list(trees) if repeat % 2 == 0 else list(trees)[::-1]:
            wall, cpu = from_nothing(directories[name], environments[name])
            runs[name]["wall"].append(wall)
            runs[name]["cpu"].append(cpu)
    summary = {
        name: {
            kind: {"best": min(values), "median": statistics.median(values)}
            for kind, values in kinds.items()
        }
        for name, kinds in runs.items()
    }
    for kind in ("wall", "cpu"):
        this, that = summary["this"][kind], summary["other"][kind]
        print(
            f"cold run from nothing, {kind} time, {repeats} alternating runs each: this "
            f"checkout {this['best']:.2f} s (median {this['median']:.2f}), {other} "
            f"{that['best']:.2f} s (median {that['median']:.2f}): ratio "
            f"{this['best'] / that['best']:.3f} (medians {this['median'] / that['median']:.3f})"
        )
        for name in trees:
            print(f"  {name}: " + " ".join(f"{t:.2f}" for t in runs[name][kind]))
    return {"runs": runs, "summary": summary, "other": str(other)}


def compile_package() -> None:
    """Write tvcaero's bytecode (its ``__pycache__``) before anything is measured, as a Python
    does on the package's first import and as pip did for the floor's libraries when it
    installed them. An editable install has none, and a Python run with
    ``PYTHONDONTWRITEBYTECODE`` set (as on this project's machines) never writes it, so every
    process of every run would compile the package from source, a cost (about 0.2 s a run)
    that neither a user's second run nor the floor pays."""
    import compileall

    import tvcaero

    compileall.compile_dir(Path(tvcaero.__file__).parent, quiet=1)


def _joined(values: list[float], form: str) -> str:
    """Values of several sweeps in one cell: ``4.9 / 9.2 / 19.2``."""
    return " / ".join(format(value, form) for value in values)


def _target(ratios: list[float], limit: float, unit: str = "") -> str:
    """The target cell, saying when a measured value misses it."""
    cell = f"≤ {limit:g}{unit}"
    return cell + (": not met" if any(r > limit for r in ratios) else "")


def _cases(sweeps: list[dict]) -> str:
    return " / ".join(f"{s['cases']:,}" for s in sweeps)


def record(recorder: Recorder, example: dict, sweeps: dict[str, list[dict]]) -> None:
    """The result's tables: ``speed`` (each run against its reference) and ``split`` (where the
    time of the fastest cold run from nothing goes)."""
    best, split = example["best"], example["split"]
    floor_, cold = best["floor"], best["cold"]
    work = sum(split["parts"].get(part, 0.0) for part in WORK)
    rows = [
        [
            "cold run from nothing (no `fits/`, `build/`, `.snakemake/`)",
            f"{best['from nothing']:.2f} s",
            f"floor {floor_:.2f} s (a no-op run that also imports pandas, lmfit, "
            "matplotlib.pyplot)",
            f"{best['from nothing'] / floor_:.2f}",
            _target([best["from nothing"] / floor_], 1.5),
        ],
        [
            "the same, CPU time (user + system of every process)",
            f"{best['cpu from nothing']:.2f} s",
            f"floor {best['cpu floor']:.2f} s",
            f"{best['cpu from nothing'] / best['cpu floor']:.2f}",
            "",
        ],
        [
            "the floor plus the steps' work alone (reduction, fits, tables, lookup tables, "
            "figures)",
            f"{floor_ + work:.2f} s",
            f"floor {floor_:.2f} s",
            f"{(floor_ + work) / floor_:.2f}",
            "",
        ],
        [
            "forced rerun (`--forceall`, every case reduced again)",
            f"{cold:.2f} s",
            f"without releasing the exit timer (`--no-hooks`) "
            f"{best['cold without the exit fix']:.2f} s",
            f"{cold / best['cold without the exit fix']:.2f}",
            "",
        ],
        [
            "no-op run",
            f"{best['no-op']:.2f} s",
            f"no-op of a one-rule Snakefile {best['one-rule no-op']:.2f} s",
            f"{best['no-op'] / best['one-rule no-op']:.2f}",
            _target([best["no-op"] / best["one-rule no-op"]], 1.3),
        ],
        [
            "rerun after one export was touched (new mtime, same bytes)",
            f"{best['touched']:.2f} s",
            f"forced rerun {cold:.2f} s",
            f"{best['touched'] / cold:.2f}",
            _target([best["touched"] / cold], 0.8),
        ],
        [
            "rerun after one case got a new CFD result (new numbers)",
            f"{best['changed']:.2f} s",
            f"forced rerun {cold:.2f} s",
            f"{best['changed'] / cold:.2f}",
            _target([best["changed"] / cold], 0.8),
        ],
    ]
    tables = sweeps.get("force tables", [])
    if tables:
        ratios = [s["rerun"] / s["cold"] for s in tables]
        rows.append(
            [
                f"the same in sweeps of {_cases(tables)} cases",
                _joined([s["rerun"] for s in tables], ".1f") + " s",
                f"their cold runs {_joined([s['cold'] for s in tables], '.1f')} s",
                _joined(ratios, ".2f"),
                _target(ratios, 0.8),
            ]
        )
    for form, label in (
        ("force tables", "force tables"),
        ("report files", "report files (3 files and histories per case)"),
    ):
        runs = sweeps.get(form, [])
        if not runs:
            continue
        marginal = [
            (b["cold"] - a["cold"]) / (b["cases"] - a["cases"]) * 1e3
            for a, b in itertools.pairwise(runs)
        ]
        rows.append(
            [
                f"sweeps of {_cases(runs)} cases as {label}, cold",
                _joined([s["cold"] for s in runs], ".1f") + " s",
                "marginal cost per added case" if marginal else "",
                _joined(marginal, ".1f") + " ms" if marginal else "",
                _target(marginal, 5, " ms") if marginal else "",
            ]
        )
    if len(tables) > 1:
        memory = [
            (b["peak_mb"] - a["peak_mb"]) / (b["cases"] - a["cases"]) * 1e3
            for a, b in itertools.pairwise(tables)
        ]
        rows.append(
            [
                "peak memory of the force-table sweeps",
                _joined([s["peak_mb"] for s in tables], "d") + " MB",
                "memory per added case",
                _joined(memory, ".0f") + " kB",
                "at most linear",
            ]
        )
    recorder.table("speed", ["Benchmark", "Measured", "Reference", "Ratio", "Target"], rows)
    parts = {
        **split["parts"],
        "Snakemake and the rest": split["total"] - sum(split["parts"].values()),
    }
    recorder.table(
        "split",
        ["Part of the cold run from nothing", "Time"],
        [[name, f"{seconds:.2f} s"] for name, seconds in parts.items()]
        + [["the whole run", f"{split['total']:.2f} s"]],
    )
    recorder.values.update(example=example, sweeps=sweeps)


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
    parser.add_argument(
        "--report-file-scale",
        type=int,
        nargs="*",
        default=[180, 1800],
        choices=sorted(SWEEPS),
        help="sweep sizes of the report-file form (3 files and histories per case)",
    )
    parser.add_argument(
        "--repeats",
        type=int,
        default=5,
        help="interleaved runs of the example, the fastest of which counts (default 5)",
    )
    parser.add_argument(
        "--against",
        type=Path,
        help="only compare the cold run from nothing with that of another checkout (a branch)",
    )
    args = parser.parse_args(argv)
    if args.against is not None:
        import compileall

        compile_package()
        compileall.compile_dir(args.against / "workflow" / "tvcaero", quiet=1)
        with tempfile.TemporaryDirectory() as scratch:
            against(Path(scratch), args.against, args.repeats)
        return
    recorder = Recorder(
        "bench_workflow",
        sys.argv[1:] if argv is None else argv,
        ("snakemake", "pandas", "lmfit", "matplotlib", "numpy", "scipy"),
        f"wall clock of each run, the fastest of {args.repeats} interleaved runs (the sweeps: "
        "one run); CPU time where the table says so",
    )
    print(f"machine: {os.cpu_count()} cores, Python {sys.version.split()[0]}")
    compile_package()
    sweeps = {}
    with tempfile.TemporaryDirectory() as scratch:
        example = example_runs(Path(scratch), args.repeats)
        if args.scale:
            sweeps["force tables"] = sweep_runs(Path(scratch), args.scale)
        if args.report_file_scale:
            sweeps["report files"] = sweep_runs(
                Path(scratch), args.report_file_scale, "report files"
            )
    record(recorder, example, sweeps)
    recorder.write()


if __name__ == "__main__":
    main()
