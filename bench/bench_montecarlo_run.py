"""The wall and CPU time of config.yaml's Monte Carlo (10,000 flights) through ``snakemake
montecarlo``, as the README and the Monte Carlo page quote it.

``python -m bench.bench_montecarlo_run [--cores N]`` (not part of ``python -m bench``: the
flights take a quarter of an hour or more) runs, from the repository root,
``/usr/bin/time -v -o REPORT nice -n 10 snakemake montecarlo --cores N`` (default 2), with
the jobs of the default run it needs first, while a sampler notes the 1-minute load average
every :data:`SAMPLE` seconds. ``--from REPORT LOADS START END COMMIT`` records a run made
that way by hand instead: GNU time's ``-v`` report, a log of ``<UTC time> <1-min load> …``
lines (``/proc/loadavg`` after a timestamp), the run's start and end (UTC) and the commit
it ran.

What it records (``bench/results/bench_montecarlo_run.json``, the table of the Monte Carlo
page): the flights and chunks of config.yaml; the wall time; the CPU time of every job (user
+ system, GNU time's count of the waited-for children); the share of the cores the run got
(CPU / (wall × cores)); the load average during the run (least, median, largest of the
samples); and an idle-machine **estimate**, not a measurement: the CPU time divided by the
cores, as if the chunks shared every core with nothing else running (the serial parts, the
refit and the gather, are a few percent of it).
"""

from __future__ import annotations

import argparse
import datetime
import os
import re
import statistics
import subprocess
import tempfile
import threading
from pathlib import Path

import yaml

from bench.results import Recorder

ROOT = Path(__file__).resolve().parent.parent
SAMPLE = 30.0  # s between load samples


def read_time_report(text: str) -> dict[str, float]:
    """GNU time -v's user and system CPU [s], wall time [s] and exit status."""

    def field(label: str) -> str:
        match = re.search(rf"^\s*{re.escape(label)}: (.+)$", text, flags=re.M)
        if match is None:
            raise ValueError(f"GNU time's report has no {label!r} line")
        return match.group(1).strip()

    *hours_minutes, seconds = field("Elapsed (wall clock) time (h:mm:ss or m:ss)").split(":")
    wall = float(seconds)
    for i, part in enumerate(reversed(hours_minutes), 1):
        wall += int(part) * 60**i
    return {
        "user": float(field("User time (seconds)")),
        "system": float(field("System time (seconds)")),
        "wall": wall,
        "status": int(field("Exit status")),
    }


def read_loads(text: str) -> list[float]:
    """The 1-minute load averages of a log of ``<time> <1-min> <5-min> …`` lines."""
    return [float(line.split()[1]) for line in text.splitlines() if line.strip()]


def _minutes(seconds: float) -> str:
    return f"{int(seconds // 60)} min {round(seconds % 60):d} s"


def record(
    report: dict[str, float], loads: list[float], start: str, end: str, commit: str, cores: int
):
    """The Recorder of a finished run (GNU time's `report`, the load samples) on `cores`."""
    if report["status"] != 0:
        raise SystemExit(f"the run failed (exit status {report['status']}): nothing recorded")
    section = yaml.safe_load((ROOT / "config.yaml").read_text())["montecarlo"]
    flights, chunk = int(section["flights"]), int(section["chunk"])
    cpu = report["user"] + report["system"]
    share = cpu / (report["wall"] * cores)
    idle = cpu / cores
    recorder = Recorder(
        "bench_montecarlo_run",
        [],
        ("jsbsim", "numpy", "snakemake"),
        f"wall time and CPU time of every job (GNU time -v), niceness 10, the load average "
        f"sampled every {SAMPLE:g} s, from {start} to {end}",
    )
    recorder.commit, recorder.load_at_start = commit, loads[0]
    low, middle, high = min(loads), statistics.median(loads), max(loads)
    recorder.table(
        "run",
        ["", "wall", "CPU, all jobs", "share of the cores", "load average during the run"],
        [
            [
                f"{flights:,} flights, {-(-flights // chunk)} chunks of {chunk}, "
                f"`snakemake montecarlo --cores {cores}` (measured)",
                _minutes(report["wall"]),
                f"{cpu:,.0f} s ({1000 * cpu / flights:.0f} ms a flight)",
                f"{100 * share:.0f} %",
                f"{low:.1f}–{high:.1f} (median {middle:.1f})",
            ],
            [
                f"the same on an idle {cores}-core machine (estimated: the CPU time over "
                f"{cores} cores, not measured)",
                f"about {_minutes(idle)}",
                "",
                "",
                "",
            ],
        ],
    )
    recorder.values.update(
        flights=flights, chunk=chunk, cores=cores, wall=report["wall"], user=report["user"],
        system=report["system"], cpu=cpu, share=share, idle_estimate=idle, loads=loads,
        start=start, end=end,
    )  # fmt: skip
    return recorder


def _utc() -> str:
    return datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")


def run(cores: int) -> None:
    """Run the Monte Carlo under GNU time, sampling the load; record it."""
    loads: list[float] = []
    done = threading.Event()

    def sample() -> None:
        while not done.is_set():
            loads.append(os.getloadavg()[0])
            done.wait(SAMPLE)

    commit = subprocess.run(
        ["git", "-C", str(ROOT), "rev-parse", "HEAD"], capture_output=True, text=True
    ).stdout.strip()
    sampler = threading.Thread(target=sample, daemon=True)
    with tempfile.TemporaryDirectory() as directory:
        report = Path(directory) / "time.txt"
        command = ["/usr/bin/time", "-v", "-o", str(report), "nice", "-n", "10"]
        command += ["snakemake", "montecarlo", "--cores", str(cores)]
        start = _utc()
        sampler.start()
        subprocess.run(command, cwd=ROOT, check=False)
        done.set()
        sampler.join()
        parsed = read_time_report(report.read_text())
    recorder = record(parsed, loads, start, _utc(), commit, cores)
    recorder.write(load_end=loads[-1])


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m bench.bench_montecarlo_run")
    parser.add_argument("--cores", type=int, default=2, help="snakemake's --cores (default 2)")
    parser.add_argument(
        "--from", dest="made", nargs=5, metavar=("REPORT", "LOADS", "START", "END", "COMMIT")
    )
    args = parser.parse_args(argv)
    if args.made is None:
        run(args.cores)
        return
    report, loads, start, end, commit = args.made
    samples = read_loads(Path(loads).read_text())
    recorder = record(
        read_time_report(Path(report).read_text()), samples, start, end, commit, args.cores
    )
    recorder.command = (
        f"python -m bench.bench_montecarlo_run --from {Path(report).name} {Path(loads).name} "
        f"{start} {end} {commit[:12]}"
    )
    recorder.write(load_end=samples[-1])
    print(
        f"{recorder.values['flights']} flights: wall {recorder.values['wall']:.0f} s, CPU "
        f"{recorder.values['cpu']:.0f} s, share {100 * recorder.values['share']:.0f} %"
    )


if __name__ == "__main__":
    main()
