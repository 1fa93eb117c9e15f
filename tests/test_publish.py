"""Publishing is all or nothing: fits/ holds the complete old set or the complete new one at
every instant, whatever happens to the run (kills, a full disk, a read-only folder), and a plain
`snakemake` recovers after a kill."""

from __future__ import annotations

import hashlib
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from conftest import copy_workflow, snakemake
from tvcaero import exchange
from tvcaero.pipeline import publish
from tvcaero.pipeline.failures import job_error


def _digests(folder: Path) -> dict[str, str]:
    """sha256 of every file under `folder` (names relative to it); no folder: {}."""
    return {
        p.relative_to(folder).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


def test_renameat2_really_exchanges_two_directories_here(tmp_path):
    """The premise of the design on this Linux: one call swaps two directories."""
    (tmp_path / "a").mkdir()
    (tmp_path / "a" / "x").write_text("a")
    (tmp_path / "b").mkdir()
    (tmp_path / "b" / "y").write_text("b")
    assert exchange.exchange_atomic(tmp_path / "a", tmp_path / "b")
    assert (tmp_path / "a" / "y").read_text() == "b"
    assert (tmp_path / "b" / "x").read_text() == "a"


def test_fallback_without_renameat2_gives_the_same_result(tmp_path, monkeypatch):
    monkeypatch.setattr(exchange, "_renameat2", lambda: None)
    for name in ("new", "current"):
        (tmp_path / name).mkdir()
        (tmp_path / name / "file").write_text(name)
    exchange.exchange(tmp_path / "new", tmp_path / "current", tmp_path / "old")
    assert (tmp_path / "current" / "file").read_text() == "new"
    assert (tmp_path / "old" / "file").read_text() == "current"
    assert not (tmp_path / "new").exists()


def test_recover_puts_back_the_old_set_a_killed_fallback_left_aside(tmp_path):
    """A kill between the fallback's two renames leaves fits/ absent and .fits.old/ full."""
    (tmp_path / ".fits.old").mkdir()
    (tmp_path / ".fits.old" / "a.json").write_text("old")
    (tmp_path / ".fits.new").mkdir()
    publish.recover(tmp_path / "fits")
    assert (tmp_path / "fits" / "a.json").read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fits"]


def _sets(tmp_path: Path, build: Path | None = None):
    """Old set (19 files, 342 kB) in tmp_path/fits, new products (570 kB) in `build`
    (default tmp_path/build): the products, and the digests of the old and the new set."""
    build = tmp_path / "build" if build is None else build
    names = [f"f{i:02d}.bin" for i in range(10)] + [f"sub/t{i}.csv" for i in range(9)]
    products = {}
    for i, name in enumerate(names):
        (tmp_path / "fits" / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / "fits" / name).write_bytes(b"old %d\n" % i * 3000)
        source = build / name
        source.parent.mkdir(parents=True, exist_ok=True)
        source.write_bytes(b"new %d\n" % i * 5000)
        products[name] = source
    return products, _digests(tmp_path / "fits"), _digests(build)


def _publish_command(tmp_path: Path, products: dict[str, Path], log: Path | None = None):
    names = sorted(products)
    log = tmp_path / "publish.log" if log is None else log
    return [
        sys.executable, "-m", "tvcaero.pipeline.publish", str(log), "fits",
        str(tmp_path / "publish.json"), *(str(products[n]) for n in names), *names,
    ]  # fmt: skip


def test_killed_publish_leaves_the_old_or_the_new_set_exactly(tmp_path):
    """SIGKILL the publish process at 50 random moments across its run (0 to 1.2 times its
    longest measured duration, and 5 more at 3 times it, when it has surely finished): each
    time fits/ is exactly the old or the new set, no temp file is in it, and the next publish
    cleans up and gives the new set."""
    products, old, new = _sets(tmp_path)
    command = _publish_command(tmp_path, products)
    durations = []
    for _ in range(3):  # the longest of three: a loaded machine slows every run
        start = time.perf_counter()
        subprocess.run(command, cwd=tmp_path, check=True)
        durations.append(time.perf_counter() - start)
    duration = max(durations)
    assert _digests(tmp_path / "fits") == new
    rng = random.Random(10)
    moments = [rng.uniform(0, 1.2 * duration) for _ in range(50)] + [3 * duration] * 5
    outcomes = set()
    for moment in moments:
        shutil.rmtree(tmp_path / "fits")
        for name, source in products.items():  # back to the old set
            (tmp_path / "fits" / name).parent.mkdir(parents=True, exist_ok=True)
            (tmp_path / "fits" / name).write_bytes(source.read_bytes().replace(b"new", b"old"))
        old = _digests(tmp_path / "fits")
        process = subprocess.Popen(command, cwd=tmp_path)
        time.sleep(moment)
        process.send_signal(signal.SIGKILL)
        process.wait()
        found = _digests(tmp_path / "fits")
        assert found in (old, new)
        outcomes.add("new" if found == new else "old")
    assert outcomes == {"old", "new"}  # the moments did cover the whole step
    subprocess.run(command, cwd=tmp_path, check=True)
    assert _digests(tmp_path / "fits") == new
    assert sorted(p.name for p in tmp_path.iterdir() if p.name.startswith(".fits")) == []


def test_reader_never_misses_a_file_during_publishes(tmp_path):
    products, _, _ = _sets(tmp_path)
    stop, misses, reads = threading.Event(), [], [0]

    def reader():
        while not stop.is_set():
            for name in products:
                try:
                    (tmp_path / "fits" / name).read_bytes()
                    reads[0] += 1
                except FileNotFoundError as error:
                    misses.append(error)

    thread = threading.Thread(target=reader)
    thread.start()
    try:
        for _ in range(20):
            publish.publish(products, tmp_path / "fits", tmp_path / "publish.json")
    finally:
        stop.set()
        thread.join()
    assert reads[0] > 0
    assert misses == []


def test_full_disk_fails_with_one_message_and_keeps_fits(tmp_path):
    """A 600 kB tmpfs holding the old set (342 kB): the new set (570 kB) cannot be built
    beside it. One message names the file and says fits/ is unchanged; no traceback."""
    if os.geteuid() != 0 or not shutil.which("mount"):
        pytest.skip("needs root to mount a small tmpfs")
    disk = tmp_path / "disk"
    disk.mkdir()
    if subprocess.run(["mount", "-t", "tmpfs", "-o", "size=600k", "tmpfs", str(disk)]).returncode:
        pytest.skip("cannot mount a tmpfs here")
    try:
        products, old, _ = _sets(disk, tmp_path / "build")
        log = tmp_path / "publish.log"
        result = subprocess.run(
            _publish_command(disk, products, log), cwd=disk, capture_output=True, text=True
        )
        assert result.returncode == 1
        assert "Traceback" not in result.stderr + log.read_text()
        message = job_error(log)  # what the workflow's onerror handler prints last
        assert re.fullmatch(
            r"fits/(f\d\d\.bin|sub/t\d\.csv): could not be written \(the disk is full\); "
            r"fits/ is unchanged, .*",
            message,
            flags=re.S,
        ), message
        assert _digests(disk / "fits") == old
        assert sorted(p.name for p in disk.iterdir()) == ["fits"]
    finally:
        subprocess.run(["umount", str(disk)], check=True)


def test_read_only_subfolder_keeps_a_complete_set(tmp_path):
    """`chattr +i fits/sub`: the swap of fits/ still succeeds (the new set is complete), and
    the old set, which cannot be removed, is reported and removed by a later run."""
    if os.geteuid() != 0 or not shutil.which("chattr"):
        pytest.skip("needs root and chattr")
    products, old, new = _sets(tmp_path)
    if subprocess.run(["chattr", "+i", str(tmp_path / "fits" / "sub")]).returncode:
        pytest.skip("this file system has no immutable flag")
    try:
        result = subprocess.run(
            _publish_command(tmp_path, products), cwd=tmp_path, capture_output=True, text=True
        )
        assert _digests(tmp_path / "fits") in (old, new)
        assert "Traceback" not in result.stderr
    finally:
        for path in tmp_path.rglob("sub"):
            subprocess.run(["chattr", "-i", str(path)], check=True)
    subprocess.run(_publish_command(tmp_path, products), cwd=tmp_path, check=True)
    assert _digests(tmp_path / "fits") == new
    assert not (tmp_path / ".fits.old").exists()


# --- the workflow ------------------------------------------------------------------------------


def test_killed_snakemake_runs_recover_with_a_plain_snakemake(finished_run, tmp_path):
    """SIGKILL whole `snakemake --forceall` runs at 5 moments: fits/ is each time the old set
    exactly (the rerun gives the same bytes, so old and new are equal), and a plain
    `snakemake` afterwards succeeds (no --unlock, no --rerun-incomplete) with nothing left."""
    directory = tmp_path / "w"
    shutil.copytree(finished_run, directory, symlinks=True)
    before = _digests(directory / "fits")
    rng = random.Random(3)
    for _ in range(5):
        process = subprocess.Popen(
            [sys.executable, "-m", "snakemake", "--cores", "2", "--forceall", "--quiet"],
            cwd=directory,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            start_new_session=True,
        )
        time.sleep(rng.uniform(0.5, 5.0))
        os.killpg(process.pid, signal.SIGKILL)
        process.wait()
        assert _digests(directory / "fits") == before
        result = snakemake(directory)
        assert result.returncode == 0, result.stderr[-3000:]
        assert _digests(directory / "fits") == before
        assert not [p for p in directory.iterdir() if p.name.startswith(".fits.")]


def test_fits_changed_by_hand_is_published_again_once(finished_run, tmp_path):
    directory = tmp_path / "w"
    shutil.copytree(finished_run, directory, symlinks=True)
    before = _digests(directory / "fits")
    (directory / "fits" / "tables" / "CL_mach_alpha.csv").unlink()
    (directory / "fits" / "cases.csv").write_text("edited\n")
    assert snakemake(directory).returncode == 0
    assert _digests(directory / "fits") == before
    assert "Nothing to be done" in snakemake(directory, "--dry-run").stdout
    shutil.rmtree(directory / "fits")
    assert snakemake(directory).returncode == 0
    assert _digests(directory / "fits") == before


def test_failed_run_ends_with_tvcaeros_message_once(tmp_path):
    """A broken export (no Net row): the last line is tvcaero's message, printed once."""
    directory = copy_workflow(tmp_path)
    export = directory / "cfd_exports" / "alpha2.5_mach0.4.frp"
    export.write_text(export.read_text().replace("Net ", "Nett ", 1))
    result = snakemake(directory)
    assert result.returncode != 0
    message = "alpha2.5_mach0.4.frp, line 15: the table has no 'Net' row"
    assert (
        result.stderr.rstrip()
        .splitlines()[-1]
        .lstrip(" -")
        .startswith("cfd_exports/alpha2.5_mach0.4.frp, line 15")
    ), result.stderr[-2000:]
    assert (result.stdout + result.stderr).count(message) == 1
    assert "Traceback" not in result.stderr


def test_a_failed_run_fails_again_until_its_input_is_fixed(finished_run, tmp_path):
    """After a good run, a broken export: every following plain `snakemake` runs the failed
    step again and fails with the same message (not "Nothing to be done" over the last good
    fits/, which stays as it was throughout)."""
    directory = tmp_path / "w"
    shutil.copytree(finished_run, directory, symlinks=True)
    before = _digests(directory / "fits")
    export = directory / "cfd_exports" / "alpha2.5_mach0.4.frp"
    export.write_text(export.read_text().replace("Net ", "Nett ", 1))
    message = "alpha2.5_mach0.4.frp, line 15: the table has no 'Net' row"
    for _ in range(2):
        result = snakemake(directory)
        assert result.returncode != 0 and message in result.stderr, result.stderr[-2000:]
        assert _digests(directory / "fits") == before


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (
            ("cfd_exports/cases.csv", "alpha0_mach0.2.frp,0,0.2", "alpha0_mach0.2.frp,0,2"),
            "cfd_exports/cases.csv, line 2: mach = 2.0 is outside (0, 1): the model is subsonic",
        ),
        (
            ("config.yaml", "  length: 0.5 ft", "  length: 0.5 ft\n  length: 0.6 ft"),
            "the key 'length' appears twice",
        ),
    ],
)
def test_bad_input_found_while_parsing_ends_with_its_message(tmp_path, edit, message):
    """A bad manifest row or config key, found while Snakemake parses the workflow: the last
    line is tvcaero's message, printed once, with no traceback under it."""
    directory = copy_workflow(tmp_path)
    name, old, new = edit
    path = directory / name
    assert old in path.read_text()
    path.write_text(path.read_text().replace(old, new, 1))
    result = snakemake(directory)
    assert result.returncode == 1
    assert result.stderr.rstrip().splitlines()[-1].startswith("Error: ")
    assert message in result.stderr.rstrip().splitlines()[-1], result.stderr[-2000:]
    assert (result.stdout + result.stderr).count(message) == 1
    assert "Traceback" not in result.stderr and 'File "' not in result.stderr


def test_forget_removes_a_folder_output_with_its_files(tmp_path):
    """The figures are a directory() output: after a failure, forget removes that folder (it
    raised IsADirectoryError on it, in onerror) as well as the files."""
    figures, record = tmp_path / "build" / "figures", tmp_path / "build" / "cases.json"
    figures.mkdir(parents=True)
    (figures / "fig5_lift_vs_mach.png").write_bytes(b"png")
    (figures / ".snakemake_timestamp").write_bytes(b"")
    record.write_text("[]\n")
    publish.forget([record, figures, tmp_path / "build" / "never_written.csv"])
    assert list((tmp_path / "build").iterdir()) == []


def test_a_source_folder_is_published_as_the_files_it_holds(tmp_path):
    """A folder product (the figures, whose set depends on the data) is published as its files
    under the folder's name; Snakemake's .snakemake_timestamp and temporaries are not."""
    source = tmp_path / "build" / "figures"
    source.mkdir(parents=True)
    for name in ("fig5_lift_vs_mach.png", "fig5_lift_vs_mach.pdf", ".snakemake_timestamp"):
        (source / name).write_bytes(name.encode())
    (source / ".fig7.png.tmp123").write_bytes(b"half")
    table = tmp_path / "build" / "cases.csv"
    table.write_text("case\n")
    files = publish.folder_files({"figures": source, "cases.csv": table})
    assert files == {
        "cases.csv": table,
        "figures/fig5_lift_vs_mach.pdf": source / "fig5_lift_vs_mach.pdf",
        "figures/fig5_lift_vs_mach.png": source / "fig5_lift_vs_mach.png",
    }
    publish.publish(files, tmp_path / "fits", tmp_path / "build" / "publish.json")
    assert _digests(tmp_path / "fits") == {
        name: hashlib.sha256(path.read_bytes()).hexdigest() for name, path in files.items()
    }
