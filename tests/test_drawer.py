"""tvcaero.products.drawer: the figure pool, workers forked by a ``forkserver`` that has imported
the figures module.

The device's premises, each in a new interpreter: importing the figures leaves lmfit out (so
the workers' imports do not repeat the fit's); the process that draws through the pool never
imports matplotlib, yet gets the bytes that one process drawing alone writes; the workers have
the figures module before their first task; and under a ``__main__`` that is a file (the
``snakemake`` console script), what that file imports is imported once, by the forkserver, not
again by every worker (Python does not pass the forkserver the path of ``__main__``)."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pandas as pd

from conftest import ROOT
from tvcaero.fit.view import FittedView
from tvcaero.products import figures
from tvcaero.products.names import FIGURE_FORMATS, FIGURES
from tvcaero.products.tables import CASE_COLUMNS

_DRAW_IN_POOL = """
import json, sys
from pathlib import Path
import pandas as pd
from tvcaero.products import drawer
from tvcaero.products.tables import CASE_COLUMNS
from tvcaero.fit.view import FittedView
fits = Path(sys.argv[1])
document = json.loads((fits / "coefficients.json").read_text())
cases = pd.read_csv(fits / "cases.csv").rename(columns={v: k for k, v in CASE_COLUMNS.items()})
drawer.start_pool(2)
with drawer.figure_pool(2) as pool:
    loaded = "'tvcaero.products.figures' in __import__('sys').modules"
    assert pool.submit(eval, loaded).result(), "a worker had to import the figures module"
    names = sys.argv[4:]
    drawer.draw(names, FittedView.of(document), cases, {}, None, sys.argv[2], sys.argv[3], pool)
drawer.stop_pool()
assert "matplotlib" not in sys.modules, "the pool's parent imported matplotlib"
"""


def _run(program: str, *args: str) -> str:
    command = [sys.executable, "-c", program, *args]
    return subprocess.run(command, check=True, capture_output=True, text=True).stdout


def test_the_figures_module_does_not_import_lmfit():
    program = (
        "import sys, tvcaero.products.figures; "
        "print('lmfit' in sys.modules, 'scipy' in sys.modules)"
    )
    assert _run(program).split() == ["False", "False"]


def test_pool_writes_the_bytes_of_one_process_and_keeps_matplotlib_out(tmp_path):
    style = str(figures.STYLE)
    names = [n for n in FIGURES if n not in ("convergence", "model_comparison_loo")]
    _run(_DRAW_IN_POOL, str(ROOT / "fits"), str(tmp_path / "pool"), style, *names)
    document = json.loads((ROOT / "fits" / "coefficients.json").read_text())
    cases = pd.read_csv(ROOT / "fits" / "cases.csv").rename(
        columns={v: k for k, v in CASE_COLUMNS.items()}
    )
    alone = figures.write_figures(FittedView.of(document), cases, {}, tmp_path / "alone", style)
    assert len(alone) == len(names) * len(FIGURE_FORMATS)
    for reference in alone:
        drawn = tmp_path / "pool" / reference.name
        assert drawn.read_bytes() == reference.read_bytes(), reference.name


_MAIN_FILE = """
import os
import imported_once  # appends the pid of each process that imports it


if __name__ == "__main__":
    from tvcaero.products import drawer

    drawer.start_pool(2)
    with drawer.figure_pool(2) as pool:
        pool.submit(os.getpid).result()
    drawer.stop_pool()
    print(os.getpid())
"""


def test_a_file_main_is_imported_by_the_forkserver_not_by_every_worker(tmp_path):
    """A script's imports (here a module that logs each process importing it) run in the
    script's process and once more, in the forkserver: each worker has them by its fork."""
    (tmp_path / "imported_once.py").write_text(
        "import os\nwith open(__file__ + '.pids', 'a') as f:\n    f.write(f'{os.getpid()}\\n')\n"
    )
    (tmp_path / "script.py").write_text(_MAIN_FILE)
    path = os.pathsep.join([str(tmp_path), os.environ.get("PYTHONPATH", "")])
    result = subprocess.run(
        [sys.executable, str(tmp_path / "script.py")],
        check=True,
        capture_output=True,
        text=True,
        env={**os.environ, "PYTHONPATH": path},  # where the forkserver finds the module too
    )
    pids = [int(p) for p in (tmp_path / "imported_once.py.pids").read_text().split()]
    assert len(pids) == 2 and pids[0] == int(result.stdout)  # the script's, the forkserver's
