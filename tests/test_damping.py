"""The damping terms (paper Eqs 7–14, corrected) pinned to the worked example of
docs/damping-formulas.md (its worked example), and to the bundled example's geometry.

Worked example (feet, as the document gives it; the code works in SI, 1 ft = 0.3048 m):
c_r = 0.667, c_t = 0.333 (λ = 0.49925), s = d = 0.5, r_t = 0.25, N = 4, V = 600 ft/s, M = 0.55
(β = √(1 − 0.3025) = 0.83516), x_l − x_CG = 2.5 (here x_l = 3.5, x_CG = 1.0), trailing edge
perpendicular so x_t = c_r − c_t = 0.334, S_ref = 2·A_fin = 0.5 ft², A_ref = πd²/4 = 0.19635 ft²,
p = q = 1 rad/s. Every expected number below is the document's, converted to SI, and is checked
to the digits the document prints (half a unit in the last digit).
"""

from __future__ import annotations

import math
from decimal import Decimal

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tvcaero.aero import damping
from tvcaero.aero.damping import FinGeometry, FinSetDamping
from tvcaero.fit.document import dynamic_block
from tvcaero.settings.config import DampingOptions, Geometry

FT = 0.3048  # m
INCH = 0.0254  # m

# --- the worked example, in SI -------------------------------------------------------------
CR, CT, SPAN, RT, D = 0.667 * FT, 0.333 * FT, 0.5 * FT, 0.25 * FT, 0.5 * FT
X_T = (0.667 - 0.333) * FT  # trailing edge perpendicular: x_t = c_r − c_t = 0.334 ft
X_L, X_CG = 3.5 * FT, 1.0 * FT  # x_l − x_CG = 2.5 ft
V, MACH = 600.0 * FT, 0.55
S_REF = 0.5 * FT**2  # 2·A_fin = 2·(0.667 + 0.333)·0.5/2 ft²
A_REF = math.pi * D**2 / 4.0  # 0.19635 ft²
FIN = FinGeometry(4, CR, CT, SPAN, X_T, RT, X_L)
LAMBDA = 0.333 / 0.667


def agrees(value: float, printed: str, scale: float = 1.0) -> bool:
    """True if `value` (SI) rounds to the document's `printed` number (in its unit; `scale`
    is the SI size of that unit): |value/scale − printed| ≤ half a unit in the last digit."""
    number = Decimal(printed)
    half_unit = 0.5 * 10.0 ** number.as_tuple().exponent
    return abs(value / scale - float(number)) <= half_unit * (1 + 1e-9)


# --- Eq 7: ȳ ---------------------------------------------------------------------------------


def test_mac_spanwise_position_worked_example():
    """ȳ = (s/3)(1 + 2λ)/(1 + λ) = (0.5/3)·1.9985/1.49925 = 0.2222 ft (corrected Eq 7)."""
    y_bar = damping.mac_spanwise_position(SPAN, FIN.taper_ratio)
    assert agrees(y_bar, "0.2222", FT)
    # it lies between s/3 (triangle) and s/2 (rectangle)
    assert SPAN / 3 < y_bar < SPAN / 2


def test_printed_eq7_is_not_implemented():
    """Printed Eq 7, ȳ = s + (1+2λ)/(3(1+λ)), gives 0.9443 ft (> s); the code gives 0.2222."""
    printed = 0.5 + (1 + 2 * LAMBDA) / (3 * (1 + LAMBDA))  # in ft: 0.5 + 0.4443
    assert agrees(printed, "0.9443")
    code_ft = damping.mac_spanwise_position(SPAN, FIN.taper_ratio) / FT
    assert abs(code_ft - printed) > 0.7
    assert code_ft < 0.5 < printed  # the printed value lies outside the fin


# --- Eq 8: c̄ ---------------------------------------------------------------------------------


def test_mean_aerodynamic_chord_worked_example():
    """c̄ = (2c_r/3)(1 + λ + λ²)/(1 + λ) = 0.44467·1.74850/1.49925 = 0.5186 ft (Eq 8)."""
    c_bar = damping.mean_aerodynamic_chord(CR, FIN.taper_ratio)
    assert agrees(c_bar, "0.5186", FT)


def test_mean_aerodynamic_chord_equals_barrowman_quarter_chord_form():
    """c̄/4 = (1/6)(c_r² + c_r c_t + c_t²)/(c_r + c_t) (OR techdoc Eq 3.34, second term)."""
    c_bar = damping.mean_aerodynamic_chord(CR, FIN.taper_ratio)
    assert c_bar / 4 == pytest.approx((CR**2 + CR * CT + CT**2) / (6 * (CR + CT)), rel=1e-14)


# --- Γ_c ---------------------------------------------------------------------------------------


def test_mid_chord_sweep_worked_example():
    """tan Γ_c = (x_t + c_t/2 − c_r/2)/s = (0.334 + 0.1665 − 0.3335)/0.5 = 0.334: 18.47°."""
    sweep = damping.mid_chord_sweep(FIN)
    assert agrees(math.degrees(sweep), "18.47")
    assert math.tan(sweep) == pytest.approx(0.334, rel=1e-12)


# --- Eq 9: x_AC ------------------------------------------------------------------------------


def test_aerodynamic_center_arm_worked_example():
    """x_AC = x_l − x_CG − c_r + ȳ·x_t/s + c̄/4 = 2.5 − 0.667 + 0.14841 + 0.12965 = 2.1111 ft."""
    arm = damping.aerodynamic_center_arm(FIN, X_CG)
    assert agrees(arm, "2.1111", FT)
    # the fin's AC measured from the nose is the same point, x_CG further aft
    assert damping.fin_aerodynamic_center(FIN) == pytest.approx(arm + X_CG, rel=1e-14)


def test_aerodynamic_center_arm_broadcasts_over_cg():
    """x_cg may be an array: x_AC(x_CG) = x_AC(0) − x_CG elementwise."""
    cgs = np.array([[0.5, 1.0], [1.5, 2.0]]) * FT
    arms = damping.aerodynamic_center_arm(FIN, cgs)
    assert arms.shape == (2, 2)
    np.testing.assert_allclose(arms, damping.fin_aerodynamic_center(FIN) - cgs, rtol=1e-14)


def test_printed_eq9_is_not_implemented():
    """Printed Eq 9 (… + ȳ/(c_r − c_t) + …) gives 4.790 ft, 2.628 ft with ȳ corrected; the code
    gives 2.1111 ft."""
    y_printed = 0.5 + (1 + 2 * LAMBDA) / (3 * (1 + LAMBDA))
    y_bar = 0.5 / 3 * (1 + 2 * LAMBDA) / (1 + LAMBDA)
    c_bar = 2 * 0.667 / 3 * (1 + LAMBDA + LAMBDA**2) / (1 + LAMBDA)
    printed = 2.5 - 0.667 + y_printed / (0.667 - 0.333) + c_bar / 4  # ft
    only_eq7_fixed = 2.5 - 0.667 + y_bar / (0.667 - 0.333) + c_bar / 4
    assert agrees(printed, "4.790")
    assert agrees(only_eq7_fixed, "2.628")
    code_ft = damping.aerodynamic_center_arm(FIN, X_CG) / FT
    assert abs(code_ft - printed) > 2.5
    assert abs(code_ft - only_eq7_fixed) > 0.5


# --- Eq 10: α_q ------------------------------------------------------------------------------


def test_pitch_rate_angle_worked_example():
    """α_q = atan(q·x_AC/V) = atan(1·2.1111/600) = 3.518e-3 rad."""
    arm = damping.aerodynamic_center_arm(FIN, X_CG)
    assert agrees(damping.pitch_rate_angle(1.0, arm, V), "3.518e-3")
    assert agrees(damping.pitch_rate_angle(1.0, arm, V, math.atan), "3.518e-3")


def test_printed_eq10_with_printed_arm_is_not_implemented():
    """Eq 10 with the printed x_AC (4.790 ft) gives α_q = 7.98e-3 rad, not the code's 3.518e-3."""
    y_printed = 0.5 + (1 + 2 * LAMBDA) / (3 * (1 + LAMBDA))
    c_bar = 2 * 0.667 / 3 * (1 + LAMBDA + LAMBDA**2) / (1 + LAMBDA)
    printed = math.atan(1.0 * (2.5 - 0.667 + y_printed / 0.334 + c_bar / 4) / 600.0)
    assert agrees(printed, "7.98e-3")
    arm = damping.aerodynamic_center_arm(FIN, X_CG)
    assert damping.pitch_rate_angle(1.0, arm, V) < 0.5 * printed


# --- Eq 11: fin-set normal-force slope -----------------------------------------------------------


def test_normal_force_slope_worked_example():
    """(C_Nα)_fins = (N/2)(1 + τ)·2π(s²/A_ref)/(1 + √(1 + (βs²/(A_fin cos Γ_c))²)) = 9.1465/rad
    referenced to A_ref, i.e. 9.1465·A_ref/S_ref = 3.5918/rad referenced to S_ref."""
    assert agrees(damping.fin_set_normal_force_slope(FIN, MACH, S_REF), "3.5918")
    assert agrees(damping.fin_set_normal_force_slope(FIN, MACH, A_REF), "9.1465")


def test_fin_count_factor_off_divides_slope_by_half_the_fin_count():
    """fin_count_factor=False drops the N/2 = 2 fins that lift in the pitch plane."""
    on = damping.fin_set_normal_force_slope(FIN, MACH, S_REF)
    off = damping.fin_set_normal_force_slope(FIN, MACH, S_REF, fin_count_factor=False)
    assert on / off == pytest.approx(2.0, rel=1e-14)


def test_body_interference_off_divides_slope_by_interference_factor():
    """body_interference=False drops 1 + r_t/(s + r_t) = 1 + 0.25/0.75 = 4/3."""
    on = damping.fin_set_normal_force_slope(FIN, MACH, S_REF)
    off = damping.fin_set_normal_force_slope(FIN, MACH, S_REF, body_interference=False)
    assert on / off == pytest.approx(4.0 / 3.0, rel=1e-14)


def test_printed_eq11_is_the_single_fin_slope_not_the_default():
    """Printed Eq 11, 2π(s²/S_ref)/(1 + √(1 + (s²β/((S_ref/2)cos Γ_c))²)) = 1.3469/rad: one fin,
    no interference. The default slope is (N/2)(1 + τ) = 8/3 times that; only with both
    switches off does the code reduce to the print."""
    beta = math.sqrt(1 - 0.55**2)
    cos_sweep = math.cos(math.atan(0.334))
    printed = (2 * math.pi * (0.25 / 0.5)) / (
        1 + math.sqrt(1 + (0.25 * beta / ((0.5 / 2) * cos_sweep)) ** 2)
    )
    assert agrees(printed, "1.3469")
    default = damping.fin_set_normal_force_slope(FIN, MACH, S_REF)
    assert default == pytest.approx(printed * 8 / 3, rel=1e-12)
    bare = damping.fin_set_normal_force_slope(
        FIN, MACH, S_REF, fin_count_factor=False, body_interference=False
    )
    assert bare == pytest.approx(printed, rel=1e-12)


def test_normal_force_slope_broadcasts_over_mach():
    """An array of Mach numbers gives the scalar values elementwise."""
    machs = np.array([0.0, 0.3, 0.55, 0.9])
    slopes = damping.fin_set_normal_force_slope(FIN, machs, S_REF)
    expected = [damping.fin_set_normal_force_slope(FIN, float(m), S_REF) for m in machs]
    np.testing.assert_allclose(slopes, expected, rtol=1e-14)
    assert np.all(np.diff(slopes) > 0)  # compressibility raises the slope


# --- Eqs 12–13: pitch damping --------------------------------------------------------------------


def _pitch_terms(q: float = 1.0):
    arm = damping.aerodynamic_center_arm(FIN, X_CG)
    slope = damping.fin_set_normal_force_slope(FIN, MACH, S_REF)
    return damping.pitch_damping(slope, damping.pitch_rate_angle(q, arm, V), arm, D)


def test_pitch_damping_worked_example():
    """(C_L)_q = 3.5918·3.518e-3 = 0.012637; (C_M)_q = (x_AC/d)(C_L)_q = 4.2222·0.012637 =
    +0.05336 at q = 1 rad/s (S_ref·d, restoring positive)."""
    lift, moment = _pitch_terms(1.0)
    assert lift == pytest.approx(3.5918 * 3.518e-3, rel=2e-4)
    assert agrees(moment, "0.05336")
    assert moment > 0  # nose-up rate: restoring (nose-down) moment, positive in the project


def test_pitch_damping_derivative_worked_example():
    """∂C_M/∂q̂ with q̂ = q d/(2V): 2(C_Nα)_fins(x_AC/d)² = 2·3.5918·4.2222² = +128.06."""
    q = 1e-3  # small enough that atan is linear to 1e-12
    _, moment = _pitch_terms(q)
    assert agrees(moment / (q * D / (2 * V)), "128.06")
    _, at_one = _pitch_terms(1.0)
    assert agrees(at_one / (1.0 * D / (2 * V)), "128.06")


def test_printed_eq13_is_not_implemented():
    """Printed chain (Eqs 9–13 as printed: x_AC 4.790 ft, α_q 7.98e-3, slope 1.3469) gives
    (C_M)_q = (4.790/0.5)·1.3469·7.98e-3 = 0.1030, about twice the code's 0.05336."""
    y_printed = 0.5 + (1 + 2 * LAMBDA) / (3 * (1 + LAMBDA))
    c_bar = 2 * 0.667 / 3 * (1 + LAMBDA + LAMBDA**2) / (1 + LAMBDA)
    arm = 2.5 - 0.667 + y_printed / 0.334 + c_bar / 4
    beta = math.sqrt(1 - 0.55**2)
    slope = math.pi / (1 + math.sqrt(1 + (beta / math.cos(math.atan(0.334))) ** 2))
    printed = arm / 0.5 * slope * math.atan(arm / 600.0)
    assert agrees(printed, "0.1030")
    _, moment = _pitch_terms(1.0)
    assert abs(moment - printed) > 0.04


# --- Eq 14: roll damping ---------------------------------------------------------------------


def test_roll_damping_sum_worked_example():
    """Σ = (c_r+c_t)/2·r_t²·s + (c_r+2c_t)/3·r_t·s² + (c_r+3c_t)/12·s³
    = 0.5·0.0625·0.5 + 0.44433·0.25·0.25 + 0.13883·0.125 = 0.060750 ft⁴."""
    assert agrees(damping.roll_damping_sum(FIN), "0.060750", FT**4)


def test_roll_damping_worked_example():
    """C_l = −(2π/β)·N·p·Σ/(S_ref·d·V) = −25.1327·0.060750/(0.25·600·0.83516) = −0.01219 at
    p = 1 rad/s (S_ref·d); −0.03104 referenced to A_ref·d."""
    coefficient = damping.roll_damping(FIN, 1.0, V, MACH, S_REF, D)
    assert coefficient < 0  # opposes p > 0
    assert agrees(-coefficient, "0.01219")
    assert agrees(-damping.roll_damping(FIN, 1.0, V, MACH, A_REF, D), "0.03104")


def test_roll_damping_is_half_the_paper_normalisation():
    """The paper divides by (S_ref/2)·d: 0.02438; the project's S_ref·d value is half of it,
    and the dimensional moment q̄·S_ref·d·C_l is the same either way."""
    project = damping.roll_damping(FIN, 1.0, V, MACH, S_REF, D)
    paper = damping.roll_damping(FIN, 1.0, V, MACH, S_REF / 2, D)
    assert agrees(-paper, "0.02438")
    assert project == pytest.approx(paper / 2, rel=1e-14)
    assert project * S_REF * D == pytest.approx(paper * (S_REF / 2) * D, rel=1e-14)


def test_roll_damping_derivative_worked_example():
    """C_lp = C_l/(p d/(2V)) = −0.012188/(0.5/1200) = −29.25 per p̂ (S_ref·d)."""
    coefficient = damping.roll_damping(FIN, 1.0, V, MACH, S_REF, D)
    assert agrees(coefficient / (1.0 * D / (2 * V)), "-29.25")


def test_printed_eq14_is_not_implemented():
    """Printed bracket (c_r+c_t)/2·r_t² + (c_r+2c_t)/3·r_t·s² + (c_r+3c_t)/2·s³ = 0.16315 (mixes
    ft³ and ft⁴); with the printed prefactor 2πpN/((S_ref/2)dVβ) it gives 0.06546, not 0.01219."""
    bracket = 1.0 / 2 * 0.25**2 + 1.333 / 3 * 0.25 * 0.5**2 + 1.666 / 2 * 0.5**3
    assert agrees(bracket, "0.16315")
    beta = math.sqrt(1 - 0.55**2)
    printed = 2 * math.pi * 1.0 * 4 / ((0.5 / 2) * 0.5 * 600 * beta) * bracket
    assert agrees(printed, "0.06546")
    assert abs(damping.roll_damping_sum(FIN) / FT**4 - bracket) > 0.1
    assert abs(damping.roll_damping(FIN, 1.0, V, MACH, S_REF, D) + printed) > 0.05


# --- the cached terms equal the module functions -----------------------------------------------


def test_fin_set_damping_matches_module_functions():
    """FinSetDamping.pitch/roll (the evaluator's path) give the functions' values."""
    terms = FinSetDamping.build(FIN, S_REF, D)
    lift, moment = terms.pitch(1.0, V, MACH, X_CG, math.atan)
    expected_lift, expected_moment = _pitch_terms(1.0)
    assert lift == pytest.approx(expected_lift, rel=1e-14)
    assert moment == pytest.approx(expected_moment, rel=1e-14)
    assert terms.normal_force_slope(MACH) == pytest.approx(
        damping.fin_set_normal_force_slope(FIN, MACH, S_REF), rel=1e-14
    )
    assert terms.roll(1.0, V, MACH) == pytest.approx(
        damping.roll_damping(FIN, 1.0, V, MACH, S_REF, D), rel=1e-14
    )


def test_zero_roll_rate_gives_positive_zero():
    """p = 0 gives exactly +0.0 (no −0.0 in printed tables)."""
    value = damping.roll_damping(FIN, 0.0, V, MACH, S_REF, D)
    assert value == 0.0 and math.copysign(1.0, value) == 1.0


# --- the bundled example's geometry --------------------------------------------------------------

#: fits/coefficients.json's geometry (config.yaml): 4 fins, c_r 8 in, c_t 4 in, s 6 in,
#: x_t 4 in, r_t 3 in, x_l 96 in, CG 60 in; S_ref = 72 in², d = 6 in.
EXAMPLE = FinGeometry(4, 8 * INCH, 4 * INCH, 6 * INCH, 4 * INCH, 3 * INCH, 96 * INCH)
EXAMPLE_CG = 60 * INCH


def test_example_geometry_by_hand():
    """λ = 0.5: ȳ = (6/3)·2/1.5 = 2.6667 in; c̄ = (16/3)·1.75/1.5 = 6.2222 in;
    x_AC = 96 − 8 + 2.6667·4/6 + 6.2222/4 − 60 = 31.333 in; Σ = 324 + 576 + 360 = 1260 in⁴."""
    assert agrees(damping.mac_spanwise_position(EXAMPLE.span, EXAMPLE.taper_ratio), "2.6667", INCH)
    assert agrees(damping.mean_aerodynamic_chord(EXAMPLE.root_chord, 0.5), "6.2222", INCH)
    assert agrees(damping.aerodynamic_center_arm(EXAMPLE, EXAMPLE_CG), "31.333", INCH)
    assert damping.roll_damping_sum(EXAMPLE) == pytest.approx(1260 * INCH**4, rel=1e-12)
    # tan Γ_c = (4 + 2 − 4)/6 = 1/3
    assert math.tan(damping.mid_chord_sweep(EXAMPLE)) == pytest.approx(1 / 3, rel=1e-12)


def test_dynamic_block_derived_values_by_hand():
    """document.dynamic_block writes the hand values above into the JSON's derived block."""
    fins = FinGeometry(4, 8 * INCH, 4 * INCH, 6 * INCH, 4 * INCH, 3 * INCH, 96 * INCH)
    geometry = Geometry(fins=fins, nose_tip=(0.0, 0.0, 0.0), cg_from_nose=60 * INCH)
    block = dynamic_block(geometry, DampingOptions(fin_count_factor=True, body_interference=True))
    derived = {k: v["value"] for k, v in block["derived"].items()}
    assert derived["taper_ratio"] == 0.5
    assert derived["fin_area"] == pytest.approx(36 * INCH**2, rel=1e-12)
    assert derived["mac_spanwise_position"] == pytest.approx(8 / 3 * INCH, rel=1e-12)
    assert derived["mean_aerodynamic_chord"] == pytest.approx(56 / 9 * INCH, rel=1e-12)
    assert derived["aerodynamic_center_arm"] == pytest.approx(94 / 3 * INCH, rel=1e-12)
    assert derived["mid_chord_sweep"] == pytest.approx(math.degrees(math.atan(1 / 3)), rel=1e-12)
    assert derived["roll_damping_sum"] == pytest.approx(1260 * INCH**4, rel=1e-12)
    assert block["geometry"]["fin_count"] == 4
    assert block["options"] == {"fin_count_factor": True, "body_interference": True}


# --- properties --------------------------------------------------------------------------------

_TERMS = FinSetDamping.build(FIN, S_REF, D)
_AC = damping.fin_aerodynamic_center(FIN)
rates = st.floats(-50.0, 50.0, allow_nan=False).filter(lambda x: abs(x) > 1e-6)
speeds = st.floats(10.0, 400.0)
machs = st.floats(0.0, 0.95)


@settings(max_examples=60, deadline=None)
@given(p=rates, velocity=speeds, mach=machs)
def test_roll_damping_opposes_and_is_odd_and_linear(p, velocity, mach):
    """sign(C_l) = −sign(p); C_l(−p) = −C_l(p); C_l(2p) = 2·C_l(p)."""
    value = _TERMS.roll(p, velocity, mach)
    assert math.copysign(1.0, value) == -math.copysign(1.0, p)
    assert _TERMS.roll(-p, velocity, mach) == pytest.approx(-value, rel=1e-15)
    assert _TERMS.roll(2 * p, velocity, mach) == pytest.approx(2 * value, rel=1e-14)


@settings(max_examples=60, deadline=None)
@given(
    q=rates,
    velocity=speeds,
    mach=machs,
    cg_ahead=st.floats(0.05, 3.0),
)
def test_pitch_damping_restores_and_is_odd(q, velocity, mach, cg_ahead):
    """With the CG ahead of the fins' AC: sign((C_M)_q) = sign(q) (restoring in the project's
    sign), (C_L)_q has the sign of q, and both are odd in q."""
    x_cg = _AC - cg_ahead
    lift, moment = _TERMS.pitch(q, velocity, mach, x_cg, math.atan)
    assert math.copysign(1.0, moment) == math.copysign(1.0, q)
    assert math.copysign(1.0, lift) == math.copysign(1.0, q)
    lift_neg, moment_neg = _TERMS.pitch(-q, velocity, mach, x_cg, math.atan)
    assert lift_neg == pytest.approx(-lift, rel=1e-15)
    assert moment_neg == pytest.approx(-moment, rel=1e-15)
