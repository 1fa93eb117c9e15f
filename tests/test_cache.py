"""The caches cannot lie: a damaged reduction or unit cache entry is recomputed (with a log
line), never published and never a crash; a forced run recomputes every case; provenance names
the files as the manifest does now; a dry run writes nothing outside Snakemake's .snakemake/."""

from __future__ import annotations

import copy
import csv
import json
import logging
import re
import shutil
from pathlib import Path

import pytest
import yaml

from conftest import ROOT, copy_workflow, snakemake
from tvcaero.files import sha256
from tvcaero.pipeline.steps import reduce_cases_step
from tvcaero.settings.config import load_settings
from tvcaero.settings.units import UnitCache, to_si

SHIPPED = yaml.safe_load((ROOT / "config.yaml").read_text())
CASE = "alpha5_mach0.5.frp"  # C_L = 0.46888 in the bundled example
OTHER = "alpha2.5_mach0.4.frp"


# --- the reduction step ------------------------------------------------------------------------


def _step_inputs(tmp_path: Path) -> dict:
    """Two cases of the bundled example, copied to `tmp_path`, with the shipped settings."""
    settings = load_settings(copy.deepcopy(SHIPPED))
    freestream = settings.freestream
    cases = {}
    for name, alpha, mach in ((CASE, 5.0, 0.5), (OTHER, 2.5, 0.4)):
        shutil.copy2(ROOT / "cfd_exports" / name, tmp_path / name)
        state = {
            "alpha_deg": alpha,
            "mach": mach,
            "pressure": freestream.pressure,
            "temperature": freestream.temperature,
            "gamma": freestream.gamma,
            "gas_constant": freestream.gas_constant,
        }
        cases[name] = {"file": name, "exports": [str(tmp_path / name)], "state": state}
    return {
        "cases": cases,
        "settings": settings.reduction,
    }


def _reduce(inputs: dict, output: Path, cache: Path) -> str:
    reduce_cases_step(
        inputs["cases"],
        str(output),
        str(output.with_name("histories.json")),
        settings=inputs["settings"],
        cache=str(cache),
    )
    return output.read_text()


def _entry_of(cache: Path, export: Path) -> Path:
    """The cache file whose record is that of `export` (found by the export's SHA-256)."""
    (entry,) = [p for p in cache.glob("*.json") if f'"sha256":"{sha256(export)}"' in p.read_text()]
    return entry


def _edit_cl(entry: Path, _other: Path) -> None:
    text = entry.read_text()
    (cl,) = [part for part in text.split(",") if part.startswith('"CL":0.46888')]
    entry.write_text(text.replace(cl, '"CL":0.9'))


def _overwrite(entry: Path, other: Path) -> None:
    shutil.copy2(other, entry)


def _truncate(entry: Path, _other: Path) -> None:
    entry.write_bytes(entry.read_bytes()[: entry.stat().st_size // 2])


def _binary(entry: Path, _other: Path) -> None:
    entry.write_bytes(b"\xff\xfe\x00" * 50)


def _empty(entry: Path, _other: Path) -> None:
    entry.write_bytes(b"")


@pytest.mark.parametrize("damage", [_edit_cl, _overwrite, _truncate, _binary, _empty])
def test_damaged_entry_is_recomputed_with_a_log_line(tmp_path, caplog, damage):
    """Whatever happened to a case's cache entry, the step writes what a reduction without any
    cache writes, byte for byte, and says which entry it did not trust."""
    inputs = _step_inputs(tmp_path)
    fresh = _reduce(inputs, tmp_path / "fresh.json", tmp_path / "fresh-cache")
    cache = tmp_path / "cache"
    assert _reduce(inputs, tmp_path / "first.json", cache) == fresh
    entry = _entry_of(cache, tmp_path / CASE)
    damage(entry, _entry_of(cache, tmp_path / OTHER))
    with caplog.at_level(logging.INFO, logger="tvcaero"):
        assert _reduce(inputs, tmp_path / "again.json", cache) == fresh
    assert f"{entry}: cache entry " in caplog.text
    assert "2 cases: 1 reduced, 1 unchanged" in caplog.text
    records = json.loads(fresh)
    assert [r["case"] for r in records] == [OTHER, CASE]
    assert records[1]["CL"] == pytest.approx(0.46888, abs=5e-6)


def test_cached_record_names_the_case_as_the_manifest_does_now(tmp_path):
    """The same export under another case name and path is read back from the cache (its
    content did not change) but published under its new name and path."""
    inputs = _step_inputs(tmp_path)
    cache = tmp_path / "cache"
    _reduce(inputs, tmp_path / "first.json", cache)
    moved = tmp_path / "sub" / CASE
    moved.parent.mkdir()
    (tmp_path / CASE).rename(moved)
    entry = inputs["cases"].pop(CASE)
    inputs["cases"]["sub__" + CASE] = {**entry, "file": f"sub/{CASE}", "exports": [str(moved)]}
    records = json.loads(_reduce(inputs, tmp_path / "moved.json", cache))
    (record,) = [r for r in records if r["case"] == "sub__" + CASE]
    assert record["file"] == f"sub/{CASE}"
    assert all(used.startswith(f"{CASE}, line ") for used in record["tables_used"])
    assert str(tmp_path) not in (tmp_path / "moved.json").read_text()
    assert len(list(cache.glob("*.json"))) == 2  # reused, not reduced again
    # an entry holds what the exports' content determines, not the names the manifest gives
    assert not any(
        '"case":' in p.read_text() or '"file":' in p.read_text() for p in cache.glob("*.json")
    )


def test_temporary_file_of_a_killed_run_is_removed(tmp_path):
    inputs = _step_inputs(tmp_path)
    cache = tmp_path / "cache"
    _reduce(inputs, tmp_path / "first.json", cache)
    leftover = cache / f".{_entry_of(cache, tmp_path / CASE).name}.k1ll3d"
    leftover.write_text("{")
    _reduce(inputs, tmp_path / "again.json", cache)
    assert not leftover.exists()
    assert len(list(cache.iterdir())) == 2


def test_unit_cache_is_used_only_inside_its_block_and_checked_on_read(tmp_path, caplog):
    """Conversions are cached only inside ``with cache.used()`` (no global state outside it),
    written only by save(), and an entry edited by hand is dropped with a log line."""
    path = tmp_path / "units.json"
    cache = UnitCache.read(path)
    with cache.used():
        assert to_si("72 in^2", "area", "reference.area") == pytest.approx(0.0254**2 * 72)
    assert not path.exists()
    assert to_si("3 ft", "length", "x") == pytest.approx(0.9144)  # outside: not cached
    assert list(cache.conversions) == ["72 in^2|area"]
    cache.save()
    assert UnitCache.read(path).conversions == cache.conversions
    document = json.loads(path.read_text())
    document["conversions"]["72 in^2|area"]["si"] *= 10
    path.write_text(json.dumps(document))
    with caplog.at_level(logging.WARNING, logger="tvcaero"):
        assert UnitCache.read(path).conversions == {}
    assert "entry '72 in^2|area' fails its check" in caplog.text


# --- the workflow --------------------------------------------------------------------------------


@pytest.fixture
def run_copy(finished_run, tmp_path) -> Path:
    """A private copy of the finished run (inputs, products and Snakemake's metadata)."""
    directory = tmp_path / "w"
    shutil.copytree(finished_run, directory, symlinks=True)
    return directory


def _published(directory: Path) -> dict[str, dict[str, str]]:
    with (directory / "fits" / "cases.csv").open() as handle:
        return {row["case"]: row for row in csv.DictReader(handle)}


def _run(directory: Path, *args: str):
    result = snakemake(directory, *args)
    assert result.returncode == 0, result.stderr[-3000:]
    return result


def _summary(directory: Path) -> str:
    """The reduction's summary line in the reduce job's log."""
    log = (directory / "build" / "logs" / "reduce.log").read_text()
    return re.search(r"\d+ cases: \d+ reduced, .*", log).group(0)


@pytest.mark.parametrize("forced", [True, False])
def test_hand_edited_entry_is_never_published(run_copy, forced):
    """C_L 0.46888 -> 0.9 in the cache: `snakemake --forceall` reduces every case again, and a
    plain run that reduces because another export changed recomputes the edited entry."""
    before = _published(run_copy)
    cache = run_copy / "build" / "cache" / "cases"
    entry = _entry_of(cache, run_copy / "cfd_exports" / CASE)
    _edit_cl(entry, entry)
    if forced:
        _run(run_copy, "--forceall")
    else:
        other = run_copy / "cfd_exports" / OTHER
        other.write_text(other.read_text() + "\n")
        _run(run_copy)
    assert _published(run_copy)[CASE]["CL"] == before[CASE]["CL"]
    assert float(before[CASE]["CL"]) == pytest.approx(0.46888, abs=5e-6)
    log = (run_copy / "build" / "logs" / "reduce.log").read_text()
    if forced:
        assert _summary(run_copy).startswith("18 cases: 18 reduced, 0 unchanged")
    else:
        assert f"{entry.relative_to(run_copy)}: cache entry fails its SHA-256 check" in log


def test_forcerun_of_the_reduction_reduces_every_case(run_copy):
    _run(run_copy, "--forcerun", "reduce")
    assert _summary(run_copy).startswith("18 cases: 18 reduced, 0 unchanged")


def test_overwritten_or_truncated_entry_is_recomputed(run_copy):
    """One entry replaced by another case's, one cut in half: every case is published once,
    with its own values, and the run does not crash."""
    before = _published(run_copy)
    cache = run_copy / "build" / "cache" / "cases"
    exports = run_copy / "cfd_exports"
    shutil.copy2(_entry_of(cache, exports / OTHER), _entry_of(cache, exports / CASE))
    _truncate(_entry_of(cache, exports / "alpha0_mach0.2.frp"), cache)
    touched = exports / "alpha5_mach0.7.frp"
    touched.write_text(touched.read_text() + "\n")
    _run(run_copy)
    assert _summary(run_copy).startswith("18 cases: 3 reduced, 15 unchanged")
    assert _published(run_copy) == before


def _unit_entries(directory: Path) -> tuple[Path, dict]:
    path = directory / "build" / "cache" / "units.json"
    return path, json.loads(path.read_text())


def test_units_cache_entry_set_tenfold_is_not_used(run_copy):
    """A hand-edited reference area (10x) in build/cache/units.json fails its check: pint
    converts it again, so nothing reruns and no coefficient changes."""
    before = (run_copy / "fits" / "coefficients.json").read_bytes()
    path, document = _unit_entries(run_copy)
    document["conversions"]["0.5 ft^2|area"]["si"] *= 10
    path.write_text(json.dumps(document, indent=1))
    result = _run(run_copy)
    assert (run_copy / "fits" / "coefficients.json").read_bytes() == before
    assert "Nothing to be done" in result.stderr
    assert "build/cache/units.json: entry '0.5 ft^2|area' fails its check" in result.stderr
    _run(run_copy, "--forceall")  # a run with jobs stores the entry again, sealed
    assert _unit_entries(run_copy)[1]["conversions"]["0.5 ft^2|area"]["si"] == pytest.approx(
        0.5 * 0.3048**2, rel=1e-15
    )


def test_moved_export_is_published_under_its_new_name(run_copy):
    """An export moved into a subfolder (manifest updated): fits/ names it as it is now, and
    its record still comes from the cache (its bytes did not change)."""
    exports = run_copy / "cfd_exports"
    (exports / "sub").mkdir()
    (exports / CASE).rename(exports / "sub" / CASE)
    manifest = exports / "cases.csv"
    manifest.write_text(manifest.read_text().replace(f"\n{CASE},", f"\nsub/{CASE},"))
    _run(run_copy)
    assert _summary(run_copy).startswith("18 cases: 0 reduced, 18 unchanged")
    published = _published(run_copy)
    assert CASE not in published
    assert published["sub__" + CASE]["file"] == f"sub/{CASE}"
    document = json.loads((run_copy / "fits" / "coefficients.json").read_text())
    text = json.dumps(document)
    assert f'"file": "sub/{CASE}"' in text
    assert f'"file": "{CASE}"' not in text


def _state(directory: Path) -> dict[str, tuple[int, int]]:
    """(mtime, size) of every path outside Snakemake's own .snakemake/ folder."""
    return {
        str(p.relative_to(directory)): (p.stat().st_mtime_ns, p.stat().st_size)
        for p in directory.rglob("*")
        if p.relative_to(directory).parts[0] != ".snakemake"
    }


@pytest.mark.parametrize("args", [(), ("--forceall",)])
def test_dry_run_writes_nothing(tmp_path, run_copy, args):
    """`snakemake -n` on a fresh copy and on a run one whose config gained a new unit text
    (72 in^2) writes no file and changes none (Snakemake's .snakemake/ aside)."""
    fresh = tmp_path / "fresh"
    fresh.mkdir()
    copy_workflow(fresh)
    config = run_copy / "config.yaml"
    config.write_text(config.read_text().replace("area: 0.5 ft^2", "area: 72 in^2"))
    for directory in (fresh, run_copy):
        before = _state(directory)
        _run(directory, "--dry-run", *args)
        assert _state(directory) == before


# --- joining cached record texts ----------------------------------------------------------------


def test_cache_key_follows_paths_within_the_case_not_where_the_case_is(tmp_path):
    """An OpenFOAM case's two `force.dat` files (first run in 0/, restart in 300/): renaming
    the restart's time directory (its start time) gives a new key although no byte changed,
    and moving the whole case folder keeps the key (the record does not depend on it)."""
    from tvcaero.example.openfoam import openfoam_case_files
    from tvcaero.example.table2 import example_cases
    from tvcaero.files import sha256
    from tvcaero.pipeline.steps import _CaseKeys

    def key_of(folder: Path) -> str:
        digests = {str(p): sha256(p) for p in folder.rglob("*.dat")}
        return _CaseKeys({}).of({"mach": 0.3}, digests)

    case = tmp_path / "a" / "case"
    for name, text in openfoam_case_files(example_cases()[0]).items():
        (case / name).parent.mkdir(parents=True, exist_ok=True)
        (case / name).write_text(text)
    original = key_of(case)
    moved = tmp_path / "b" / "elsewhere"
    moved.parent.mkdir()
    shutil.move(case, moved)
    assert key_of(moved) == original
    (moved / "postProcessing/forces/300").rename(moved / "postProcessing/forces/250")
    assert key_of(moved) != original
