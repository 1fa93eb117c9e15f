"""Every code block of the documentation site (docs/*.md) and of the README runs: a page's
``python`` blocks in one namespace and its ``sh`` (or ``bash``) blocks with bash, in the page's
order, in a scratch copy of the repository, so an example that breaks fails here. ``yaml``
blocks are config snippets, checked against the config schema; ``csv`` blocks are case lists,
checked for the manifest's columns; ``text`` (``console``, ``output``) blocks are output,
diagrams or other programs' input, shown as they are. A block of any other language (or none)
fails.

Two kinds of line are not run: ``pip install`` (the test environment already has every extra;
the extras a line names must exist in pyproject.toml), and the README's two commands in Getting
started (``.ci/run`` runs them verbatim in a fresh clone; here the block must equal the
README's, so the two cannot drift apart)."""

from __future__ import annotations

import csv
import io
import os
import re
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest
import yaml

from conftest import ROOT, copy_workflow

DOCS = ROOT / "docs"
PAGES = sorted(p.name for p in DOCS.glob("*.md"))
#: The pages whose blocks run: the site's and the README (given relative to docs/).
RUN_PAGES = [*PAGES, "../README.md"]
SHELL = {"sh", "bash"}  # run with bash
SHOWN = {"text", "console", "output"}  # shown as they are: logs, diagrams, other input
LANGUAGES = {"python", "yaml", "csv"} | SHELL | SHOWN
FENCE = re.compile(
    r"^(?P<indent> *)```(?P<language>[^\n`]*)\n(?P<body>.*?)^(?P=indent)```[ \t]*$",
    flags=re.M | re.S,
)
#: The repository's files the examples use, beyond what a workflow run needs (the site's
#: build renders the speed tables from bench/results).
EXTRA_FILES = (
    "fits", "examples", "docs", "mkdocs.yml", "pyproject.toml", "README.md", "bench/results"
)  # fmt: skip


def blocks(text: str) -> list[tuple[str, str, int]]:
    """(language, body, line number) of every fenced block of a Markdown page, bodies
    dedented by their fence's indent (blocks inside list items)."""
    found = []
    for match in FENCE.finditer(text):
        indent = len(match.group("indent"))
        body = "".join(line[indent:] for line in match.group("body").splitlines(keepends=True))
        line = text.count("\n", 0, match.start()) + 1
        found.append((match.group("language").strip(), body, line))
    return found


def _readme_commands() -> str:
    """The README's block of the two commands."""
    readme = (ROOT / "README.md").read_text()
    return next(b for lang, b, _ in blocks(readme) if "pip install -e . && snakemake" in b)


def _extras() -> set[str]:
    return set(
        tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"]
    )


def _script(body: str) -> str:
    """The lines of an sh block to run: `pip install` lines are checked, not run."""
    lines = []
    for line in body.replace("\\\n", " ").splitlines():
        command = line.split("#", 1)[0].strip()
        if command.startswith("pip install"):
            named = re.findall(r"\.\[([a-z0-9_,-]+)\]", command)
            for extra in ",".join(named).split(","):
                assert not extra or extra in _extras(), f"{command}: no extra {extra!r}"
            continue
        lines.append(line)
    return "\n".join(lines)


@pytest.fixture(scope="module")
def scratch(tmp_path_factory) -> Path:
    directory = copy_workflow(tmp_path_factory.mktemp("docs"))
    for name in EXTRA_FILES:
        source = ROOT / name
        if source.is_dir():
            shutil.copytree(source, directory / name)
        else:
            shutil.copy2(source, directory / name)
    return directory


def test_every_page_is_in_the_site_navigation():
    nav = (ROOT / "mkdocs.yml").read_text()
    # pages other branches add are linked from the navigation as they arrive
    for page in PAGES:
        assert f": {page}\n" in nav, page


@pytest.mark.parametrize("page", RUN_PAGES)
def test_code_blocks_have_a_known_language(page):
    found = blocks((DOCS / page).read_text())
    for language, _, line in found:
        assert language in LANGUAGES, f"docs/{page}:{line}: block of language {language!r}"


def test_the_getting_started_commands_are_the_readmes():
    first = next(b for b in blocks((DOCS / "getting-started.md").read_text()) if b[0] == "sh")
    assert first[1] == _readme_commands()


@pytest.mark.parametrize("page", RUN_PAGES)
def test_code_blocks_run(page, scratch, monkeypatch):
    monkeypatch.chdir(scratch)
    namespace: dict = {"__name__": f"docs.{page}"}
    environment = {**os.environ, "PATH": f"{Path(sys.executable).parent}:{os.environ['PATH']}"}
    readme = _readme_commands()
    shipped = yaml.safe_load((ROOT / "config.yaml").read_text())
    for language, body, line in blocks((DOCS / page).read_text()):
        where = f"docs/{page}:{line}"
        if language == "python":
            exec(compile(body, where, "exec"), namespace)
        elif language in SHELL and body != readme:
            result = subprocess.run(
                ["bash", "-euo", "pipefail", "-c", _script(body)],
                cwd=scratch,
                env=environment,
                capture_output=True,
                text=True,
                check=False,
            )
            assert result.returncode == 0, (
                f"{where}:\n{result.stdout[-2000:]}{result.stderr[-4000:]}"
            )
        elif language == "yaml":
            from tvcaero.settings.config import validate_config

            validate_config({**shipped, **yaml.safe_load(body)})
        elif language == "csv":
            header = next(csv.reader(io.StringIO(body)))
            assert header[:3] == ["file", "alpha_deg", "mach"], where
            assert set(header) <= {"file", "alpha_deg", "mach", "pressure_pa", "temperature_k"}
