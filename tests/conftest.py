"""Shared fixtures: paths of the repository and a scratch copy of the workflow."""

from __future__ import annotations

import copy
import functools
import json
import shutil
import subprocess
import sys
from importlib import metadata
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
WORKFLOW_FILES = ("Snakefile", "config.yaml", "workflow", "cfd_exports", "profiles")
#: The workflow's code alone (a run's config and exports come from elsewhere).
CODE_FILES = ("Snakefile", "workflow", "profiles")


@functools.cache
def _in_git_checkout() -> bool:
    """Whether the repository is the top of a git checkout with a commit (not an unpacked
    sdist, which may even lie inside another repository)."""
    try:
        result = subprocess.run(
            ["git", "-C", str(ROOT), "rev-parse", "--show-toplevel", "--verify", "HEAD"],
            capture_output=True,
            text=True,
            check=False,
        )
    except FileNotFoundError:  # no git on the machine
        return False
    return result.returncode == 0 and Path(result.stdout.splitlines()[0]).resolve() == ROOT


def committed_bytes(path: str) -> bytes:
    """The file `path` (relative to the repository) as the checked-out commit holds it
    (``git show HEAD:path``), so that the golden tests compare with what the commit recorded
    even after the README's first command (``snakemake``) rewrote fits/ with this machine's
    library versions; outside a git checkout, the file as it is."""
    if not _in_git_checkout():
        return (ROOT / path).read_bytes()
    return subprocess.run(
        ["git", "-C", str(ROOT), "show", f"HEAD:{path}"], capture_output=True, check=True
    ).stdout


def committed_files(folder: str) -> list[str]:
    """The files under `folder` (relative to the repository) that the commit holds, relative
    to `folder`, sorted; outside a git checkout, those the folder holds."""
    if not _in_git_checkout():
        base = ROOT / folder
        return sorted(p.relative_to(base).as_posix() for p in base.rglob("*") if p.is_file())
    listing = subprocess.run(
        ["git", "-C", str(ROOT), "ls-tree", "-r", "--name-only", "HEAD", "--", f"{folder}/"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    return sorted(line.removeprefix(f"{folder}/") for line in listing.splitlines())


def recorded_versions_installed() -> tuple[bool, dict[str, str]]:
    """Whether this machine has the library versions recorded in the committed coefficients
    file (those that wrote the commit's fits/ and the example's exports), and those versions.
    Read from the commit, not the working tree: `snakemake` rewrites fits/ with whatever
    versions are installed, which would make any installed versions "the recorded ones"."""
    document = json.loads(committed_bytes("fits/coefficients.json"))
    recorded = document["provenance"]["packages"]
    return all(metadata.version(p) == v for p, v in recorded.items()), recorded


def reduced(exports, **arguments) -> dict:
    """The JSON object of the case record that `tvcaero.pipeline.steps.reduce_case_record` makes of
    `exports` (as ``build/cases.json`` holds it; histories apart)."""
    from tvcaero.pipeline.steps import reduce_case_record

    record, _ = reduce_case_record(exports, **arguments)
    return record.to_json()


def changed(config: dict, **changes) -> dict:
    """A deep copy of `config` with each dotted key (``cfd.mesh.level``) set to its value, or
    removed where the value is None."""
    config = copy.deepcopy(config)
    for dotted, value in changes.items():
        *parents, key = dotted.split(".")
        node = config
        for parent in parents:
            node = node[parent]
        if value is None:
            del node[key]
        else:
            node[key] = value
    return config


def copy_workflow(target: Path, names: tuple[str, ...] = WORKFLOW_FILES) -> Path:
    """Copy what a user's checkout holds for a run (no fits/, no build/) into `target`; with
    `names`, only those files and folders of the repository."""
    for name in names:
        source = ROOT / name
        if source.is_dir():
            shutil.copytree(source, target / name, ignore=shutil.ignore_patterns("__pycache__"))
        else:
            shutil.copy2(source, target / name)
    return target


def snakemake(directory: Path, *args: str, cores: int = 2) -> subprocess.CompletedProcess:
    """Run the Snakemake command line in `directory` with `cores` cores; never raises."""
    return subprocess.run(
        [sys.executable, "-m", "snakemake", "--cores", str(cores), *args],
        cwd=directory,
        capture_output=True,
        text=True,
        check=False,
    )


@pytest.fixture(scope="session")
def finished_run(tmp_path_factory) -> Path:
    """A copy of the workflow on which `snakemake` has run once, successfully."""
    directory = copy_workflow(tmp_path_factory.mktemp("workflow"))
    result = snakemake(directory)
    assert result.returncode == 0, result.stderr[-4000:]
    return directory
