"""tvcaero as a library: its data travel with the package, the evaluator and the exporters
import none of the pipeline's heavy dependencies, and the version is the one the metadata
states (the wheel built from the checkout is installed and run outside it by ``.ci/run``)."""

from __future__ import annotations

import json
import re
import subprocess
import sys
import tomllib
from fnmatch import fnmatch
from pathlib import Path

import pytest

from conftest import ROOT
from tvcaero.files import package_data

#: The pipeline's dependencies a simulation team that only evaluates the model never needs.
PIPELINE_ONLY = ("snakemake", "lmfit", "matplotlib", "pandas")

DATA = ROOT / "workflow" / "tvcaero" / "data"
_COEFFICIENTS = str(ROOT / "fits" / "coefficients.json")


def _modules_after(code: str) -> set[str]:
    """The top-level modules a fresh interpreter holds after running `code`."""
    script = f"{code}\nimport json, sys\nprint(json.dumps(sorted(sys.modules)))"
    result = subprocess.run(
        [sys.executable, "-c", script],
        capture_output=True,
        text=True,
        check=True,
        cwd=ROOT / "tests",
    )
    return {name.split(".")[0] for name in json.loads(result.stdout.splitlines()[-1])}


@pytest.mark.parametrize(
    ("code", "baseline"),
    [
        ("import tvcaero; tvcaero.AeroModel", ""),
        (f"from tvcaero import AeroModel; AeroModel.from_json({_COEFFICIENTS!r})", ""),
        ("import tvcaero.export.jsbsim, tvcaero.products.lookup, tvcaero.cli", ""),
        # RocketPy itself imports matplotlib: only what tvcaero's adapter adds counts
        ("import tvcaero.export.rocketpy", "import rocketpy"),
    ],
)
def test_the_evaluator_and_exporters_import_no_pipeline_dependency(code, baseline):
    """Would fail if model.py, document.py or an exporter imported lmfit (fitting), matplotlib
    (figures), pandas (tables) or snakemake at module level."""
    loaded = _modules_after(code) - (_modules_after(baseline) if baseline else set())
    assert "tvcaero" in loaded
    assert not loaded & set(PIPELINE_ONLY), sorted(loaded & set(PIPELINE_ONLY))


def test_the_import_check_sees_a_heavy_import():
    """The check above can fail: importing the figures module loads matplotlib."""
    assert "matplotlib" in _modules_after("import tvcaero.products.figures")


def test_every_data_file_is_declared_as_package_data():
    """pyproject.toml's package-data patterns cover every file in tvcaero/data/ (a file they
    miss would be absent from the wheel, as the schemas once were)."""
    pyproject = tomllib.loads((ROOT / "pyproject.toml").read_text())
    patterns = pyproject["tool"]["setuptools"]["package-data"]["tvcaero"]
    files = [p.relative_to(DATA.parent).as_posix() for p in DATA.iterdir() if p.is_file()]
    assert files
    for name in files:
        assert any(fnmatch(name, pattern) for pattern in patterns), name


@pytest.mark.parametrize("name", ["config.schema.yaml", "coefficients.schema.json"])
def test_package_data_is_read_from_the_package(name):
    path = package_data(name)
    assert path == DATA / name  # the editable install: the checkout's package folder
    assert path.read_text().strip()


def test_missing_package_data_is_named():
    with pytest.raises(FileNotFoundError, match=r"package data 'nothing\.json' is missing"):
        package_data("nothing.json")


def test_version_option_prints_the_installed_version():
    from importlib.metadata import version

    result = subprocess.run(
        [sys.executable, "-m", "tvcaero.cli", "--version"],
        capture_output=True,
        text=True,
        check=True,
    )
    assert result.stdout.strip() == f"tvcaero {version('tvcaero')}"


def test_changelog_states_the_current_version_and_its_schema_versions():
    """CHANGELOG.md (Keep a Changelog) has a section for the version pyproject.toml states,
    and that section says which coefficients schema versions this tvcaero writes and reads
    (the version policy ties the two: a schema change without a new section fails here)."""
    from tvcaero.fit.document import READABLE_SCHEMA_VERSIONS, SCHEMA_VERSION

    pyproject = tomllib.loads((ROOT / "pyproject.toml").read_text())
    changelog = (ROOT / "CHANGELOG.md").read_text()
    version = pyproject["project"]["version"]
    section = re.search(
        rf"^## \[{re.escape(version)}\] - \d{{4}}-\d\d-\d\d\n\n(.*)$", changelog, re.M
    )
    assert section, f"no section for {version}"
    reads = ", ".join(READABLE_SCHEMA_VERSIONS)
    assert section.group(1) == f"Writes coefficients schema {SCHEMA_VERSION}; reads {reads}."


def test_data_folder_is_inside_the_package():
    assert Path(package_data("tvcaero.mplstyle")).parent.parent.name == "tvcaero"
