"""What ``tvcaero suggest`` writes: the suggested cases as rows of a cases table
(``suggested.csv``: case, alpha_deg, mach and the reasons) and a Markdown report
(``suggested.md``) that says why each case and whether to stop."""

from __future__ import annotations

import csv
import io

from tvcaero.design.suggest import Design

_COLUMNS = (
    "case", "alpha_deg", "mach", "error_removed_percent", "flight_fraction_near",
    "discriminates",
)  # fmt: skip


def case_name(alpha_deg: float, mach: float) -> str:
    """The case's name, as the run matrix names its folders (``alpha5_mach0.7``)."""
    return f"alpha{alpha_deg:g}_mach{mach:g}"


def suggested_csv(design: Design) -> str:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(_COLUMNS)
    for s in design.suggestions:
        which = "; ".join(f"{load}: {key} ({d:.3g} %)" for load, key, d in s.discriminates)
        writer.writerow([case_name(s.alpha_deg, s.mach), f"{s.alpha_deg:g}", f"{s.mach:g}",
                         f"{s.error_removed_percent:.4g}", f"{s.flight_fraction_near:.4g}",
                         which])  # fmt: skip
    return buffer.getvalue()


def suggested_markdown(design: Design, envelope_source: str, n_cases: int) -> str:
    """The report: the stopping rule's verdict, the candidates, each case and its reasons."""
    lines = [
        "# The next CFD cases",
        "",
        f"Envelope: {envelope_source}; {n_cases} cases run.",
        "",
        "| load | highest-weight candidate (AICc) | rival | 95 % half-width now [%] "
        "| after these cases [%] |",
        "|---|---|---|---:|---:|",
    ]
    for row in zip(design.loads, design.selected, design.rivals, design.half_width_percent,
                   design.half_width_after_percent, strict=True):  # fmt: skip
        load, selected, rival, now, after = row
        lines.append(f"| {load} | {selected} | {rival or '-'} | {now:.3g} | {after:.3g} |")
    target = design.target_half_width_percent
    verdict = (
        f"**Stop**: every load's envelope half-width is below the target {target:g} %."
        if design.stop
        else f"**Continue**: the target half-width is {target:g} % "
        "(design.target_half_width_percent)."
    )
    lines += ["", verdict, "", "| # | case | alpha [deg] | Mach | error removed [%] | "
              "flight near it [%] | discriminates (distance from the average) |",
              "|---:|---|---:|---:|---:|---:|---|"]  # fmt: skip
    for i, s in enumerate(design.suggestions, 1):
        which = "; ".join(f"{load}: {key} ({d:.3g} %)" for load, key, d in s.discriminates)
        lines.append(
            f"| {i} | {case_name(s.alpha_deg, s.mach)} | {s.alpha_deg:g} | {s.mach:g} | "
            f"{s.error_removed_percent:.3g} | {100 * s.flight_fraction_near:.3g} | {which} |"
        )
    lines += [
        "",
        "Error removed: the share of the envelope-weighted expected squared error of the "
        "published fits (variance and model-form bias) the case removes; flight near it: the "
        "envelope's weight within ±1 deg and ±0.05 Mach; discriminates: the candidate model "
        "whose prediction there is farthest from the models' average, in % of the load's "
        "envelope RMS (docs/design.md).",
        "",
    ]
    if design.fit_weighting == "envelope":
        lines += [
            "These cases and half-widths are for the envelope-weighted fit "
            "(design.fit_weighting: envelope), not the unweighted fits the pipeline publishes "
            '(docs/design.md, "The fit the design is for").',
            "",
        ]
    return "\n".join(lines)
