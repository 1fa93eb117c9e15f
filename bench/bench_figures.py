"""The figures' drawing time with TrueType (Type 42) fonts in the PDFs against matplotlib's
default Type 3, side by side in one run: interleaved, the fastest of five of each, each run in
a new process (matplotlib 3.11 cannot switch font types within one process: its glyph subsets
are shared) and timed inside it, imports excluded.

Run from the repository root: ``python -m bench.bench_figures``.
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
from pathlib import Path

from tvcaero import figures

ROOT = Path(__file__).resolve().parent.parent
_DRAW = """
import json, sys, time
from pathlib import Path
import pandas as pd
from tvcaero import figures
from tvcaero.tables import CASE_COLUMNS
fits = Path(sys.argv[1])
document = json.loads((fits / "coefficients.json").read_text())
cases = pd.read_csv(fits / "cases.csv").rename(columns={v: k for k, v in CASE_COLUMNS.items()})
start = time.perf_counter()
figures.write_figures(document, cases, {}, sys.argv[2], sys.argv[3])
print(time.perf_counter() - start)
"""


def _draw(style: Path, out: Path) -> float:
    """Seconds to draw and write every figure once with `style`, in a new process."""
    command = [sys.executable, "-c", _DRAW, str(ROOT / "fits"), str(out), str(style)]
    return float(subprocess.run(command, check=True, capture_output=True, text=True).stdout)


def main() -> None:
    with tempfile.TemporaryDirectory() as scratch:
        styles = {}
        for fonttype in (42, 3):  # 42: the pipeline's style; 3: matplotlib's default
            styles[fonttype] = Path(scratch) / f"type{fonttype}.mplstyle"
            styles[fonttype].write_text(
                figures.STYLE.read_text().replace("pdf.fonttype: 42", f"pdf.fonttype: {fonttype}")
            )
        times: dict[int, list[float]] = {42: [], 3: []}
        for _ in range(5):
            for fonttype, style in styles.items():
                times[fonttype].append(_draw(style, Path(scratch) / str(fonttype)))
        size = {
            t: sum(p.stat().st_size for p in (Path(scratch) / str(t)).glob("*.pdf")) for t in styles
        }
    fast = {t: min(v) for t, v in times.items()}
    print("figures (5 figures as PNG and PDF, one process; fastest of 5 interleaved runs):")
    for t in (3, 42):
        print(f"  PDF fonts Type {t:>2}: {fast[t]:.3f} s, PDFs {size[t] / 1e3:.0f} kB")
    print(f"  ratio Type 42 / Type 3: {fast[42] / fast[3]:.2f}")


if __name__ == "__main__":
    main()
