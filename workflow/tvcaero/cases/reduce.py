"""Reduce one case's record (:class:`~tvcaero.cases.readers.record.CaseLoads`, from any reader) to
lift, drag and pitching moment, and their coefficients.

Method (paper Section III.F, with the frame stated in ``config.yaml``):

1. Net force. Every table gives linear constraints on the net force vector F: a vector table
   gives F itself, a direction-vector table gives F·n. F's components in the plane of the two
   frame vectors are found by least squares; they must be determined by the tables (the plane
   must lie in the span of their directions), and the tables must agree.
2. Half domain. A model cut at the symmetry plane (the plane of the frame vectors) carries half
   of the in-plane force and of the pitching moment: both are doubled. The out-of-plane force
   and the roll and yaw moments of the half model cancel on the full rocket and are dropped.
3. Wind axes at the case's α: the flow direction u = cos α·e_∞ + sin α·e_L and the lift
   direction l = −sin α·e_∞ + cos α·e_L, so D = F·u and L = F·l.
4. Pitching moment about the axis a = e_∞ × e_L (positive restores toward α = 0, the paper's
   sign), taken from a moment table about ±a or from a vector moment table, and transferred from
   the table's centre c to the reference centre P: M_P = M_c + (c − P) × F.
5. q = ½·γ·p·M²; C_L = L/(q S_ref), C_D = D/(q S_ref), C_M = M/(q S_ref d).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass, replace

import numpy as np

from tvcaero.cases.readers.record import CONSISTENCY_TOLERANCE, CaseLoads, Load, Stated
from tvcaero.errors import ReductionError
from tvcaero.settings.config import Frame, Reference, unit_vector

_AXIS_TOLERANCE = 1e-4
#: At α ≠ 0, the smallest lift accepted, as a fraction of the force along the pitch axis.
_NEGLIGIBLE_LIFT = 0.01


@dataclass(frozen=True)
class FlightState:
    """Freestream of one case: α [deg], Mach, static pressure [Pa], static temperature [K],
    ratio of specific heats and specific gas constant [J/(kg·K)]."""

    alpha_deg: float
    mach: float
    pressure: float
    temperature: float
    gamma: float
    gas_constant: float

    @property
    def dynamic_pressure(self) -> float:
        """q = ½·γ·p·M² [Pa] (identical to ½·ρ·V² for a perfect gas)."""
        return 0.5 * self.gamma * self.pressure * self.mach**2

    @property
    def density(self) -> float:
        """ρ = p / (R·T) [kg/m³]."""
        return self.pressure / (self.gas_constant * self.temperature)

    @property
    def velocity(self) -> float:
        """V = M·√(γ·R·T) [m/s]."""
        return self.mach * math.sqrt(self.gamma * self.gas_constant * self.temperature)


@dataclass(frozen=True)
class CaseResult:
    """Dimensional loads [N, N·m] of the full rocket and their coefficients."""

    lift: float
    drag: float
    pitching_moment: float
    CL: float
    CD: float
    CM: float
    dynamic_pressure: float
    density: float
    velocity: float
    tables_used: tuple[str, ...]

    def as_dict(self) -> dict:
        return asdict(self)


def wind_axes(frame: Frame, alpha_deg: float) -> tuple[np.ndarray, np.ndarray]:
    """Drag direction u (the flow direction) and lift direction l at α [deg] (step 3)."""
    e_inf, e_lift = np.asarray(frame.freestream, float), np.asarray(frame.lift, float)
    alpha = math.radians(alpha_deg)
    u = math.cos(alpha) * e_inf + math.sin(alpha) * e_lift
    lift = -math.sin(alpha) * e_inf + math.cos(alpha) * e_lift
    return u, lift


def in_plane_force(loads: Sequence[Load], frame: Frame) -> tuple[np.ndarray, list[Load]]:
    """The net force projected on the plane of the frame vectors [N] (step 1).

    Returns the force vector (export coordinates) and the force tables it came from.
    """
    tables = [b for b in loads if b.kind == "force"]
    if not tables:
        raise ReductionError("no force table found (expected Fluent 'Forces' tables)")
    matrix, rhs, solution, basis = _solve_forces(tables)
    plane = [np.asarray(frame.freestream, float), np.asarray(frame.lift, float)]
    for name, e in zip(("drag at α = 0", "lift at α = 0"), plane, strict=True):
        if not _determined(basis, e):
            found = ", ".join(_describe(b) for b in tables)
            raise ReductionError(
                f"the force tables cannot give the {name} direction {e.tolist()}: found {found}. "
                "Export a global 'Forces' table, or direction-vector tables along both the "
                "freestream and the lift directions of exports.frame"
            )
    _check_consistent(matrix @ solution - rhs, rhs, tables, "force")
    force = sum((solution @ e) * e for e in plane)
    return force, tables


def _solve_forces(tables: list[Load]) -> tuple[np.ndarray, ...]:
    """The force tables' constraints on the net force F (matrix and values), their least-squares
    F, and an orthonormal basis of the directions along which they determine F."""
    rows, values = [], []
    for block in tables:
        if block.form == "vector":
            rows.extend(np.eye(3))
            values.extend(block.total)
        else:
            rows.append(_unit(block.direction, block, "direction vector"))
            values.append(block.total[0])
    matrix, rhs = np.array(rows), np.array(values)
    solution, *_ = np.linalg.lstsq(matrix, rhs, rcond=None)
    _, singular, vt = np.linalg.svd(matrix, full_matrices=False)
    return matrix, rhs, solution, vt[singular > 1e-9 * singular.max()]


def _determined(basis: np.ndarray, direction: np.ndarray) -> bool:
    return bool(np.linalg.norm(direction - basis.T @ (basis @ direction)) <= 1e-6)


def _check_lift_axis(tables: list[Load], force: np.ndarray, frame: Frame, alpha_deg: float) -> None:
    """Refuse a lift direction the case's forces contradict (the tables' loads, in N).

    At α ≠ 0 a rocket's lift has the sign of α (its normal-force slope is positive at small α,
    and positive α tilts the flow toward ``lift_at_zero_alpha``), and it is not negligible
    beside the force along the pitch axis, which is the side force of a half model and nearly
    zero on a full one. A ``lift_at_zero_alpha`` along a half model's symmetry-plane normal
    takes that side force for the lift and drops the real lift as out of plane: one of the
    two fails (unless the side force happens to have the sign of α and be large).
    """
    if alpha_deg == 0:
        return
    _, lift_axis = wind_axes(frame, alpha_deg)
    lift = float(force @ lift_axis)
    pitch_axis = frame.pitch_axis
    *_, solution, basis = _solve_forces(tables)
    across = float(solution @ pitch_axis) if _determined(basis, pitch_axis) else 0.0
    if math.copysign(1.0, alpha_deg) * lift > _NEGLIGIBLE_LIFT * abs(across):
        return
    found = "against the sign of α" if lift * alpha_deg < 0 else "negligible"
    raise ReductionError(
        f"at α = {alpha_deg:g}° the lift along {np.round(lift_axis, 6).tolist()} is {lift:.6g} N "
        f"({found}), while the force along the pitch axis {pitch_axis.tolist()} (normal to the "
        f"plane of exports.frame) is {across:.6g} N (as the tables give them). A rocket's lift "
        "has the sign of α, and positive α tilts the flow toward exports.frame.lift_at_zero_alpha "
        f"{[float(c) for c in frame.lift]}: that direction does not fit this export. It must "
        "lie in the rocket's plane of symmetry (for a half model the cut plane, whose normal "
        "is the pitch axis, not the lift); check it, and the sign of α in the manifest"
    )


def pitching_moment(
    loads: Sequence[Load], force: np.ndarray, pitch_axis: np.ndarray, center: np.ndarray
) -> tuple[float, list[Load]]:
    """Moment about `pitch_axis` through `center` [N·m] (step 4), from every usable table."""
    tables = [b for b in loads if b.kind == "moment"]
    estimates, magnitudes, used = [], [], []
    for block in tables:
        if block.form == "vector":
            about_axis = float(np.dot(block.total, pitch_axis))
        else:
            axis = _unit(block.direction, block, "moment axis")
            alignment = float(axis @ pitch_axis)
            if abs(abs(alignment) - 1) > _AXIS_TOLERANCE:
                continue
            about_axis = math.copysign(1.0, alignment) * block.total[0]
        transfer = float(np.cross(np.asarray(block.center) - center, force) @ pitch_axis)
        estimates.append(about_axis + transfer)
        magnitudes.extend((about_axis, transfer))
        used.append(block)
    if not used:
        axes = ", ".join(_describe(b) for b in tables) or "no moment table at all"
        raise ReductionError(
            f"no moment table about the pitch axis ±{pitch_axis.tolist()} (freestream × lift); "
            f"found {axes}. Export 'Moments' with that axis, or the global moment table"
        )
    values = np.array(estimates)
    # the tables print their moments about their own centres, so their rounding scales with
    # those moments and the transfer terms, not with the (possibly small) moment about P
    _check_consistent(values - values.mean(), np.array(magnitudes), used, "moment")
    return float(values.mean()), used


def reduce_case(
    loads: CaseLoads, state: FlightState, *, frame: Frame, reference: Reference
) -> CaseResult:
    """Loads of the full rocket and C_L, C_D, C_M for one case (steps 1–5)."""
    check_stated(loads.stated, state)
    tables = _at_alpha(loads.loads, frame, state.alpha_deg)
    force, force_tables = in_plane_force(tables, frame)
    _check_lift_axis(force_tables, force, frame, state.alpha_deg)
    moment, moment_tables = pitching_moment(
        tables, force, frame.pitch_axis, np.asarray(reference.moment_center, float)
    )
    factor = 2.0 if loads.half_domain else 1.0
    force, moment = factor * force, factor * moment
    u, lift_axis = wind_axes(frame, state.alpha_deg)
    q, area, length = state.dynamic_pressure, reference.area, reference.length
    drag, lift = float(force @ u), float(force @ lift_axis)
    return CaseResult(
        lift=lift,
        drag=drag,
        pitching_moment=moment,
        CL=lift / (q * area),
        CD=drag / (q * area),
        CM=moment / (q * area * length),
        dynamic_pressure=q,
        density=state.density,
        velocity=state.velocity,
        tables_used=tuple(b.where for b in force_tables + moment_tables),
    )


#: Where a case's state comes from (messages of :func:`check_stated`).
_STATE_SOURCES = {
    "alpha_deg": "the manifest's alpha_deg",
    "mach": "the manifest's mach",
    "pressure": "the manifest's pressure_pa, else freestream.pressure",
    "temperature": "the manifest's temperature_k, else freestream.temperature",
    "gamma": "freestream.gamma",
}
#: Relative difference allowed between a stated value and the case's (both typed numbers).
_STATED_TOLERANCE = 1e-9


def check_stated(stated: Sequence[Stated], state: FlightState) -> None:
    """Refuse a case whose manifest state disagrees with what its files state (an SU2 cfg's
    AOA or MACH_NUMBER): the loads were computed, and turned back from coefficients, at the
    file's state, so the case's coefficients would belong to another state."""
    for value in stated:
        case = getattr(state, value.name)
        if math.isclose(value.value, case, rel_tol=_STATED_TOLERANCE, abs_tol=1e-12):
            continue
        where = (
            f"{value.path}, line {value.line}: {value.source} = {value.value:.12g}"
            if value.line is not None
            else f"{value.path}: {value.source} is not set, so the solver used its default "
            f"{value.value:.12g}"
        )
        raise ReductionError(
            f"{where}, but the case's {value.name} is {case:.12g} ({_STATE_SOURCES[value.name]}): "
            "the run and the manifest describe different states; correct the manifest row or "
            "list the run made at that state"
        )


def _at_alpha(loads: Sequence[Load], frame: Frame, alpha_deg: float) -> list[Load]:
    """The loads with each wind-axis direction (``wind_drag``, ``wind_lift``) resolved at the
    case's α (step 3)."""
    if not any(isinstance(load.direction, str) for load in loads):
        return list(loads)
    drag_axis, lift_axis = wind_axes(frame, alpha_deg)
    named = {"wind_drag": drag_axis, "wind_lift": lift_axis}
    return [
        replace(load, direction=tuple(named[load.direction].tolist()))
        if isinstance(load.direction, str)
        else load
        for load in loads
    ]


def _unit(vector, load: Load, what: str) -> np.ndarray:
    v = unit_vector(
        vector,
        _AXIS_TOLERANCE,
        lambda norm: ReductionError(
            f"{load.where}: the {what} {list(vector)} is not a unit vector (length {norm:.6g}). "
            "Fluent reports the table along the vector as typed, so the value is ambiguous; "
            "export it again with a unit vector"
        ),
    )
    return v / float(np.linalg.norm(v))


def _describe(load: Load) -> str:
    return f"a {load.what} ({load.where})"


def _check_consistent(residual: np.ndarray, values: np.ndarray, tables: list, kind: str) -> None:
    scale = float(np.abs(values).max(initial=0.0))
    worst = float(np.abs(residual).max(initial=0.0))
    if worst > CONSISTENCY_TOLERANCE * scale + 1e-12:
        listed = "; ".join(t.where for t in tables)
        raise ReductionError(
            f"the {kind} tables disagree by {worst:.6g} (relative {worst / scale:.2g}): {listed}. "
            "They come from different solutions; export all tables of a case from one solution"
        )
