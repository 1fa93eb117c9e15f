"""tvcaero.products.drawer: the figures drawn by a process forked before matplotlib is imported.

The device's premises, each in a new interpreter: importing the figures leaves lmfit out (so
the drawer's imports do not repeat the fit's), and the process that forks the drawer never
imports matplotlib, yet gets the bytes that one process drawing alone writes."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pandas as pd

from conftest import ROOT
from tvcaero.fit.view import FittedView
from tvcaero.products import figures
from tvcaero.products.names import FIGURE_FORMATS
from tvcaero.products.tables import CASE_COLUMNS

_DRAW_FORKED = """
import json, sys
from pathlib import Path
import pandas as pd
from tvcaero.products.drawer import figure_drawer
from tvcaero.products.tables import CASE_COLUMNS
from tvcaero.fit.view import FittedView
fits = Path(sys.argv[1])
document = json.loads((fits / "coefficients.json").read_text())
cases = pd.read_csv(fits / "cases.csv").rename(columns={v: k for k, v in CASE_COLUMNS.items()})
with figure_drawer(2) as drawer:
    assert drawer.pool is not None
    written = drawer.draw(FittedView.of(document), cases, {}, sys.argv[2], sys.argv[3])
assert "matplotlib" not in sys.modules, "the drawer's parent imported matplotlib"
print("\\n".join(str(path) for path in written))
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


def test_forked_drawer_writes_the_bytes_of_one_process_and_keeps_matplotlib_out(tmp_path):
    style = str(figures.STYLE)
    forked = _run(_DRAW_FORKED, str(ROOT / "fits"), str(tmp_path / "forked"), style).split()
    document = json.loads((ROOT / "fits" / "coefficients.json").read_text())
    cases = pd.read_csv(ROOT / "fits" / "cases.csv").rename(
        columns={v: k for k, v in CASE_COLUMNS.items()}
    )
    alone = figures.write_figures(FittedView.of(document), cases, {}, tmp_path / "alone", style)
    assert [Path(p).name for p in forked] == [p.name for p in alone]
    assert len(alone) == 4 * len(FIGURE_FORMATS)
    for drawn, reference in zip(forked, alone, strict=True):
        assert Path(drawn).read_bytes() == reference.read_bytes(), reference.name
