"""The tvcaero model as one RocketPy aerodynamic surface for the whole vehicle.

Install the extra first: ``pip install -e '.[rocketpy]'`` (RocketPy ≥ 1.7, < 2). Then::

    from tvcaero.export.rocketpy import add_to_rocket

    surface = add_to_rocket(rocket, "fits/coefficients.json", nose_tip_position=0.0)

after ``rocket.add_motor(...)``, on a :class:`rocketpy.Rocket` built with
``power_off_drag=0, power_on_drag=0`` and **no** nose cone, fins or tail: this surface is the
vehicle's only aerodynamics (lift, drag, pitching moment and the pitch-, yaw- and roll-damping
terms, paper Eqs 1a–1d). RocketPy's source (``rocket/aero_surface/generic_surface.py``,
``rocket/rocket.py``, ``simulation/flight.py``, v1.7–1.13) is the reference for every fact about
RocketPy below.

Why a GenericSurface, with its force routine replaced
-----------------------------------------------------
RocketPy offers two custom surfaces. ``LinearGenericSurface`` is linear in α and β with
derivatives per non-dimensional rate (q·L_ref/2V); the project's static model is nonlinear in
α and Mach (Eqs 3, 4, 6) and its rate terms are nonlinear through atan(q·x_AC/V), so it does not
fit. ``GenericSurface`` takes nonlinear coefficient callables of (alpha, beta, mach, reynolds,
pitch_rate, yaw_rate, roll_rate) — α and β in rad, the *partial* angles atan2(v_y, v_z) and
atan2(v_x, v_z) of the surface's velocity relative to the air in body axes, rates the body rates
ω₁, ω₂, ω₃ in raw rad/s — but two things rule the callables out as the carrier of the model:

1. They receive the Mach number but not the airspeed V, which the rate terms need (α_q = atan(q
   x_AC/V), (C_l)_p ∝ p/V); V is not recoverable from Mach and Reynolds without the altitude.
2. ``GenericSurface.compute_forces_and_moments`` turns the aerodynamic-frame vector
   [Q, −L, −D] into body axes with R_x(α)·R_y(β), which puts the drag along the flow mirrored
   about the body axis, (0, sin α, −cos α) for β = 0, instead of along the flow: at α = 10° the
   force of a pure ``cD`` makes 20° with the flight path (checked numerically on RocketPy 1.13;
   the same code is in 1.7), so a wind-axis C_D cannot be fed through it as it stands.

:class:`TvcaeroSurface` therefore subclasses ``GenericSurface`` (so that RocketPy treats it as
one: it is skipped in the static-margin computation, and ``Flight`` calls its
``compute_forces_and_moments(stream_velocity, stream_speed, stream_mach, rho, cp, omega,
reynolds)`` each step, the signature of RocketPy 1.7 to 1.13) and replaces that method: it gets
V, Mach, ρ and ω from RocketPy, evaluates :meth:`AeroModel.coefficients` and resolves the result
in RocketPy's body frame itself. The coefficient attributes ``cL``, ``cD``, ``cm``, ``cn`` it
hands to the base class hold the static model, for inspection only (see
:meth:`TvcaeroSurface.static_coefficients`).

Frames and signs
----------------
RocketPy's body frame has z along the axis toward the nose, x and y across it; ``Flight`` passes
``stream_velocity`` = (air velocity − surface velocity) in body axes, so v = −stream_velocity is
the surface's velocity relative to the air. The rocket is axisymmetric (the fits have pitch–yaw
symmetry), so the model is applied in the plane of the crossflow:

- total angle of attack α_t = atan2(√(v_x² + v_y²), v_z) ∈ [0, π]; crossflow direction
  n = (v_x, v_y, 0)/√(v_x² + v_y²) (n = x̂ when there is no crossflow);
- the project's frame in body axes (``conventions`` of the JSON): freestream at α = 0,
  e∞ = −ẑ; lift direction at α = 0, e_L = −n; flow direction u = −v/V = −(cos α_t ẑ + sin α_t n);
  lift direction l = −sin α_t e∞ + cos α_t e_L = sin α_t ẑ − cos α_t n;
- force F = L·l + D·u (drag along the flow: wind axes, as the project's C_D; not RocketPy's
  body-axial drag); its crossflow part is −(L cos α_t + D sin α_t)·n, the normal force;
- pitching moment about e∞ × e_L = ẑ × n, positive restoring (the project's sign): in RocketPy's
  axes M = M_pitch·(ẑ × n). For a crossflow along +y (RocketPy's α > 0, β = 0) that is
  M₁ = −M_pitch: RocketPy's standard pitch coefficient is c_m = −C_M, the expected sign flip;
- pitch rate in the plane of α_t, q = ω·(n × ẑ) = ω₁n_y − ω₂n_x (nose-up, raising α_t: for a
  crossflow along +y, q = ω₁, RocketPy's "pitch_rate"); (C_L)_q acts along l and (C_M)_q about
  ẑ × n, both from :meth:`AeroModel.coefficients` with this q;
- the transverse rate across that plane, q⊥ = ω·n, is damped in the perpendicular plane, whose
  crossflow direction is n⊥ = ẑ × n and whose α is 0: force −(C_L)_q(q⊥)·q̄S·n⊥, moment
  −(C_M)_q(q⊥)·q̄Sd·n (both oppose q⊥). Resolving the rate into these two planes is exact for the
  linear part of the rate terms (atan(x) = x + O(x³), x = q x_AC/V ≲ 0.02 in flight);
- roll: p = ω₃ (about +ẑ), rolling moment (C_l)_p(p)·q̄Sd about +ẑ; (C_l)_p opposes p.

q̄ = ½ρV² with RocketPy's ρ and V at the surface, S = S_ref and d from the JSON, passed to the
base class as ``reference_area`` and ``reference_length``.

Where the surface sits, the moving CG and the damping counted once
------------------------------------------------------------------
``Flight`` evaluates each surface at its own velocity v_CDM + ω × r (r from the rocket's centre
of dry mass, CDM, which is the point its state describes) and takes the moments a surface
returns as moments about the CDM (``GenericSurface`` adds cp × F for a surface placed off it);
its equations of motion then move them, with the total force, to the instantaneous centre of
mass. :func:`add_to_rocket` places the surface **at the CDM** (the CG at burnout, motor case
included) and builds it with the model's moment centre there, ``x_cg = x_CDM``:

- the static moment is the JSON's C_M about ``cg_from_nose`` (the full-motor CG, x_ref)
  transferred by the model itself, C_M' = C_M + (x_ref − x_CDM)/d·(C_L cos α + C_D sin α);
  moved on to the current CG by rigid-body transfer it is exactly
  ``AeroModel.loads(..., x_cg=x_CG(t))`` at every instant (tested);
- the pitch-damping arm is x_AC = x_fin AC − x_CDM, and α is the CDM's. In the coast (the CG is
  the CDM) RocketPy applies exactly the model about the current CG. While the motor burns, the
  fins' local angle α + q·x_AC/V is still exact to first order (the arm and the point of α move
  together), so fin damping is neither lost nor doubled; the remaining difference from the model
  about the moving CG is that the *non-fin* (nose and body) share of the static lift sees the
  angle of attack at the CDM instead of at the CG: ΔC_M ≈ (C_Mα − C_Nα,fins·x_AC/d)·q·(x_CDM −
  x_CG)/V about the CG (C_Mα restoring, per rad), with the matching ΔC_L. For the example
  vehicle (x_CG 60.0 → 55.0 in) that is about 10 % of the pitch-damping moment at ignition, 3 %
  after the 2-s boost and zero after burnout (tested);
- the surface's velocity is the CDM's (r = 0), so RocketPy adds no implicit ω × r damping: the
  model's rate terms are the only damping, and they already contain the fins. The rocket must
  therefore get no RocketPy fins, nose or tail, and ``power_off_drag = power_on_drag = 0``
  (RocketPy's drag is an axial force added on top of the surfaces; here the surface carries
  the wind-axis drag). Consequence: on the launch rail, where RocketPy applies only its own
  drag curve, the rocket slides without drag (about 0.1 % of the thrust at rail exit).

A RocketPy issue, not tvcaero's (RocketPy 1.7 to 1.13, ``Flight.u_dot_generalized``): the
equations of motion use ``Rocket.com_to_cdm_function`` — the CDM's position relative to the CM
(it is + toward the nose while an aft motor burns) — as the CM's position relative to the CDM.
While the motor burns, every surface's force (RocketPy's own fins alike) is therefore moved to
the CM mirrored through the CDM, 2·x_CDM − x_CG, instead of x_CG: for the example at ignition the
restoring moment RocketPy integrates is about 2.4 times the model's about the true CG (the CG is
0.126 m = 0.83 d aft of the CDM); the error shrinks with the propellant and vanishes at burnout.
No fixed surface position can undo it (the surface is not told the time). The tests pin the
surface's loads about the CDM, which are right, and keep RocketPy's transfer as an expected
failure (``test_rocketpy_moves_the_cdm_moments_to_the_cm``).

:func:`rocketpy_surface` builds the surface about any point (default: the JSON's
``cg_from_nose``) and :func:`surface_position` gives where to put it; placed anywhere else than
its moment centre, the moments are wrong by the offset × F.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from importlib import metadata
from pathlib import Path
from typing import Any

from tvcaero.aero.atmosphere import ALTITUDE_RANGE, standard_atmosphere
from tvcaero.errors import TvcaeroError
from tvcaero.model.evaluator import AeroModel

try:  # the optional extra: the module imports without it, its functions explain what to do
    from rocketpy import GenericSurface as _GenericSurface
except ImportError:  # pragma: no cover - exercised only without the extra
    _GenericSurface = object

MINIMUM_ROCKETPY = (1, 7)
INSTALL_HINT = "pip install -e '.[rocketpy]'"


class RocketPyError(TvcaeroError):
    """RocketPy is missing or too old, or a rocket is not ready for the surface."""


def _require_rocketpy() -> None:
    if _GenericSurface is object:
        raise RocketPyError(
            "RocketPy is not installed: install the optional extra with "
            f"`{INSTALL_HINT}` (RocketPy >= 1.7, < 2) in the project's directory"
        )
    found = metadata.version("rocketpy")
    numbers = tuple(int(part) for part in found.split(".")[:2] if part.isdigit())
    if numbers < MINIMUM_ROCKETPY:
        raise RocketPyError(
            f"RocketPy {found} is too old: tvcaero needs RocketPy >= 1.7 (earlier versions "
            f"flipped the sideslip sign); upgrade with `{INSTALL_HINT}`"
        )


def _load(source: str | Path | AeroModel) -> AeroModel:
    return source if isinstance(source, AeroModel) else AeroModel.from_json(source)


class TvcaeroSurface(_GenericSurface):  # type: ignore[misc, valid-type]
    """A RocketPy ``GenericSurface`` whose forces and moments are tvcaero's :class:`AeroModel`.

    Build it with :func:`rocketpy_surface` or :func:`add_to_rocket`. `moment_center_from_nose`
    [m from the nose tip] is the point the moments are taken about (the model's ``x_cg``); the
    surface must be added to the rocket at that point (:func:`surface_position`).
    """

    def __init__(self, model: AeroModel, moment_center_from_nose: float, name: str):
        _require_rocketpy()
        self.model = model
        self.moment_center_from_nose = float(moment_center_from_nose)
        super().__init__(
            reference_area=model.reference_area,
            reference_length=model.reference_length,
            coefficients=self._inspection_coefficients(),
            center_of_pressure=(0, 0, 0),
            name=name,
        )

    def __repr__(self) -> str:
        return (
            f"TvcaeroSurface({self.model!r}, moment_center_from_nose="
            f"{self.moment_center_from_nose!r})"
        )

    def loads_in_body_axes(
        self, velocity: tuple[float, float, float], mach: float, rho: float, omega
    ) -> tuple[float, float, float, float, float, float]:
        """(F₁, F₂, F₃, M₁, M₂, M₃) in RocketPy's body axes [N, N·m], moments about the moment
        centre, for the surface's velocity relative to the air `velocity` (body axes, m/s),
        Mach number, air density [kg/m³] and body rates `omega` = (ω₁, ω₂, ω₃) [rad/s].

        The mapping is the module docstring's: total angle of attack in the crossflow plane,
        pitch rate in that plane, the transverse rate across it damped in the perpendicular
        plane, roll rate ω₃.
        """
        vx, vy, vz = (float(c) for c in velocity)
        w1, w2, w3 = (float(c) for c in omega)
        cross = math.hypot(vx, vy)
        speed = math.hypot(cross, vz)
        if speed == 0.0:  # no airflow, no aerodynamic load (and V = 0 has no Mach, no α)
            return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
        alpha = math.atan2(cross, vz)
        nx, ny = (vx / cross, vy / cross) if cross > 0.0 else (1.0, 0.0)
        pitch_rate = w1 * ny - w2 * nx  # ω·(n × ẑ)
        across_rate = w1 * nx + w2 * ny  # ω·n
        x_cg = self.moment_center_from_nose
        c = self.model.coefficients(
            math.degrees(alpha), float(mach), pitch_rate, w3, velocity=speed, x_cg=x_cg
        )
        force = 0.5 * float(rho) * speed * speed * self.model.reference_area
        moment = force * self.model.reference_length
        lift, drag = force * c["CL_total"], force * c["CD_total"]
        pitch, roll = moment * c["CM_total"], moment * c["Cl_total"]
        across_lift = across_pitch = 0.0
        if across_rate != 0.0:
            d = self.model.coefficients(0.0, float(mach), across_rate, velocity=speed, x_cg=x_cg)
            across_lift, across_pitch = force * d["CL_q"], moment * d["CM_q"]
        sin_a, cos_a = math.sin(alpha), math.cos(alpha)
        # F = L·l + D·u − L⊥·n⊥ with l = sin α ẑ − cos α n, u = −(cos α ẑ + sin α n),
        # n⊥ = ẑ × n = (−n_y, n_x, 0)
        normal = -(lift * cos_a + drag * sin_a)
        f1 = normal * nx + across_lift * ny
        f2 = normal * ny - across_lift * nx
        f3 = lift * sin_a - drag * cos_a
        # M = M_pitch·(ẑ × n) − M⊥·n + M_roll·ẑ
        m1 = -pitch * ny - across_pitch * nx
        m2 = pitch * nx - across_pitch * ny
        return f1, f2, f3, m1, m2, roll

    def compute_forces_and_moments(
        self, stream_velocity, stream_speed, stream_mach, rho, cp, omega, reynolds
    ):
        """What RocketPy's ``Flight`` calls each step: (R₁, R₂, R₃, M₁, M₂, M₃) in body axes,
        the moments about the rocket's centre of dry mass (cp × F added for a surface placed
        off it, cp being the surface's position relative to the CDM in body axes, as in
        ``GenericSurface``). `reynolds` is not used (the fits have no Reynolds dependence)."""
        velocity = (-stream_velocity[0], -stream_velocity[1], -stream_velocity[2])
        f1, f2, f3, m1, m2, m3 = self.loads_in_body_axes(velocity, stream_mach, rho, omega)
        r1, r2, r3 = float(cp[0]), float(cp[1]), float(cp[2])
        return (
            f1,
            f2,
            f3,
            m1 + r2 * f3 - r3 * f2,
            m2 + r3 * f1 - r1 * f3,
            m3 + r1 * f2 - r2 * f1,
        )

    def static_coefficients(self, alpha: float, beta: float, mach: float) -> dict[str, float]:
        """The static model at RocketPy's partial angles α = atan2(v_y, v_z), β = atan2(v_x, v_z)
        [rad]: ``cL``, ``cD`` at the total angle of attack (wind axes, in the crossflow plane),
        and ``cm``, ``cn``, the x and y components of the static moment about the moment
        centre over q̄·S·d in body axes (standard sign: c_m = −C_M for β = 0). No rate terms:
        they need the airspeed, which these arguments do not carry."""
        tan_a, tan_b = math.tan(alpha), math.tan(beta)
        axial = 1.0 if abs(alpha) <= math.pi / 2 else -1.0
        vx, vy = axial * tan_b, axial * tan_a
        cross = math.hypot(vx, vy)
        total = math.atan2(cross, axial)
        nx, ny = (vx / cross, vy / cross) if cross > 0.0 else (1.0, 0.0)
        c = self.model.coefficients(math.degrees(total), mach, x_cg=self.moment_center_from_nose)
        return {"cL": c["CL"], "cD": c["CD"], "cm": -c["CM"] * ny, "cn": c["CM"] * nx}

    def _inspection_coefficients(self) -> dict[str, Callable[..., float]]:
        def coefficient(key: str) -> Callable[..., float]:
            def value(alpha, beta, mach, reynolds, pitch_rate, yaw_rate, roll_rate):
                return self.static_coefficients(alpha, beta, mach)[key]

            return value

        return {key: coefficient(key) for key in ("cL", "cD", "cm", "cn")}


def rocketpy_surface(
    source: str | Path | AeroModel,
    *,
    moment_center_from_nose: float | None = None,
    name: str = "tvcaero aerodynamics",
) -> TvcaeroSurface:
    """The whole vehicle's aerodynamics as a RocketPy surface (a ``GenericSurface``).

    `source` is a coefficients JSON (``fits/coefficients.json``) or an :class:`AeroModel`.
    `moment_center_from_nose` [m from the nose tip] is the point its moments are taken about
    and where it must be added to the rocket; the default is the JSON's ``cg_from_nose``, about
    which the static C_M was fitted. :func:`add_to_rocket` uses the rocket's centre of dry mass
    instead (see the module docstring for why). Raises :class:`RocketPyError` if RocketPy is
    not installed. The surface has no Mach range of its own: it evaluates the model at
    RocketPy's Mach, so a flight that passes the file's ``validity.max_mach`` (config
    ``model.max_mach``) stops with the model's :class:`~tvcaero.model.evaluator.EvaluationError`
    naming the limit, never with numbers from nearer the Prandtl–Glauert singularity.
    """
    _require_rocketpy()
    model = _load(source)
    center = model.cg_from_nose if moment_center_from_nose is None else moment_center_from_nose
    return TvcaeroSurface(model, center, name)


def _orientation(rocket: Any) -> float:
    """+1 if the rocket's axis runs tail to nose, −1 if nose to tail."""
    orientation = rocket.coordinate_system_orientation
    if orientation not in ("tail_to_nose", "nose_to_tail"):
        raise RocketPyError(f"unknown rocket coordinate_system_orientation {orientation!r}")
    return 1.0 if orientation == "tail_to_nose" else -1.0


def rocket_coordinate(rocket: Any, distance_from_nose: float, nose_tip_position: float) -> float:
    """The position in `rocket`'s coordinate system [m] of the point `distance_from_nose` [m]
    aft of the nose tip, the nose tip being at `nose_tip_position` in that system:
    z = z_nose − s·x with s = +1 for "tail_to_nose", −1 for "nose_to_tail"."""
    return nose_tip_position - _orientation(rocket) * distance_from_nose


def distance_from_nose(rocket: Any, position: float, nose_tip_position: float) -> float:
    """The inverse of :func:`rocket_coordinate`: x = s·(z_nose − z) [m aft of the nose tip]."""
    return _orientation(rocket) * (nose_tip_position - position)


def center_of_dry_mass_from_nose(rocket: Any, nose_tip_position: float) -> float:
    """The rocket's centre of dry mass (with the motor's dry mass) [m aft of the nose tip].
    Raises :class:`RocketPyError` if no motor has been added yet."""
    _require_rocketpy()
    if type(rocket.motor).__name__ == "EmptyMotor":
        raise RocketPyError(
            "the rocket has no motor yet: call rocket.add_motor(...) before placing the "
            "tvcaero surface (its moment centre is the centre of dry mass, motor included)"
        )
    return distance_from_nose(rocket, rocket.center_of_dry_mass_position, nose_tip_position)


def surface_position(rocket: Any, surface: TvcaeroSurface, nose_tip_position: float) -> float:
    """Where to add `surface` in `rocket`'s coordinate system [m]: its moment centre.

    Pass it to ``rocket.add_surfaces(surface, position)`` (positionally: the keyword is
    ``positions``). `nose_tip_position` is the nose tip in the rocket's coordinates (0 if the
    origin is the nose tip)."""
    return rocket_coordinate(rocket, surface.moment_center_from_nose, nose_tip_position)


def add_to_rocket(
    rocket: Any,
    source: str | Path | AeroModel,
    nose_tip_position: float,
    *,
    name: str = "tvcaero aerodynamics",
) -> TvcaeroSurface:
    """Build the surface about the rocket's centre of dry mass and add it there.

    Call it after ``rocket.add_motor``, on a rocket with ``power_off_drag=0`` and
    ``power_on_drag=0`` and no nose cone, fins or tail (the surface carries all of the
    aerodynamics, damping included). Raises :class:`RocketPyError` if the rocket has no motor
    or already has other aerodynamic surfaces, which would count lift and damping twice.
    """
    _require_rocketpy()
    others = [type(s).__name__ for s, _ in rocket.aerodynamic_surfaces]
    if others:
        raise RocketPyError(
            f"the rocket already has aerodynamic surfaces ({', '.join(others)}): the tvcaero "
            "surface is the whole vehicle's aerodynamics, including the fins' damping; build "
            "the rocket without nose cone, fins or tail"
        )
    _check_no_drag_curves(rocket)
    center = center_of_dry_mass_from_nose(rocket, nose_tip_position)
    surface = rocketpy_surface(source, moment_center_from_nose=center, name=name)
    rocket.add_surfaces(surface, surface_position(rocket, surface, nose_tip_position))
    return surface


def set_icao_atmosphere(environment: Any, wind_u: Any = 0.0, wind_v: Any = 0.0) -> None:
    """Give a RocketPy ``Environment`` the ICAO standard atmosphere that
    :meth:`AeroModel.loads` uses (:func:`tvcaero.aero.atmosphere.standard_atmosphere`), so that
    RocketPy's density and speed of sound are the model's to rounding.

    RocketPy's own ``"standard_atmosphere"`` differs from it by up to 2e-4 in density and
    0.2 % in speed of sound at 3–5 km (RocketPy 1.13). `wind_u`, `wind_v` (east, north [m/s])
    take anything ``Environment.set_atmospheric_model(type="custom_atmosphere")`` does: a
    number, or a list of (height above sea level [m], speed [m/s]) pairs.
    """
    _require_rocketpy()
    low, high = ALTITUDE_RANGE

    def air(height: float):
        return standard_atmosphere(min(max(float(height), low), high))

    environment.set_atmospheric_model(
        type="custom_atmosphere",
        pressure=lambda height: air(height).pressure,
        temperature=lambda height: air(height).temperature,
        wind_u=wind_u,
        wind_v=wind_v,
    )


def _check_no_drag_curves(rocket: Any) -> None:
    """RocketPy adds its own (axial) drag curves to every surface's forces: they must be 0."""
    for label in ("power_off_drag", "power_on_drag"):
        seven_d = getattr(rocket, f"{label}_7d", None)  # RocketPy >= 1.12: C_D(α, β, M, …)
        for mach in (0.1, 0.3, 0.5, 0.7, 0.9):
            if seven_d is not None:
                value = seven_d(0.0, 0.0, mach, 1e6, 0.0, 0.0, 0.0)
            else:
                value = getattr(rocket, label)(mach)
            if value != 0:
                raise RocketPyError(
                    f"the rocket's {label} is {value!r} at Mach {mach}, not 0: the tvcaero "
                    "surface carries the drag (in wind axes); build the rocket with "
                    "power_off_drag=0, power_on_drag=0 so that drag is not counted twice"
                )


__all__ = [
    "RocketPyError",
    "TvcaeroSurface",
    "add_to_rocket",
    "center_of_dry_mass_from_nose",
    "distance_from_nose",
    "rocket_coordinate",
    "rocketpy_surface",
    "set_icao_atmosphere",
    "surface_position",
]
