"""Pitch- and roll-damping terms from the fin geometry (paper Section IV, Eqs 7–14).

Several of the paper's equations are misprinted; each function below implements the corrected
form set out in docs/damping-formulas.md (the documentation's page, with the worked example the
tests pin) and says where and why it differs from the print. Lengths are in m, speeds in m/s,
angles in rad unless a name says deg. The functions use only operators (and a given `atan`), so
they take Python floats (the evaluator's fast scalar path) or NumPy arrays alike.

Every coefficient is referenced to the project's single pair (S_ref, d), the pair the static
coefficients use. Signs follow the project's convention: (C_M)_q is positive for a positive
(nose-up) pitch rate, i.e. it restores; the roll-damping moment (C_l)_p opposes the roll rate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class FinGeometry:
    """A trapezoidal fin set [m]: N fins of root chord c_r, tip chord c_t and span s (one fin,
    root to tip); x_t is the axial distance from the root leading edge to the tip leading edge;
    r_t the body radius at the fins; x_l the distance from the nose tip to the fin trailing edge
    (at the root)."""

    fin_count: int
    root_chord: float
    tip_chord: float
    span: float
    leading_edge_sweep_length: float
    body_radius_at_fins: float
    fin_trailing_edge_from_nose: float

    @property
    def taper_ratio(self) -> float:
        """λ = c_t / c_r."""
        return self.tip_chord / self.root_chord

    @property
    def fin_area(self) -> float:
        """Planform area of one fin, A_fin = (c_r + c_t)·s/2 [m²]."""
        return 0.5 * (self.root_chord + self.tip_chord) * self.span


def mac_spanwise_position(span: float, taper_ratio: float) -> float:
    """ȳ, spanwise position of the mean aerodynamic chord from the fin root [m].

    Paper Eq (7), corrected: ȳ = (s/3)·(1 + 2λ)/(1 + λ). The paper prints s + (1+2λ)/(3(1+λ)),
    which adds a length to a pure number (and gives ȳ > s); the "+" is a typo for "×".
    Sources: Barrowman & Barrowman (1966) Eq 70; OpenRocket techdoc Eq 3.33; Raymer with b = 2s.
    """
    return span / 3.0 * (1.0 + 2.0 * taper_ratio) / (1.0 + taper_ratio)


def mean_aerodynamic_chord(root_chord: float, taper_ratio: float) -> float:
    """c̄, length of the mean aerodynamic chord [m].

    Paper Eq (8), correct as printed: c̄ = (2c_r/3)·(1 + λ + λ²)/(1 + λ) (Barrowman Eq 69).
    """
    lam = taper_ratio
    return 2.0 * root_chord / 3.0 * (1.0 + lam + lam**2) / (1.0 + lam)


def mid_chord_sweep(fin: FinGeometry) -> float:
    """Γ_c, sweep of the fin's mid-chord line [rad]: tan Γ_c = (x_t + c_t/2 − c_r/2)/s."""
    rise = fin.leading_edge_sweep_length + 0.5 * fin.tip_chord - 0.5 * fin.root_chord
    return math.atan2(rise, fin.span)


def fin_aerodynamic_center(fin: FinGeometry) -> float:
    """Position of the fins' aerodynamic centre (quarter chord of the MAC) aft of the nose tip [m].

    x_l − c_r + ȳ·x_t/s + c̄/4: the root leading edge, the MAC leading-edge offset and a quarter
    of the MAC (paper Eq (9) without its − x_CG; see :func:`aerodynamic_center_arm`).
    """
    y_bar = mac_spanwise_position(fin.span, fin.taper_ratio)
    c_bar = mean_aerodynamic_chord(fin.root_chord, fin.taper_ratio)
    root_leading_edge = fin.fin_trailing_edge_from_nose - fin.root_chord
    return root_leading_edge + y_bar * fin.leading_edge_sweep_length / fin.span + 0.25 * c_bar


def aerodynamic_center_arm(fin: FinGeometry, x_cg):
    """x_AC, distance from the CG aft to the fins' aerodynamic centre [m] (the quarter chord of
    the MAC). `x_cg` is the CG's distance from the nose tip [m]; arrays broadcast.

    Paper Eq (9), corrected: x_AC = x_l − c_r + ȳ·x_t/s + c̄/4 − x_CG. The paper prints the
    MAC leading-edge offset as ȳ/(c_r − c_t), a pure number added to lengths; the offset is
    ȳ·tan Λ_LE = ȳ·x_t/s (Barrowman Eqs 71–73; OpenRocket techdoc Eq 3.34). The paper's
    (c_r − c_t) stands for x_t when the trailing edge is perpendicular to the body.
    """
    return fin_aerodynamic_center(fin) - x_cg


@dataclass(frozen=True)
class FinSetDamping:
    """The damping terms of one fin set, with the geometry's constants worked out once.

    Build it with :meth:`build`; its methods evaluate Eqs 10–14 for floats or arrays. The
    evaluator keeps one per model, so a call costs only the terms that vary (Mach, rates, V).
    """

    aerodynamic_center: float  # fin_aerodynamic_center [m from the nose tip]
    slope_numerator: float  # 2π s²/S_ref, times N/2 and 1 + r_t/(s + r_t) when switched on
    slope_shape_squared: float  # (s²/(A_fin cos Γ_c))²
    roll_constant: float  # 2π·N·Σ/(S_ref·d)
    reference_length: float  # d [m]

    @classmethod
    def build(
        cls,
        fin: FinGeometry,
        reference_area: float,
        reference_length: float,
        *,
        fin_count_factor: bool = True,
        body_interference: bool = True,
    ) -> FinSetDamping:
        numerator = 2.0 * math.pi * fin.span**2 / reference_area
        if fin_count_factor:
            numerator *= fin.fin_count / 2.0
        if body_interference:
            numerator *= 1.0 + fin.body_radius_at_fins / (fin.span + fin.body_radius_at_fins)
        shape = fin.span**2 / (fin.fin_area * math.cos(mid_chord_sweep(fin)))
        roll = 2.0 * math.pi * fin.fin_count * roll_damping_sum(fin)
        return cls(
            fin_aerodynamic_center(fin),
            numerator,
            shape**2,
            roll / (reference_area * reference_length),
            reference_length,
        )

    def normal_force_slope(self, mach):
        """(C_Nα) of the fin set [1/rad] (see :func:`fin_set_normal_force_slope`)."""
        return self.slope_numerator / (
            1.0 + (1.0 + (1.0 - mach**2) * self.slope_shape_squared) ** 0.5
        )

    def pitch(self, pitch_rate, velocity, mach, x_cg, atan=np.arctan):
        """((C_L)_q, (C_M)_q) at pitch rate q [rad/s], airspeed V [m/s] and CG x_cg [m]."""
        arm = self.aerodynamic_center - x_cg
        angle = pitch_rate_angle(pitch_rate, arm, velocity, atan)
        return pitch_damping(self.normal_force_slope(mach), angle, arm, self.reference_length)

    def roll(self, roll_rate, velocity, mach):
        """(C_l)_p at roll rate p [rad/s] (see :func:`roll_damping`); + 0.0 turns −0.0 into 0."""
        return -self.roll_constant * roll_rate / (velocity * (1.0 - mach**2) ** 0.5) + 0.0

    def derivatives(self, mach, x_cg):
        """The rate derivatives at zero rate per non-dimensional rate, q̂ = q·d/(2V) and
        p̂ = p·d/(2V) (the DATCOM, JSBSim and RocketPy form): (∂C_L/∂q̂, ∂C_M/∂q̂, ∂C_l/∂p̂).

        From Eqs 10–14 at small rates: ∂C_L/∂q̂ = 2·C_Nα·x_AC/d, ∂C_M/∂q̂ = 2·C_Nα·(x_AC/d)²
        (positive: restoring; the standard C_mq is its negative) and ∂C_l/∂p̂ = −2·K/(β·d), K the
        roll constant 2π·N·Σ/(S_ref·d). None depends on V.
        """
        arm = (self.aerodynamic_center - x_cg) / self.reference_length
        lift = 2.0 * self.normal_force_slope(mach) * arm
        roll = -2.0 * self.roll_constant / ((1.0 - mach**2) ** 0.5 * self.reference_length)
        return lift, lift * arm, roll


def fin_set_normal_force_slope(
    fin: FinGeometry,
    mach,
    reference_area: float,
    *,
    fin_count_factor: bool = True,
    body_interference: bool = True,
):
    """(C_Nα) of the fin set referenced to `reference_area` (S_ref) [1/rad]; arrays broadcast.

    Paper Eq (11), corrected: the single-fin Diederich slope (OpenRocket techdoc Eq 3.40,
    Barrowman 1966)

        (C_Nα)_1 = 2π·(s²/S_ref) / (1 + √(1 + (β·s²/(A_fin·cos Γ_c))²)),  β = √(1 − M²),

    times (N/2) for the fins that lift in the pitch plane (N ≥ 3 equally spaced fins: Σ sin² = N/2)
    and the body-interference factor 1 + r_t/(s + r_t) (techdoc Eq 3.56). As printed, Eq 11 is
    one fin's slope with neither factor; `fin_count_factor` and `body_interference` switch them
    (both on by default, as docs/damping-formulas.md recommends).
    """
    terms = FinSetDamping.build(
        fin,
        reference_area,
        1.0,
        fin_count_factor=fin_count_factor,
        body_interference=body_interference,
    )
    return terms.normal_force_slope(mach)


def pitch_rate_angle(pitch_rate, arm, velocity, atan=np.arctan):
    """α_q, the fins' induced angle of attack from the pitch rate [rad] (paper Eq (10)).

    α_q = atan(q·x_AC/V), with q in rad/s, x_AC in m and V the airspeed in m/s. Correct as
    printed, except that the paper's inline x_AC repeats the Eq 9 misprint, and its nomenclature
    gives α_q in degrees where Eq 12 needs radians (the slope is per radian). `atan` is
    ``math.atan`` for floats (faster) or ``numpy.arctan`` for arrays.
    """
    return atan(pitch_rate * arm / velocity)


def pitch_damping(normal_force_slope, pitch_rate_angle_rad, arm, reference_length):
    """((C_L)_q, (C_M)_q): the lift and restoring moment of the fins from the pitch rate.

    Paper Eqs (12) and (13): (C_L)_q = (C_Nα)_fins·α_q and (C_M)_q = (x_AC/d)·(C_L)_q, both
    referenced to S_ref (and d); the paper's Eq 11 is referenced to S_ref too, so the print mixes
    no areas once Eq 11 is corrected. (C_M)_q > 0 for a nose-up rate: a restoring moment in the
    project's convention (standard body axes: C_m,q < 0).
    """
    lift = normal_force_slope * pitch_rate_angle_rad
    return lift, arm / reference_length * lift


def roll_damping_sum(fin: FinGeometry) -> float:
    """Σ c(ξ)·ξ²·dξ over one fin, ξ from the body axis [m⁴] (OpenRocket techdoc Eq 3.70).

    Σ = (c_r + c_t)/2·r_t²·s + (c_r + 2c_t)/3·r_t·s² + (c_r + 3c_t)/12·s³. The paper's Eq 14
    prints the bracket without the s of the first term and with /2 for /12 in the third (it
    mixes m³ and m⁴); direct integration of c(ξ) gives the form above. r_t is the body radius at
    the fins, not a "radius at fin tip" as the paper's nomenclature says.
    """
    cr, ct, s, r = fin.root_chord, fin.tip_chord, fin.span, fin.body_radius_at_fins
    return (
        (cr + ct) / 2.0 * r**2 * s
        + (cr + 2.0 * ct) / 3.0 * r * s**2
        + (cr + 3.0 * ct) / 12.0 * s**3
    )


def roll_damping(fin: FinGeometry, roll_rate, velocity, mach, reference_area, reference_length):
    """(C_l)_p, the rolling moment of the fins from the roll rate; it opposes the rate.

    Paper Eq (14), corrected (OpenRocket techdoc Eq 3.69 with Eq 3.70, subsonic):
    (C_l)_p = −(2π/β)·N·p·Σ / (S_ref·d·V), p in rad/s. Besides the bracket (see
    :func:`roll_damping_sum`), the paper normalises by (S_ref/2)·d; referenced to the project's
    S_ref·d the coefficient is half the paper-normalised value, while the moment q·S_ref·d·(C_l)_p
    is the same. The paper's sign is that of the magnitude; here the sign says that the moment
    opposes p.
    """
    terms = FinSetDamping.build(fin, reference_area, reference_length)
    return terms.roll(roll_rate, velocity, mach)
