"""The premises of tvcaero's library workarounds, each checked against the library itself (most on
a tiny Snakefile in a scratch folder), so that a test here fails when the behaviour a workaround
relies on changes, before the workaround silently stops working or starts doing harm.

Premises checked elsewhere: Snakemake's exit timer (test_snakemake_timer.py), the frozen objects
at exit (test_exitgc.py), the PDF fonts' layout tables (test_pdffonts.py), the forked drawer
(test_drawer.py), Fluent's SI labels read without pint (test_fluent.py), the atomic exchange of
fits/ (test_publish.py).
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from conftest import ROOT, copy_workflow, snakemake
from tvcaero.settings.configfile import read_config

# --- run: jobs in Snakemake's own process (the premise of issue 20's rules in threads) ---

_PID_SNAKEFILE = """
import os

with open("parses.txt", "a") as parses:  # one line per process that parses this file
    parses.write(f"{os.getpid()}\\n")


rule job:
    output:
        "pid.txt",
    run:
        with open(output[0], "w") as pid:
            pid.write(str(os.getpid()))
"""


@pytest.mark.parametrize("threads", [True, False], ids=["force-use-threads", "default"])
def test_a_run_job_runs_in_snakemakes_process_only_with_force_use_threads(tmp_path, threads):
    """With ``--force-use-threads`` a ``run:`` job executes in the Snakemake process that parsed
    the workflow (its pid is Snakemake's, the Snakefile is parsed once); without it, in a new
    Snakemake process that parses the Snakefile again. Rules in threads save that process's
    start only while the first holds."""
    (tmp_path / "Snakefile").write_text(_PID_SNAKEFILE)
    flags = ["--force-use-threads"] if threads else []
    command = [sys.executable, "-m", "snakemake", "--cores", "1", "--quiet", *flags]
    process = subprocess.Popen(command, cwd=tmp_path, stderr=subprocess.PIPE, text=True)
    _, stderr = process.communicate()
    assert process.returncode == 0, stderr[-3000:]
    job = int((tmp_path / "pid.txt").read_text())
    parses = [int(line) for line in (tmp_path / "parses.txt").read_text().split()]
    if threads:
        assert job == process.pid
        assert parses == [process.pid]
    else:
        assert job != process.pid
        assert parses == [process.pid, job]


def test_the_workflow_profile_runs_run_jobs_in_snakemakes_process(tmp_path):
    """A bare ``snakemake`` in a folder with the workflow's default profile
    (profiles/default/profile.yaml, read by Snakemake as the workflow profile) runs a ``run:``
    job in its own process: the profile's ``force-use-threads`` is what the per-step rules
    (workflow/rules/products.smk) rely on. Without that key the same run parses twice."""
    (tmp_path / "Snakefile").write_text(_PID_SNAKEFILE)
    shutil.copytree(ROOT / "profiles" / "default", tmp_path / "profiles" / "default")
    profile = tmp_path / "profiles" / "default" / "profile.yaml"
    assert yaml.safe_load(profile.read_text())["force-use-threads"] is True

    def pids() -> tuple[int, int, list[int]]:
        for name in ("pid.txt", "parses.txt"):
            (tmp_path / name).unlink(missing_ok=True)
        command = [sys.executable, "-m", "snakemake", "--cores", "1", "--quiet"]
        process = subprocess.Popen(command, cwd=tmp_path, stderr=subprocess.PIPE, text=True)
        _, stderr = process.communicate()
        assert process.returncode == 0, stderr[-3000:]
        parses = [int(line) for line in (tmp_path / "parses.txt").read_text().split()]
        return process.pid, int((tmp_path / "pid.txt").read_text()), parses

    snakemake_pid, job, parses = pids()
    assert job == snakemake_pid and parses == [snakemake_pid]
    settings = yaml.safe_load(profile.read_text())
    del settings["force-use-threads"]
    profile.write_text(yaml.safe_dump(settings))
    snakemake_pid, job, parses = pids()
    assert job != snakemake_pid and parses == [snakemake_pid, job]


# --- the unit cache: a warm no-op run imports no pint (tvcaero.settings.units.UnitCache) ---


def _imports_pint(result: subprocess.CompletedProcess) -> bool:
    """Whether a run under ``python -X importtime`` imported pint (its stderr lists every
    module the process imported)."""
    assert "import time:" in result.stderr, result.stderr[-3000:]
    return re.search(r"^import time:.*\|\s+pint$", result.stderr, flags=re.M) is not None


def _importtime_snakemake(directory: Path, *args: str) -> subprocess.CompletedProcess:
    result = subprocess.run(
        [sys.executable, "-X", "importtime", "-m", "snakemake", "--cores", "1", *args],
        cwd=directory,
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 0, result.stderr[-3000:]
    return result


def test_a_warm_no_op_run_imports_no_pint(finished_run, tmp_path):
    """After a run (build/cache/units.json written), a no-op run of the workflow converts the
    config's units from the cache and imports pint nowhere: neither tvcaero's parse nor
    Snakemake (nor a library it loads) imports it. Without the cache the same parse does
    (so the check sees the import)."""
    warm = tmp_path / "warm"
    shutil.copytree(finished_run, warm, symlinks=True)
    assert (warm / "build" / "cache" / "units.json").is_file()
    result = _importtime_snakemake(warm)
    assert "Nothing to be done" in result.stderr
    assert not _imports_pint(result)
    (tmp_path / "cold").mkdir()
    cold = copy_workflow(tmp_path / "cold")  # no build/: no unit cache
    assert _imports_pint(_importtime_snakemake(cold, "--dry-run"))


# --- the lazy package import (tvcaero/__init__.py) ---


def _modules_after(code: str) -> set[str]:
    """Every module (dotted names) a fresh interpreter holds after running `code`."""
    script = f"{code}\nimport json, sys\nprint(json.dumps(sorted(sys.modules)))"
    result = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, check=True, cwd=ROOT
    )
    return set(json.loads(result.stdout.splitlines()[-1]))


def test_importing_the_package_and_the_publish_step_loads_neither_numpy_nor_metadata():
    """``import tvcaero`` (Snakemake's parse, every job) and the publish step's module load
    neither NumPy nor importlib.metadata: Python's start (site, the editable install's path
    hook) loads neither, and PEP 562's module ``__getattr__`` defers the public names until
    they are used. Using them does load them (so the check sees the import)."""
    heavy = {"numpy", "importlib.metadata"}
    assert not _modules_after("import tvcaero") & heavy
    assert not _modules_after("import tvcaero.pipeline.publish") & heavy
    assert "numpy" in _modules_after("from tvcaero import AeroModel")
    assert "importlib.metadata" in _modules_after("import tvcaero; tvcaero.__version__")


# --- the failure printer: it reads Snakemake's run log (tvcaero.pipeline.failures) ---

_FAILING_SNAKEFILE = """
from tvcaero.pipeline.failures import failed_rules, print_failure


rule broken:
    output:
        "never.txt",
    log:
        "logs/broken.log",
    shell:
        "echo '2026-01-01 00:00:00,000 ERROR the message of the failed step' > {log}; exit 1"


onerror:
    with open("failed_rules.json", "w") as handle:
        json.dump(sorted(failed_rules(log)), handle)
    print_failure(log)
"""


def test_the_failure_printer_finds_the_failed_job_and_its_log_in_snakemakes_run_log(tmp_path):
    """Snakemake passes ``onerror`` its run log(s), which name each failed job as ``Error in
    rule <name>:`` and its log as ``log: <path> (check log file…``, and the handler's atexit
    print comes after Snakemake's own last lines: the step's message is the run's last line."""
    (tmp_path / "Snakefile").write_text("import json\n" + _FAILING_SNAKEFILE)
    result = snakemake(tmp_path, cores=1)
    assert result.returncode == 1
    assert json.loads((tmp_path / "failed_rules.json").read_text()) == ["broken"]
    assert result.stderr.rstrip().splitlines()[-1] == "Error: the message of the failed step"


# --- onstart: the jobs to run and why (prepare_caches in workflow/rules/common.smk) ---

_ONSTART_SNAKEFILE = """
import json


rule all:
    input:
        "product.txt",


rule reduce:
    output:
        "product.txt",
    shell:
        "touch {output}"


onstart:
    dag = workflow.dag
    jobs = [job for job in dag.needrun_jobs() if job.rule.name == "reduce"]
    with open("onstart.json", "w") as handle:
        json.dump([dag.reason(job).forced for job in jobs], handle)
"""


def test_onstart_sees_the_jobs_to_run_and_whether_the_user_forced_them(tmp_path):
    """In ``onstart`` (called only when jobs will run, never in a dry run),
    ``workflow.dag.needrun_jobs()`` holds the jobs to run and ``dag.reason(job).forced`` says
    whether the user forced them (``--forceall``, ``--forcerun``, ``--force``): what
    prepare_caches reads to drop the case cache on a forced run only."""
    (tmp_path / "Snakefile").write_text(_ONSTART_SNAKEFILE)
    onstart = tmp_path / "onstart.json"

    def forced(*args: str) -> list[bool] | None:
        onstart.unlink(missing_ok=True)
        result = snakemake(tmp_path, *args, cores=1)
        assert result.returncode == 0, result.stderr[-3000:]
        return json.loads(onstart.read_text()) if onstart.exists() else None

    assert forced() == [False]  # the output is missing
    assert forced() is None  # nothing to do: no onstart
    assert forced("--dry-run", "--forceall") is None
    assert forced("--forceall") == [True]
    assert forced("--forcerun", "reduce") == [True]
    assert forced("--force", "product.txt") == [True]
    (tmp_path / "product.txt").unlink()
    assert forced() == [False]


# --- the strict config loader's copy of Snakemake's merge (tvcaero.settings.configfile.read_config)
# ---

_CONFIG_SNAKEFILE = """
import json

configfile: "base.yaml"

with open("merged.json", "w") as handle:
    json.dump(
        {
            "config": config,
            "configfiles": [str(p) for p in workflow.config_settings.configfiles],
            "overrides": workflow.config_settings.config,
        },
        handle,
    )
"""
_BASE = {
    "name": "base",
    "reference": {"area": "0.5 ft^2", "length": "0.1 m", "moment_center": [1, 0, 0]},
    "fit": {"bootstrap": {"samples": 600, "seed": 1}, "models": ["CL", "CD"]},
    "flag": True,
}
_EXTRA = {
    "reference": {"length": "0.2 m", "moment_center": [2, 0]},
    "fit": {"bootstrap": {"samples": 10}, "added": {"x": 1.5}},
    "flag": None,
}
_OVERRIDES = [
    "name=override",
    "fit={bootstrap: {seed: 7}}",
    "reference={area: 1 m^2}",
    "count=3",
]


def test_read_config_merges_as_snakemake_merges_configfile_configfile_and_config(tmp_path):
    """Snakemake's ``configfile:``, then ``--configfile``, then ``--config KEY=VALUE``
    (each value an int, float or bool, else YAML read with every scalar a string), nested
    mappings merged key by key, lists and scalars replaced: read_config given the same files and
    the overrides Snakemake parsed returns the config Snakemake built (values that YAML 1.1 and
    1.2 read alike)."""
    (tmp_path / "Snakefile").write_text(_CONFIG_SNAKEFILE)
    (tmp_path / "base.yaml").write_text(yaml.safe_dump(_BASE))
    (tmp_path / "extra.yaml").write_text(yaml.safe_dump(_EXTRA))
    result = snakemake(
        tmp_path, "--dry-run", "--configfile", "extra.yaml", "--config", *_OVERRIDES, cores=1
    )
    assert result.returncode == 0, result.stderr[-3000:]
    seen = json.loads((tmp_path / "merged.json").read_text())
    # a value is an int, a float, a bool, else YAML with every scalar a string (BaseLoader)
    assert seen["overrides"]["count"] == 3
    assert seen["overrides"]["fit"] == {"bootstrap": {"seed": "7"}}
    assert seen["config"]["fit"]["bootstrap"] == {"samples": 10, "seed": "7"}  # merged by key
    merged, _ = read_config(tmp_path / "base.yaml", seen["configfiles"], seen["overrides"])
    assert merged == seen["config"]
