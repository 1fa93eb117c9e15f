"""Read SU2's history file (``history.csv``, v7/v8, ``TABULAR_FORMAT= CSV``) with its ``.cfg``.

Layout (shared/cfd-samples/FORMATS.md, section I): one header line of double-quoted names,
padded with spaces outside the quotes; then one row a iteration, comma-separated numbers padded
with spaces; CRLF or LF. Which columns appear depends on ``HISTORY_OUTPUT``; ``AERO_COEFF`` gives
``CD CL CSF CMx CMy CMz CFx CFy CFz``. Without ``ITER`` there is no iteration column (the row
number is the iteration). Columns are addressed by name, never by position.

What the columns mean (su2code/SU2 ``SU2_CFD/include/solvers/CFVMFlowSolverBase.inl``,
``Pressure_Forces``): ``CFx, CFy, CFz`` are the force in the mesh's axes and ``CMx, CMy, CMz``
the moment (r − REF_ORIGIN_MOMENT) × F in the mesh's axes, divided by q∞·REF_AREA (moments also
by REF_LENGTH), q∞ = ½·ρ∞·|V∞|². The wind-axis ``CD``, ``CL`` are projections at the cfg's AOA α
(sideslip β = 0): in 2-D ``CD = CFx cos α + CFy sin α``, ``CL = −CFx sin α + CFy cos α`` (lift
along +y); in 3-D ``CD = CFx cos α + CFz sin α``, ``CL = −CFx sin α + CFz cos α`` (lift along
+z). Positive α turns the flow from +x toward the lift axis: SU2's axes are tvcaero's frame with
freestream +x and lift +y (2-D) or +z (3-D), which ``exports.frame`` must be for an SU2 case.

The coefficients are turned back into loads [N, N·m] with q∞ = ½·γ·p∞·M∞² (equal to ½·ρ∞·V∞²
for a perfect gas), ``REF_AREA``, ``REF_LENGTH`` and the moment origin of the cfg; the cfg's
``AOA``, ``MACH_NUMBER``, ``FREESTREAM_PRESSURE``, ``FREESTREAM_TEMPERATURE`` and ``GAMMA_VALUE``
are stated to the reduction, which refuses a case whose manifest state disagrees. So the
coefficients that come out are SU2's, re-referenced to the config's S_ref, d and moment centre.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from tvcaero.cases.readers.record import History, Readings, Stated
from tvcaero.cases.readers.su2_config import Su2Config, looks_like_config, parse_config
from tvcaero.errors import SU2ParseError
from tvcaero.settings.config import ReportDefinition

if TYPE_CHECKING:
    from tvcaero.settings.config import Frame, ReductionSettings

log = logging.getLogger(__name__)

#: Iteration columns of ``HISTORY_OUTPUT= ITER``, outermost first.
ITERATION_COLUMNS = ("Time_Iter", "Outer_Iter", "Inner_Iter")
#: The cfg options stated to the reduction: FlightState field -> option.
STATED_OPTIONS = {
    "alpha_deg": "AOA",
    "mach": "MACH_NUMBER",
    "pressure": "FREESTREAM_PRESSURE",
    "temperature": "FREESTREAM_TEMPERATURE",
    "gamma": "GAMMA_VALUE",
}


@dataclass(frozen=True)
class Su2History:
    """The rows of one history file: its columns by name and the iteration of each row."""

    path: str
    columns: tuple[str, ...]
    values: np.ndarray  # shape (rows, columns)
    index: np.ndarray
    index_name: str | None  # None: no iteration column, the row number (from 0) is used

    def column(self, name: str) -> np.ndarray:
        return self.values[:, self.columns.index(name)]


def is_history(text: str) -> bool:
    """Whether the first line of `text` is a header of quoted names separated by commas."""
    first = text.removeprefix("\ufeff").split("\n", 1)[0].strip()
    fields = first.split(",")
    return len(fields) >= 2 and all(_quoted_name(f) for f in fields)


def _quoted_name(field: str) -> str | None:
    field = field.strip()
    if len(field) > 2 and field[0] == field[-1] == '"' and '"' not in field[1:-1]:
        return field[1:-1]
    return None


def parse_history(text: str, path: str = "<history>") -> Su2History:
    """The history in `text`; `path` names it in errors (:class:`SU2ParseError`)."""
    body = text.removeprefix("\ufeff")
    if "\r" in body:
        body = body.replace("\r\n", "\n").replace("\r", "\n")
    header, _, rows = body.partition("\n")
    names = [_quoted_name(f) for f in header.strip().split(",")]
    if len(names) < 2 or not all(names):
        raise SU2ParseError(
            "the first line is not an SU2 history header (double-quoted column names separated "
            'by commas, "Inner_Iter", "CD", ...); write the history with TABULAR_FORMAT= CSV',
            path,
            1,
        )
    repeated = sorted({n for n in names if names.count(n) > 1})
    if repeated:
        raise SU2ParseError(f"columns {repeated} are named twice", path, 1)
    lines = rows.split("\n")
    if lines[-1] == "":
        lines.pop()  # the final newline ends the last row
    if not lines:
        raise SU2ParseError(
            "the history has only its header, no rows: SU2 stopped before its first iteration "
            "was written; run it, then list the history",
            path,
            2,
        )
    table = _rows(lines, len(names), path)
    columns = tuple(names)  # type: ignore[arg-type]
    index, index_name = _iterations(table, columns, path)
    return Su2History(path, columns, table, index, index_name)


def _rows(lines: list[str], width: int, path: str) -> np.ndarray:
    """The rows as numbers, shape (rows, `width`). Every row of the right width converts at
    once; otherwise (or if a value is not a finite number) each row is checked to name the
    first bad line."""
    if all(line.count(",") == width - 1 for line in lines):
        try:
            table = np.array(",".join(lines).split(","), dtype=float).reshape(-1, width)
        except ValueError:
            table = None
        if table is not None and np.isfinite(table).all():
            return table
    for number, line in enumerate(lines, start=2):
        fields = line.split(",")
        if len(fields) != width:
            raise SU2ParseError(
                f"the row has {len(fields)} values, the header names {width} columns: the row "
                "is cut (SU2 stopped while writing it) or the file was altered; remove the row or "
                "write the history again",
                path,
                number,
            )
        for field in fields:
            try:
                value = float(field)
            except ValueError:
                raise SU2ParseError(
                    f"{field.strip()!r} is not a number (the row is {line.strip()[:60]!r})",
                    path,
                    number,
                ) from None
            if not math.isfinite(value):
                raise SU2ParseError(
                    f"non-finite value {field.strip()!r}: the solution diverged", path, number
                )
    raise AssertionError("unreachable: a bad row was not found")  # pragma: no cover


def _iterations(table: np.ndarray, columns: tuple[str, ...], path: str):
    """The iteration of each row: the outermost iteration column that changes (an unsteady
    run's Time_Iter, a steady run's Inner_Iter), or the row number where there is none. It
    must increase from row to row: a history holds one run."""
    present = [c for c in ITERATION_COLUMNS if c in columns]
    if not present:
        return np.arange(len(table), dtype=float), None
    changing = [c for c in present if np.ptp(table[:, columns.index(c)]) > 0]
    name = (changing or present)[-1 if not changing else 0]
    index = table[:, columns.index(name)]
    back = np.flatnonzero(np.diff(index) <= 0)
    if back.size:
        row = int(back[0]) + 1
        raise SU2ParseError(
            f"{name} {index[row]:g} does not follow {index[row - 1]:g} of the row before: the "
            "file holds more than one run (a restart appended to it?); keep the rows of the run "
            "the case is, or list its own history",
            path,
            row + 2,
        )
    return index, name


# --- the reader of the case record (tvcaero.cases.readers) --------------------------------------

NAME = "SU2 histories"
LOOKS_FOR = "no SU2 history header (quoted names separated by commas) nor SU2 config (NAME= value)"


def recognises(text: str) -> bool:
    """A history (by its header) or a cfg (every line ``NAME= value`` or a ``%`` comment)."""
    return is_history(text) or looks_like_config(text)


def read(files: Sequence[tuple[str, str]], settings: ReductionSettings, case: str) -> Readings:
    """The force and moment histories [N, N·m] of a case's SU2 history, from the coefficients
    and the reference values of its cfg, and the flight state the cfg states."""
    if not files:
        return Readings()
    histories = [(p, t) for p, t in files if is_history(t)]
    configs = [(p, t) for p, t in files if not is_history(t)]
    if len(histories) != 1 or len(configs) != 1:
        listed = ", ".join(p for p, _ in files)
        raise SU2ParseError(
            f"case {case}: an SU2 case is one history and one cfg, found {len(histories)} "
            f"histories and {len(configs)} cfgs ({listed}); name the history itself in the "
            "manifest (its cfg is found beside it, or set exports.su2.config)"
        )
    history = parse_history(histories[0][1], histories[0][0])
    cfg = parse_config(configs[0][1], configs[0][0])
    log.info(
        "%s: SU2 history %s (%d rows), config %s", case, history.path, len(history.index), cfg.path
    )
    return Readings(histories=_histories(history, cfg, settings.frame), stated=_stated(cfg))


def _stated(cfg: Su2Config) -> tuple[Stated, ...]:
    stated = []
    for field, option in STATED_OPTIONS.items():
        value, line = cfg.number(option)
        stated.append(Stated(field, value, option, cfg.path, line))
    return tuple(stated)


def _histories(history: Su2History, cfg: Su2Config, frame: Frame) -> tuple[History, ...]:
    """The histories the reduction needs: the forces along SU2's x and lift axes (body-axis
    columns if the file has them, else CD and CL along SU2's wind axes at the cfg's AOA) and
    the moment about the pitch axis, each in N or N·m."""
    lift_axis = _lift_axis(frame, cfg.path)
    _refuse_unsupported(cfg)
    alpha = math.radians(cfg.number("AOA")[0])
    area, length = cfg.number("REF_AREA")[0], cfg.number("REF_LENGTH")[0]
    if area <= 0 or length <= 0:
        name = "REF_AREA" if area <= 0 else "REF_LENGTH"
        raise SU2ParseError(
            f"{name}= {cfg.number(name)[0]:g}: SU2 then uses an area or length computed from the "
            "mesh, which no output file states; set the reference value in the cfg and run again",
            cfg.path,
            cfg.options[name].line,
        )
    origin = tuple(cfg.number(f"REF_ORIGIN_MOMENT_{c}")[0] for c in "XYZ")
    force = _dynamic_pressure(cfg) * area  # q∞·S_ref [N]: the force of coefficient 1
    e_x, e_lift = np.eye(3)[0], np.eye(3)[lift_axis]
    pitch = "CMz" if lift_axis == 1 else "CMy"  # about x × y = +z (2-D), x × z = −y (3-D)
    body = ("CFx", "CFy" if lift_axis == 1 else "CFz")
    if all(c in history.columns for c in body):
        directions = dict(zip(body, (e_x, e_lift), strict=True))
    elif all(c in history.columns for c in ("CD", "CL")):
        directions = {
            "CD": math.cos(alpha) * e_x + math.sin(alpha) * e_lift,
            "CL": -math.sin(alpha) * e_x + math.cos(alpha) * e_lift,
        }
        log.info(
            "%s: no body-axis %s; CD and CL at AOA %g° used",
            history.path,
            body,
            math.degrees(alpha),
        )
    else:
        raise _missing(history, [*body], ["CD", "CL"], "the force")
    if pitch not in history.columns:
        raise _missing(history, [pitch], [], "the pitching moment")
    made = [
        _history(history, name, ReportDefinition("force", False, direction=_vector(d)), force)
        for name, d in directions.items()
    ]
    axis = _vector(np.eye(3)[2 if pitch == "CMz" else 1])
    moment = ReportDefinition("moment", False, axis=axis, center=origin)  # type: ignore[arg-type]
    made.append(_history(history, pitch, moment, force * length))
    return tuple(made)


def _history(history: Su2History, name: str, definition: ReportDefinition, scale: float):
    return History(name, definition, history.index, history.column(name) * scale, history.path, 1)


def _vector(v: np.ndarray) -> tuple[float, float, float]:
    return (float(v[0]) + 0.0, float(v[1]) + 0.0, float(v[2]) + 0.0)


def _missing(history: Su2History, body: list[str], wind: list[str], what: str) -> SU2ParseError:
    def lacking(names: list[str]) -> list[str]:
        return [n for n in names if n not in history.columns]

    wanted = f"{body} (body axes)" + (f" or {wind} (wind axes)" if wind else "")
    missing = lacking(body) + lacking(wind)
    return SU2ParseError(
        f"the history cannot give {what}: it needs the columns {wanted} and lacks {missing} "
        f"(it has {list(history.columns)}); add AERO_COEFF to HISTORY_OUTPUT and run again",
        history.path,
        1,
    )


def _lift_axis(frame: Frame, path: str) -> int:
    """1 (SU2 2-D, lift +y) or 2 (3-D, lift +z): SU2's freestream at AOA 0 is +x."""
    freestream, lift = np.asarray(frame.freestream), np.asarray(frame.lift)
    for axis in (1, 2):
        if np.allclose(freestream, np.eye(3)[0], atol=1e-9) and np.allclose(
            lift, np.eye(3)[axis], atol=1e-9
        ):
            return axis
    raise SU2ParseError(
        f"exports.frame (freestream_at_zero_alpha {list(frame.freestream)}, lift_at_zero_alpha "
        f"{list(frame.lift)}) is not SU2's: SU2's AOA turns the flow from +x toward +y in 2-D "
        "and +z in 3-D, so an SU2 case needs freestream_at_zero_alpha [1, 0, 0] and "
        "lift_at_zero_alpha [0, 1, 0] (2-D) or [0, 0, 1] (3-D)",
        path,
    )


def _refuse_unsupported(cfg: Su2Config) -> None:
    """Runs whose coefficients are not referred to q∞ = ½·γ·p∞·M∞² of the cfg's values."""
    solver, option = cfg.word("SOLVER") or "", cfg.word("FREESTREAM_OPTION") or ""
    beta = cfg.number("SIDESLIP_ANGLE")[0]
    problem = None
    if solver.startswith(("INC_", "FEM_INC")):
        problem = (
            "SOLVER",
            f"SOLVER= {solver} is incompressible: its coefficients are referred to "
            "INC_DENSITY/INC_VELOCITY, not a Mach number; tvcaero reads compressible runs only",
        )
    elif option == "DENSITY_FS":
        problem = (
            "FREESTREAM_OPTION",
            "FREESTREAM_OPTION= DENSITY_FS: SU2 then takes the pressure from FREESTREAM_DENSITY, "
            "not FREESTREAM_PRESSURE; set FREESTREAM_PRESSURE to ρ·R·T in a copy of the cfg",
        )
    elif beta != 0:
        problem = (
            "SIDESLIP_ANGLE",
            f"SIDESLIP_ANGLE= {beta:g}: tvcaero's models have no sideslip; use runs at 0",
        )
    if problem:
        raise SU2ParseError(problem[1], cfg.path, cfg.options[problem[0]].line)


def _dynamic_pressure(cfg: Su2Config) -> float:
    """q∞ = ½·γ·p∞·M∞² [Pa] from the cfg (SU2's defaults where it is silent)."""
    gamma, pressure = cfg.number("GAMMA_VALUE")[0], cfg.number("FREESTREAM_PRESSURE")[0]
    return 0.5 * gamma * pressure * cfg.number("MACH_NUMBER")[0] ** 2
