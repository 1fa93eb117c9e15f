"""The Monte Carlo as Snakemake jobs and as ``tvcaero montecarlo``: a killed run resumes with
its finished chunks kept and gives the uninterrupted run's runs.csv byte for byte; the SLURM
profile plans the chunk jobs; SIGTERM and SIGINT leave no worker and no temporary folder.
A small N (6 flights in chunks of 2): the committed 10,000-flight run is not repeated here."""

from __future__ import annotations

import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from conftest import ROOT, copy_workflow, snakemake

pytest.importorskip("jsbsim")
pytest.importorskip("control")
psutil = pytest.importorskip("psutil")

SMALL = "montecarlo:\n  flights: 6\n  chunk: 2\n"


def _with_examples(directory: Path) -> Path:
    shutil.copytree(ROOT / "examples" / "data", directory / "examples" / "data")
    (directory / "small.yaml").write_text(SMALL, encoding="utf-8")
    return directory


@pytest.fixture
def two_runs(finished_run, tmp_path) -> tuple[Path, Path]:
    copies = []
    for name in ("whole", "killed"):
        target = tmp_path / name
        shutil.copytree(finished_run, target, symlinks=True)
        copies.append(_with_examples(target))
    return copies[0], copies[1]


def _done(chunks: Path) -> set[str]:
    return {p.name for p in chunks.glob("*.csv")}


def _tvcaero_folders(tmp: Path) -> list[str]:
    return sorted(p.name for p in tmp.iterdir() if p.name.startswith("tvcaero-"))


def test_killed_montecarlo_resumes_to_the_same_runs(two_runs, tmp_path):
    """`snakemake montecarlo` killed (SIGTERM) after its first chunk: nothing published, no
    temporary folder left; rerun, it keeps the finished chunks (not flown again) and
    publishes the runs.csv of an uninterrupted run, byte for byte."""
    whole, killed = two_runs
    result = snakemake(whole, "montecarlo", "--configfile", "small.yaml")
    assert result.returncode == 0, result.stderr[-3000:]
    expected = (whole / "fits" / "montecarlo" / "runs.csv").read_bytes()
    assert expected.count(b"\n") == 7

    tmp = tmp_path / "tmp"
    tmp.mkdir()
    chunks = killed / "build" / "montecarlo" / "chunks"
    command = [sys.executable, "-m", "snakemake", "--cores", "1", "montecarlo"]
    process = subprocess.Popen(
        [*command, "--configfile", "small.yaml"],
        cwd=killed,
        env={**os.environ, "TMPDIR": str(tmp)},
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    deadline, parent = time.monotonic() + 900, psutil.Process(process.pid)

    def flying() -> set[str]:
        """The chunks whose jobs run now (one core: one at a time)."""
        names = set()
        for child in parent.children(recursive=True):
            try:
                line = child.cmdline()
            except psutil.Error:
                continue
            if "tvcaero.control.montecarlo" in line and "chunk" in line:
                names.add(f"{line[line.index('chunk') + 5]}.csv")
        return names

    # kill mid-run: once a chunk is done and Snakemake has started the next one's job
    while not (chunks.is_dir() and any(chunks.glob("*.csv")) and flying() - _done(chunks)):
        assert process.poll() is None, "the run ended before a second chunk started"
        assert time.monotonic() < deadline
        time.sleep(0.2)
    process.send_signal(signal.SIGTERM)
    process.wait(timeout=120)
    finished = {p.name: p.stat().st_mtime_ns for p in chunks.glob("*.csv")}
    assert 1 <= len(finished) < 3
    assert not (killed / "fits" / "montecarlo" / "runs.csv").exists()
    time.sleep(1.0)
    assert _tvcaero_folders(tmp) == []

    result = snakemake(killed, "montecarlo", "--configfile", "small.yaml")
    assert result.returncode == 0, result.stderr[-3000:]
    assert (killed / "fits" / "montecarlo" / "runs.csv").read_bytes() == expected
    for name, mtime in finished.items():
        assert (chunks / name).stat().st_mtime_ns == mtime, f"{name} was flown again"


def test_slurm_profile_plans_the_chunk_jobs(tmp_path):
    """`snakemake --profile profiles/slurm --dry-run montecarlo` plans one job per chunk
    (config.yaml's flights / chunk) with the chunk rule's resources."""
    pytest.importorskip("snakemake_executor_plugin_slurm")
    directory = _with_examples(copy_workflow(tmp_path))
    result = snakemake(
        directory, "--profile", "profiles/slurm", "--dry-run", "montecarlo",
        "--configfile", "small.yaml",
    )  # fmt: skip
    assert result.returncode == 0, result.stderr[-3000:]
    output = result.stdout + result.stderr
    assert re.search(r"^montecarlo_chunk\s+3$", output, flags=re.M)
    assert re.search(r"^montecarlo_flights\s+1$", output, flags=re.M)
    assert "mem_mb=600" in output


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT])
def test_interrupted_command_leaves_no_worker_and_no_folder(tmp_path, signum):
    """`tvcaero montecarlo` with two workers, interrupted mid-run: it exits, its workers are
    gone, no temporary folder of it is left, and it wrote no results."""
    tmp, output = tmp_path / "tmp", tmp_path / "out"
    tmp.mkdir()
    process = subprocess.Popen(
        [
            sys.executable, "-m", "tvcaero.cli", "montecarlo", "--config", "", "--flights",
            "40", "--workers", "2", "--output", str(output),
        ],
        cwd=ROOT,
        env={**os.environ, "TMPDIR": str(tmp)},
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )  # fmt: skip
    parent = psutil.Process(process.pid)
    deadline = time.monotonic() + 300
    while len(parent.children(recursive=True)) < 2 or not any(
        p.name.startswith("tvcaero-flight-") for p in tmp.iterdir()
    ):  # the workers are flying
        assert process.poll() is None, process.stderr.read()[-2000:]
        assert time.monotonic() < deadline
        time.sleep(0.1)
    workers = parent.children(recursive=True)
    process.send_signal(signum)
    process.wait(timeout=120)
    assert process.returncode != 0
    _, alive = psutil.wait_procs(workers, timeout=30)
    assert alive == []
    assert _tvcaero_folders(tmp) == []
    assert not (output / "runs.csv").exists()


def test_a_flight_folder_survives_no_ending_signal(tmp_path, monkeypatch):
    """A flight's folder (montecarlo._flight_folder) is removed when SIGTERM ends the flight
    inside it, and also when SIGTERM arrives while it is being removed: the signal is held
    until the removal is done, then raised (with tempfile.TemporaryDirectory the SystemExit
    cut the removal short and left the folder)."""
    from tvcaero.control import montecarlo

    monkeypatch.setattr(montecarlo.tempfile, "tempdir", str(tmp_path))
    previous = signal.signal(signal.SIGTERM, montecarlo._raise_exit)
    try:
        with pytest.raises(SystemExit), montecarlo._flight_folder() as directory:
            Path(directory, "root.xml").write_text("<a/>")
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(1)  # the handler runs at once; never reached
        assert _tvcaero_folders(tmp_path) == []

        remove = shutil.rmtree

        def signalled_then_removed(path, *args, **kwargs):
            os.kill(os.getpid(), signal.SIGTERM)  # held by the handler until removed
            remove(path, *args, **kwargs)

        monkeypatch.setattr(montecarlo.shutil, "rmtree", signalled_then_removed)
        with pytest.raises(SystemExit), montecarlo._flight_folder() as directory:
            Path(directory, "root.xml").write_text("<a/>")
        assert _tvcaero_folders(tmp_path) == []
    finally:
        signal.signal(signal.SIGTERM, previous)


def _bench_run_module(monkeypatch):
    """bench/bench_montecarlo_run.py as a module, with the repository on the path for its
    ``bench`` package (as ``python -m bench.bench_montecarlo_run`` from the root has it; a
    bare ``pytest`` does not put the working folder on the path)."""
    import importlib.util

    monkeypatch.syspath_prepend(str(ROOT))
    path = ROOT / "bench" / "bench_montecarlo_run.py"
    spec = importlib.util.spec_from_file_location("bench_montecarlo_run", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_gnu_time_report_read_by_hand(monkeypatch):
    """bench_montecarlo_run reads GNU time -v's report: h:mm:ss and m:ss wall times, the user
    and system CPU, the exit status (a report trimmed to those lines, values by hand)."""
    module = _bench_run_module(monkeypatch)
    report = (
        '\tCommand being timed: "snakemake montecarlo --cores 2"\n'
        "\tUser time (seconds): 1500.25\n\tSystem time (seconds): 86.75\n"
        "\tPercent of CPU this job got: 57%\n"
        "\tElapsed (wall clock) time (h:mm:ss or m:ss): {wall}\n\tExit status: 0\n"
    )
    parsed = module.read_time_report(report.format(wall="46:20.12"))
    assert parsed == {"user": 1500.25, "system": 86.75, "wall": 46 * 60 + 20.12, "status": 0}
    assert module.read_time_report(report.format(wall="1:02:03"))["wall"] == 3723.0
    assert module.read_loads("2026-12-25T06:12:10Z 6.67 5.89 3.50 8/159 1\nt 7.5 6 4 1/2 3\n") == [
        6.67,
        7.5,
    ]


def test_readme_quotes_the_recorded_run_of_configs_flights(monkeypatch):
    """The README's measured time of config.yaml's Monte Carlo is the one recorded in
    bench/results/bench_montecarlo_run.json (GNU time's report of `snakemake montecarlo`,
    python -m bench.bench_montecarlo_run), for the flights config.yaml and the committed
    runs.csv hold; the idle-machine figure is labelled an estimate."""
    import json

    import yaml

    module = _bench_run_module(monkeypatch)
    values = json.loads((ROOT / "bench/results/bench_montecarlo_run.json").read_text())["values"]
    config = yaml.safe_load((ROOT / "config.yaml").read_text())["montecarlo"]
    assert (values["flights"], values["chunk"]) == (config["flights"], config["chunk"])
    rows = (ROOT / "fits/montecarlo/runs.csv").read_text().count("\n") - 1
    assert rows == values["flights"]
    readme = " ".join((ROOT / "README.md").read_text().split())
    loads = values["loads"]
    sentence = (
        f"{values['flights']:,} flights took {module._minutes(values['wall'])} "
        f"({values['cpu']:,.0f} s of CPU, {100 * values['share']:.0f} % of the two cores, at a "
        f"load average of {min(loads):.1f}–{max(loads):.1f}); on an idle 2-core machine about "
        f"{module._minutes(values['idle_estimate'])} (estimated from the CPU time, not measured)"
    )
    assert sentence in readme, sentence
