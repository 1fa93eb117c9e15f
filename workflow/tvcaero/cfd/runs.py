"""The matrix's runs at a glance (``runs.csv``, ``runs.md`` beside the manifest): each case's
cells, iterations, whether the residual target was reached, and the CPU and wall seconds the
solver reported (OpenFOAM's ExecutionTime and ClockTime), from the case folders'
``solver.json``; totals last."""

from __future__ import annotations

import json
from pathlib import Path

from tvcaero.files import write_atomic


def write_runs(records: list[Path], csv_path: Path, md_path: Path) -> None:
    runs = [json.loads(p.read_text()) for p in records]
    runs.sort(key=lambda r: (r["mach"], r["alpha_deg"]))
    lines = [
        "case,alpha_deg,mach,cells,iterations,residual_target_reached,cpu_seconds,wall_seconds"
    ]
    table = [
        "| case | α [deg] | Mach | cells | iterations | residual target | CPU [s] | wall [s] |",
        "| --- | ---: | ---: | ---: | ---: | --- | ---: | ---: |",
    ]
    for r in runs:
        reached = "reached" if r["residual_target_reached"] else "not reached"
        lines.append(
            f"{r['case']},{r['alpha_deg']:g},{r['mach']:g},{r['cells']},{r['iterations']},"
            f"{str(r['residual_target_reached']).lower()},{r['cpu_seconds']:g},{r['wall_seconds']:g}"
        )
        table.append(
            f"| {r['case']} | {r['alpha_deg']:g} | {r['mach']:g} | {r['cells']} | "
            f"{r['iterations']} | {reached} | {r['cpu_seconds']:.0f} | {r['wall_seconds']:.0f} |"
        )
    cpu = sum(r["cpu_seconds"] for r in runs)
    wall = sum(r["wall_seconds"] for r in runs)
    table.append(
        f"| **{len(runs)} cases** | | | | {sum(r['iterations'] for r in runs)} | | "
        f"**{cpu:.0f}** | **{wall:.0f}** |"
    )
    write_atomic(csv_path, "\n".join(lines) + "\n")
    write_atomic(md_path, "\n".join(table) + "\n")
