"""The benchmarks' results as committed files, the one source of the documentation's speed tables.

Each benchmark that the site quotes ends by writing ``bench/results/<name>.json``: its tables
(columns and rows, the cells as the pages show them), the raw values they were formatted from
(SI units: seconds, bytes), and what the numbers depend on: the machine, the Python and library
versions, the commit measured, the command, the date, and the load average at the start and the
end of the run and the process's niceness (this project's machine is shared, so a result
measured under load says so). The
site's hook ``docs/hooks/bench_tables.py`` renders a page's ``<!-- bench: <name> <table> -->``
marker from that file when the site is built; rerunning the benchmark and committing its file
updates the pages.
"""

from __future__ import annotations

import datetime
import importlib.metadata
import json
import os
import platform
import subprocess
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
RESULTS = ROOT / "bench" / "results"


def _processor() -> str:
    """The CPU's model name (Linux's /proc/cpuinfo), else what `platform` knows."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _commit() -> str:
    """The commit measured, marked when the working tree's code or benchmarks had changes."""
    git = ["git", "-C", str(ROOT)]
    head = subprocess.run([*git, "rev-parse", "HEAD"], capture_output=True, text=True)
    paths = ["workflow", "bench", ":(exclude)bench/results"]  # the code, not earlier results
    status = subprocess.run(
        [*git, "status", "--porcelain", "--", *paths], capture_output=True, text=True
    )
    if head.returncode != 0:
        return "unknown"
    return head.stdout.strip() + (" with uncommitted changes" if status.stdout.strip() else "")


class Recorder:
    """Collects one benchmark's tables and writes them, with the run's environment, when it ends.

    Created at the start of the run (it notes the load average then) with the benchmark's module
    name and arguments; `libraries` are the distributions whose versions the numbers depend on,
    `clock` says what was timed and how (wall or CPU time, best of how many runs).
    """

    def __init__(self, name: str, argv: list[str], libraries: tuple[str, ...], clock: str) -> None:
        self.name = name
        self.command = " ".join(["python -m", f"bench.{name}", *argv])
        self.libraries = libraries
        self.clock = clock
        self.load_at_start = os.getloadavg()[0]
        self.commit = _commit()
        self.tables: dict[str, dict[str, Any]] = {}
        self.values: dict[str, Any] = {}

    def table(self, key: str, columns: list[str], rows: list[list[str]]) -> None:
        """One table of the result: its column headers and its rows of formatted cells."""
        assert all(len(row) == len(columns) for row in rows), key
        self.tables[key] = {"columns": columns, "rows": rows}

    def write(self, directory: Path = RESULTS, load_end: float | None = None) -> Path:
        """Write ``<directory>/<name>.json`` and return its path (`load_end`: the load at the
        end of what was measured, when that is not now)."""
        result = {
            "benchmark": self.name,
            "command": self.command,
            "measured": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC"),
            "commit": self.commit,
            "machine": {
                "processor": _processor(),
                "cores": os.cpu_count(),
                "system": f"{platform.system()} {platform.release()}",
                "load_average_1min": {
                    "start": round(self.load_at_start, 2),
                    "end": round(os.getloadavg()[0] if load_end is None else load_end, 2),
                },
                "niceness": os.nice(0),
            },
            "clock": self.clock,
            "versions": {
                "Python": platform.python_version(),
                **{name: importlib.metadata.version(name) for name in self.libraries},
            },
            "tables": self.tables,
            "values": self.values,
        }
        directory.mkdir(parents=True, exist_ok=True)
        path = directory / f"{self.name}.json"
        path.write_text(json.dumps(result, indent=2, ensure_ascii=False) + "\n")
        print(f"results written to {path.relative_to(ROOT) if path.is_relative_to(ROOT) else path}")
        return path
