"""The pitch-plane linear model of the vehicle at a flight condition.

Standard body axes (x forward, z down, pitch rate q and attitude θ positive nose up); the
gimbal angle δ is JSBSim's ``propulsion/engine[0]/pitch-angle-rad`` (positive δ tilts the
thrust so that it pitches the nose down: the thrust's normal component −T sin δ along body z
acts at the pivot, l = x_gimbal − x_cg aft of the CG, moment −T·l·sin δ). Small-perturbation
short-period equations about straight flight at α = 0 (Stevens, Lewis & Johnson, *Aircraft
Control and Simulation*, 3rd ed., §4.5, Eq. 4.5-1 short-period approximation, with the thrust
terms of a rocket: Blakelock, *Automatic Control of Aircraft and Missiles*, 2nd ed., §8.2)::

    α' = −Z_α α + (1 − Z_q) q − (T/(m V)) δ
    q' =  M_α α + M_q q − (T l / I) δ
    θ' = q

    Z_α = (q̄ S C_Lα + T)/(m V)           lift slope plus the thrust's component normal to V
    Z_q = q̄ S C_Lq̂ (d/2V)/(m V)          lift from pitch rate (q̂ = q d / 2V)
    M_α = −q̄ S d C_Mα / I                 C_M restoring-positive (the project's sign): −C_M
    M_q = −q̄ S d C_Mq̂ (d/2V) / I          is JSBSim's and the textbook's C_m

C_Lα, C_Mα [1/rad] are central differences of :meth:`AeroModel.coefficients` at α = 0 about the
condition's CG; C_Lq̂, C_Mq̂ are :meth:`AeroModel.rate_derivatives`. The short-period roots are
those of the (α, q) block: s² + 2ζω s + ω² with ω² = Z_α(−M_q) − M_α(1 − Z_q) and
2ζω = Z_α − M_q; a root of positive real part λ (a negative ω², or ζ < 0) doubles in ln 2/λ.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tvcaero.aero.atmosphere import standard_atmosphere
from tvcaero.model.evaluator import AeroModel

#: α step of the central differences [deg] (the formulas are smooth in α at 0: odd in α).
ALPHA_STEP_DEG = 1e-3


@dataclass(frozen=True)
class Condition:
    """A flight condition, SI: airspeed, geometric altitude (ICAO atmosphere), mass, transverse
    inertia about the CG, CG and gimbal pivot from the nose tip, thrust."""

    velocity: float
    altitude: float
    mass: float
    inertia: float
    x_cg: float
    x_gimbal: float
    thrust: float

    @property
    def dynamic_pressure(self) -> float:
        return 0.5 * standard_atmosphere(self.altitude).density * self.velocity**2

    @property
    def mach(self) -> float:
        return self.velocity / standard_atmosphere(self.altitude).speed_of_sound


@dataclass(frozen=True)
class Derivatives:
    """Aerodynamic derivatives at α = 0 [1/rad], C_M restoring-positive about the CG."""

    CL_alpha: float
    CM_alpha: float
    CL_qhat: float
    CM_qhat: float


@dataclass(frozen=True)
class PitchModel:
    """ẋ = A x + B δ, x = (α, q, θ) [rad, rad/s, rad], δ [rad]."""

    A: np.ndarray
    B: np.ndarray
    derivatives: Derivatives
    condition: Condition


@dataclass(frozen=True)
class ShortPeriod:
    """Short-period mode: natural frequency [rad/s] and damping ratio (NaN if ω² < 0), and
    the time to double [s] when a root has a positive real part (else None)."""

    frequency: float
    damping: float
    time_to_double: float | None
    roots: tuple[complex, complex]


def derivatives(model: AeroModel, condition: Condition) -> Derivatives:
    """C_Lα, C_Mα by central differences at α = 0, the rate derivatives at the condition."""
    mach, h = condition.mach, ALPHA_STEP_DEG
    up = model.coefficients(h, mach, x_cg=condition.x_cg)
    down = model.coefficients(-h, mach, x_cg=condition.x_cg)
    per_rad = 180.0 / math.pi / (2.0 * h)
    rates = model.rate_derivatives(mach, x_cg=condition.x_cg)
    return Derivatives(
        CL_alpha=(up["CL"] - down["CL"]) * per_rad,
        CM_alpha=(up["CM"] - down["CM"]) * per_rad,
        CL_qhat=float(rates["CL_qhat"]),
        CM_qhat=float(rates["CM_qhat"]),
    )


def pitch_model(model: AeroModel, condition: Condition, aero: bool = True) -> PitchModel:
    """The linear model (module docstring) at `condition`; `aero` False drops every
    aerodynamic term (the vehicle in vacuum)."""
    c = condition
    d = derivatives(model, c)
    qs = c.dynamic_pressure * model.reference_area if aero else 0.0
    length = model.reference_length
    hat = length / (2.0 * c.velocity)
    mv = c.mass * c.velocity
    z_alpha = (qs * d.CL_alpha + c.thrust) / mv
    z_q = qs * d.CL_qhat * hat / mv
    m_alpha = -qs * length * d.CM_alpha / c.inertia
    m_q = -qs * length * d.CM_qhat * hat / c.inertia
    arm = c.x_gimbal - c.x_cg
    A = np.array([[-z_alpha, 1.0 - z_q, 0.0], [m_alpha, m_q, 0.0], [0.0, 1.0, 0.0]])
    B = np.array([[-c.thrust / mv], [-c.thrust * arm / c.inertia], [0.0]])
    return PitchModel(A=A, B=B, derivatives=d, condition=c)


def short_period(pitch: PitchModel) -> ShortPeriod:
    """The roots of the (α, q) block, its frequency, damping and time to double."""
    block = pitch.A[:2, :2]
    omega2 = float(np.linalg.det(block))
    two_zeta_omega = -float(np.trace(block))
    roots = np.roots([1.0, two_zeta_omega, omega2])
    growth = max(float(r.real) for r in roots)
    if omega2 > 0:
        frequency = math.sqrt(omega2)
        damping = two_zeta_omega / (2.0 * frequency)
    else:
        frequency = damping = math.nan
    doubling = math.log(2.0) / growth if growth > 0 else None
    return ShortPeriod(frequency, damping, doubling, (complex(roots[0]), complex(roots[1])))
