"""The figures' drawing time with TrueType (Type 42) fonts in the PDFs against matplotlib's
default Type 3, and against Type 42 with the fonts' layout tables kept (without
:mod:`tvcaero.workarounds.pdffonts`), side by side in one run: interleaved, the fastest of five of
each, each run in a new process (matplotlib 3.11 cannot switch font types within one process: its
glyph subsets are shared) and timed inside it, imports excluded.

Run from the repository root: ``python -m bench.bench_figures``; the result is written to
``bench/results/bench_figures.json`` (the table of the site's workflow page).
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
from pathlib import Path

from bench.results import Recorder
from tvcaero.products import figures

ROOT = Path(__file__).resolve().parent.parent
_DRAW = """
import contextlib, json, sys, time
from pathlib import Path
import pandas as pd
from tvcaero.products import figures
if sys.argv[4] == "keep":  # the layout tables kept: what matplotlib embeds by itself
    figures.layout_tables_dropped = contextlib.nullcontext
from tvcaero.products.tables import CASE_COLUMNS
from tvcaero.fit.view import FittedView
fits = Path(sys.argv[1])
document = json.loads((fits / "coefficients.json").read_text())
cases = pd.read_csv(fits / "cases.csv").rename(columns={v: k for k, v in CASE_COLUMNS.items()})
start = time.perf_counter()
figures.write_figures(FittedView.of(document), cases, {}, sys.argv[2], sys.argv[3])
print(time.perf_counter() - start)
"""


def _draw(style: Path, out: Path, layout_tables: str = "drop") -> float:
    """Seconds to draw and write every figure once with `style`, in a new process, the PDFs'
    font layout tables dropped (tvcaero.workarounds.pdffonts) or kept (`layout_tables` "keep")."""
    command = [sys.executable, "-c", _DRAW, str(ROOT / "fits"), str(out), str(style), layout_tables]
    return float(subprocess.run(command, check=True, capture_output=True, text=True).stdout)


def main() -> None:
    recorder = Recorder(
        "bench_figures",
        [],
        ("matplotlib", "fonttools"),
        "wall clock inside each drawing process, fastest of 5 interleaved runs",
    )
    variants = {  # name: (PDF font type, the fonts' layout tables)
        "Type  3": (3, "drop"),  # matplotlib's default
        "Type 42": (42, "drop"),  # the pipeline's style
        "Type 42, layout tables kept": (42, "keep"),  # without tvcaero.workarounds.pdffonts
    }
    with tempfile.TemporaryDirectory() as scratch:
        styles = {}
        for fonttype in (42, 3):
            styles[fonttype] = Path(scratch) / f"type{fonttype}.mplstyle"
            styles[fonttype].write_text(
                figures.STYLE.read_text().replace("pdf.fonttype: 42", f"pdf.fonttype: {fonttype}")
            )
        times: dict[str, list[float]] = {name: [] for name in variants}
        outputs = {name: Path(scratch) / str(index) for index, name in enumerate(variants)}
        for _ in range(5):
            for name, (fonttype, tables) in variants.items():
                times[name].append(_draw(styles[fonttype], outputs[name], tables))
        size = {n: sum(p.stat().st_size for p in outputs[n].glob("*.pdf")) for n in variants}
    fast = {name: min(v) for name, v in times.items()}
    print("figures (as PNG and PDF, one process; fastest of 5 interleaved runs):")
    for name in variants:
        print(f"  PDF fonts {name}: {fast[name]:.3f} s, PDFs {size[name] / 1e3:.0f} kB")
    print(f"  ratio Type 42 / Type 3: {fast['Type 42'] / fast['Type  3']:.2f}")
    recorder.table(
        "speed",
        ["PDF fonts", "Drawing every figure (PNG and PDF)", "Ratio to Type 42", "PDFs"],
        [
            [
                " ".join(name.split()),
                f"{fast[name]:.2f} s",
                f"{fast[name] / fast['Type 42']:.2f}",
                f"{size[name] / 1e3:.0f} kB",
            ]
            for name in variants
        ],
    )
    recorder.values.update(seconds=fast, pdf_bytes=size)
    recorder.write()


if __name__ == "__main__":
    main()
