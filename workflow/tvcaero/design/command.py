"""``tvcaero envelope`` and ``tvcaero suggest`` (their argparse namespaces), and the workflow's
steps (``python -m tvcaero.design.command envelope|suggest LOG …``)."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from tvcaero.design.envelope import Envelope, from_box, read_envelope, write_envelope
from tvcaero.design.settings import DesignConfig, read_design
from tvcaero.design.suggest import Cases
from tvcaero.errors import ConfigError
from tvcaero.files import write_atomic


def design_config(path: str) -> DesignConfig:
    """config ``design`` of the config file `path` ('' for the defaults), validated."""
    if not path:
        return read_design({})
    from tvcaero.settings.config import validate_config
    from tvcaero.settings.configfile import read_config

    merged, locator = read_config(path)
    validate_config(merged, locator.at)
    return read_design(merged, locator.at)


def read_cases(path: str | Path, loads: tuple[str, ...]) -> Cases:
    """The cases of a cases table (``fits/cases.csv``: alpha_deg, mach and a column per load);
    a ConfigError naming the file and line of a missing column or a bad number."""
    path = Path(path)
    with path.open(newline="") as f:
        rows = list(csv.DictReader(f))
    needed = ("alpha_deg", "mach", *loads)
    if not rows or any(c not in rows[0] for c in needed):
        raise ConfigError(f"{path}:1: a cases table needs the columns {', '.join(needed)}")
    table = np.empty((len(rows), len(needed)))
    for i, row in enumerate(rows):
        for j, column in enumerate(needed):
            try:
                table[i, j] = float(row[column])
            except ValueError:
                table[i, j] = math.nan
            if not math.isfinite(table[i, j]):
                raise ConfigError(f"{path}:{i + 2}: {column} is {row[column]!r}, not a number")
    values = tuple(table[:, 2 + k] for k in range(len(loads)))
    return Cases(table[:, 0], table[:, 1], tuple(loads), values)


def make_envelope(config: DesignConfig, coefficients: str, vehicle: str) -> Envelope:
    spec = config.envelope
    if spec.source == "box":
        return from_box(spec.alpha_deg, spec.mach, source=f"the box alpha {spec.alpha_deg} "
                        f"deg x Mach {spec.mach}")  # fmt: skip
    from tvcaero.design.flights import flight_envelope, montecarlo_envelope

    if spec.source == "montecarlo":
        return montecarlo_envelope(coefficients, vehicle, spec)
    return flight_envelope(coefficients, vehicle, spec)


def envelope_files(config: DesignConfig, coefficients, vehicle, cases, output) -> list[str]:
    """Write envelope.csv and envelope.png (over the cases of the table `cases`) into
    `output`; return their paths."""
    from tvcaero.design.figure import envelope_figure

    envelope = make_envelope(config, coefficients, vehicle)
    out = Path(output)
    write_envelope(envelope, out / "envelope.csv")
    envelope_figure(envelope, read_cases(cases, config.settings.loads), out / "envelope.png")
    return [str(out / "envelope.csv"), str(out / "envelope.png")]


def suggest_files(config: DesignConfig, n: int, envelope, cases, output):
    """Write suggested.csv, suggested.md and envelope.png (with the `n` suggestions) into
    `output`; return the report's text and the :class:`~tvcaero.design.suggest.Design`."""
    from tvcaero.design.figure import envelope_figure
    from tvcaero.design.report import suggested_csv, suggested_markdown
    from tvcaero.design.suggest import suggest

    if n < 1:
        raise ConfigError(f"--n {n}: the number of cases to suggest is at least 1")
    flown = read_envelope(envelope)
    run = read_cases(cases, config.settings.loads)
    design = suggest(run, flown, config.region, n, config.settings)
    out = Path(output)
    text = suggested_markdown(design, flown.source, len(run.mach))
    write_atomic(out / "suggested.csv", suggested_csv(design))
    write_atomic(out / "suggested.md", text)
    envelope_figure(flown, run, out / "envelope.png", design)
    return text, design


def openfoam_cases(config_path: str, design, output) -> list[str]:
    """With a ``cfd`` block in the config file `config_path`, write each suggested case's
    OpenFOAM dictionaries (:func:`tvcaero.cfd.case.case_files`, the run matrix's template,
    freestream and function objects at the suggested α and Mach) into
    ``output/<cfd.cases>/<case>/``, to read before running them; return the case folders (none
    without a cfd block). ``snakemake cfd`` solves them, into the matrix's ``<cfd.cases>/``,
    once they are listed in ``cfd.points`` (:func:`accept_lines`)."""
    if not config_path:
        return []
    from tvcaero.cfd.case import Setup, case_files, planned_case
    from tvcaero.settings.config import load_settings
    from tvcaero.settings.configfile import read_config

    merged, locator = read_config(config_path)
    settings = load_settings(merged, locator)
    if settings.cfd is None:
        return []
    setup = Setup.of(settings)
    folders = []
    for s in design.suggestions:
        case = planned_case(s.alpha_deg, s.mach, setup, Path(output) / setup.cfd.cases)
        for path, text in case_files(case, setup).items():
            write_atomic(Path(case.folder) / path, text)
        folders.append(case.folder)
    return folders


def envelope_command(args) -> list[str]:
    """``tvcaero envelope``."""
    config = design_config(args.config)
    return envelope_files(config, args.coefficients, args.vehicle, args.cases, args.output)


def suggest_command(args) -> str:
    """``tvcaero suggest --n K``."""
    config = design_config(args.config)
    text, design = suggest_files(config, args.n, args.envelope, args.cases, args.output)
    folders = openfoam_cases(args.config, design, args.output)
    if folders:
        text += "OpenFOAM cases written: " + ", ".join(folders) + "\n"
        text += "To run them with `snakemake cfd`, add to the config's cfd block:\n"
        text += "".join(f"{line}\n" for line in accept_lines(design))
    return text


def accept_lines(design) -> list[str]:
    """The config lines that make the suggestions cases of the run matrix (``cfd.points``;
    under an existing ``points:`` only its items)."""
    return ["  points:"] + [
        f"    - {{alpha_deg: {s.alpha_deg:g}, mach: {s.mach:g}}}" for s in design.suggestions
    ]


def main(argv: list[str] | None = None) -> None:
    """The workflow's steps: ``python -m tvcaero.design.command envelope LOG SETTINGS
    COEFFICIENTS VEHICLE CASES OUTPUT`` and ``… suggest LOG SETTINGS N ENVELOPE CASES OUTPUT``
    (SETTINGS: the config's ``design`` and ``fit`` sections, and with the Monte Carlo's
    envelope its ``montecarlo`` section, as JSON, validated)."""
    import json
    import sys

    from tvcaero.logs import run_logged

    args = list(sys.argv[1:] if argv is None else argv)
    if len(args) != 7 or args[0] not in ("envelope", "suggest"):
        raise SystemExit(
            "usage: python -m tvcaero.design.command envelope LOG SETTINGS COEFFICIENTS "
            "VEHICLE CASES OUTPUT | suggest LOG SETTINGS N ENVELOPE CASES OUTPUT"
        )
    command, log, settings, *rest = args

    def step():
        config = read_design(json.loads(settings), lambda key: f"config {key}")
        if command == "envelope":
            envelope_files(config, *rest)
        else:
            suggest_files(config, int(rest[0]), *rest[1:])

    run_logged(log, step)


if __name__ == "__main__":
    main()
