"""Reduction of Fluent tables to lift, drag, pitching moment and their coefficients.

Every expected value is computed by hand here (the arithmetic is in the comments), never copied
from what the code prints. Inputs are written with
:func:`tvcaero.example.fluent_format.format_table`, whose layout the parser tests pin to the
genuine Fluent samples byte for byte.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from conftest import committed_bytes, committed_files, recorded_versions_installed
from tvcaero.cases.manifest import read_manifest
from tvcaero.cases.readers.fluent_tables import parse_blocks, read_blocks
from tvcaero.cases.readers.record import CaseLoads, Load
from tvcaero.cases.reduce import FlightState, in_plane_force, reduce_case, wind_axes
from tvcaero.errors import ReductionError
from tvcaero.example.fluent_format import force_title, format_table, moment_title
from tvcaero.example.table2 import example_cases, write_example
from tvcaero.settings.config import Frame, Reference, load_settings
from tvcaero.settings.params import from_plain

ROOT = Path(__file__).resolve().parent.parent
SAMPLES = ROOT / "tests" / "data" / "fluent-samples"
AIRFOIL = SAMPLES / "transcript-excerpt-fluent2022R2-adipatel28-airfoil-forces.txt"

X, Y, Z = np.eye(3)
#: The example's export frame: flow along +x at α = 0, lift along +z; pitch axis x × z = −y.
FRAME_XZ = Frame((1.0, 0.0, 0.0), (0.0, 0.0, 1.0))
#: The airfoil transcript's frame: flow along +x, lift along +y; pitch axis x × y = +z.
FRAME_XY = Frame((1.0, 0.0, 0.0), (0.0, 1.0, 0.0))
UNIT_REFERENCE = {"area": 1.0, "length": 1.0, "moment_center": (0.0, 0.0, 0.0)}
LBF = 4.4482216152605  # N
FT = 0.3048  # m


# --- writing tables -------------------------------------------------------------------------


def _cells(total):
    """Six cells whose Total is `total`: 90 % pressure, 10 % viscous, dummy coefficients."""
    if np.ndim(total) == 0:
        total = float(total)
        return [0.9 * total, 0.1 * total, total, 0.0, 0.0, 0.0]
    total = [float(t) for t in total]
    zero = [0.0, 0.0, 0.0]
    return [[0.9 * t for t in total], [0.1 * t for t in total], total, zero, zero, zero]


def _table(title: str, unit: str, total) -> str:
    """A one-zone table (the zone row and the Net row both carry `total`)."""
    cells = _cells(total)
    return format_table(title, unit, [("rocket_wall", cells), ("Net", cells)])


def force_vector(force, unit: str = "n") -> str:
    return _table(force_title(), unit, force)


def force_along(direction, value: float, unit: str = "n") -> str:
    return _table(force_title(direction), unit, value)


def moment_vector(center, moment, unit: str = "n-m") -> str:
    return _table(moment_title(center), unit, moment)


def moment_about(center, axis, value: float, unit: str = "n-m") -> str:
    return _table(moment_title(center, axis), unit, value)


def blocks(*tables: str) -> list[Load]:
    """The loads of the tables' text, as the Fluent table reader gives them."""
    return loads_of(parse_blocks("\n".join(tables)))


def loads_of(tables) -> list[Load]:
    return [table.load for table in tables]


def state(alpha_deg: float = 0.0, mach: float = 0.5) -> FlightState:
    return FlightState(alpha_deg, mach, 101325.0, 288.15, 1.4, 287.05)


def reduce(tables, alpha_deg=0.0, *, half_domain=False, frame=FRAME_XZ, reference=None, mach=0.5):
    """Reduce the loads `tables`; `reference` is plain (a dict of Reference's fields)."""
    return reduce_case(
        CaseLoads(tuple(tables), half_domain),
        state(alpha_deg, mach),
        frame=frame,
        reference=from_plain(Reference, UNIT_REFERENCE if reference is None else reference),
    )


def printed(vector) -> np.ndarray:
    """A vector as Fluent echoes it in a title (``%g``, 6 significant digits)."""
    return np.array([float("%g" % v) for v in vector])  # noqa: UP031


# --- wind axes ------------------------------------------------------------------------------


@pytest.mark.parametrize("frame", [FRAME_XZ, FRAME_XY, Frame((0, 0, -1), (1, 0, 0))])
def test_wind_axes_at_zero_alpha_are_the_frame(frame):
    """At α = 0 drag is along freestream_at_zero_alpha and lift along lift_at_zero_alpha."""
    u, lift = wind_axes(frame, 0.0)
    np.testing.assert_allclose(u, frame.freestream, atol=1e-15)
    np.testing.assert_allclose(lift, frame.lift, atol=1e-15)


def test_wind_axes_at_ninety_degrees():
    """At α = 90° the flow points along e_L and the lift along −e_∞ (u = e_L, l = −e_∞)."""
    u, lift = wind_axes(FRAME_XZ, 90.0)
    np.testing.assert_allclose(u, [0, 0, 1], atol=1e-15)
    np.testing.assert_allclose(lift, [-1, 0, 0], atol=1e-15)


def test_wind_axes_at_thirty_degrees():
    """Positive α tilts the flow toward the lift direction: u = (cos 30°, 0, sin 30°)."""
    u, lift = wind_axes(FRAME_XZ, 30.0)
    # cos 30° = √3/2 = 0.8660254..., sin 30° = 0.5
    np.testing.assert_allclose(u, [math.sqrt(3) / 2, 0, 0.5], atol=1e-15)
    np.testing.assert_allclose(lift, [-0.5, 0, math.sqrt(3) / 2], atol=1e-15)


def test_zero_alpha_lift_and_drag_are_the_frame_components():
    """At α = 0 the drag is F·e_∞ and the lift F·e_L; the side force plays no part."""
    result = reduce(
        blocks(force_vector([120.0, 7.0, 3400.0]), moment_about([0, 0, 0], [0, -1, 0], 0))
    )
    assert result.drag == pytest.approx(120.0, rel=1e-12)
    assert result.lift == pytest.approx(3400.0, rel=1e-12)


def test_airfoil_transcript_in_plane_force_lift_and_drag():
    """The genuine Fluent 2022 R2 transcript (α = 4°, flow +x, lift +y) gives Fluent's own lift.

    Net Total (-193.77163, 4019.3729, 0) N; Fluent's table along (-0.0697564, 0.997564, 0),
    which is l = (−sin 4°, cos 4°, 0) typed to 6 digits, gives 4023.0988 N.
    """
    tables = loads_of(read_blocks(AIRFOIL))
    assert [(b.kind, b.form) for b in tables] == [("force", "vector"), ("force", "scalar")] * 2
    force, used = in_plane_force(tables, FRAME_XY)
    assert len(used) == 4
    np.testing.assert_allclose(force, [-193.77163, 4019.3729, 0], rtol=1e-7, atol=1e-9)
    u, lift_axis = wind_axes(FRAME_XY, 4.0)
    # sin 4° = 0.06975647374, cos 4° = 0.99756405026
    # L = 193.77163·0.06975647374 + 4019.3729·0.99756405026 = 13.516826 + 4009.581910
    #   = 4023.098735, Fluent's 4023.0988 to 1.6e-8
    assert float(force @ lift_axis) == pytest.approx(4023.0988, rel=1e-6)
    # D = −193.77163·0.99756405026 + 4019.3729·0.06975647374 = −193.299612 + 280.377280
    #   = 87.077668 N. Fluent's drag table (87.077385) is along (0.997564, 0.0697564), sin 4°
    #   typed to 6 digits: 4019.37·(0.06975647 − 0.0697564) = 3.0e-4 N lower, 3.3e-6 relative.
    assert float(force @ u) == pytest.approx(87.077668, rel=1e-7)
    assert float(force @ u) == pytest.approx(87.077385, rel=5e-6)


def test_airfoil_transcript_reduce_case():
    """reduce_case on the transcript (plus a moment table about the pitch axis +z) gives
    L = 4023.0988 N, D ≈ 87.077385 N and C_L = L/(q S)."""
    moment = moment_about([0.25, 0, 0], [0, 0, 1], 12.5)
    tables = loads_of(read_blocks(AIRFOIL) + parse_blocks(moment))
    reference = {"area": 0.5, "length": 1.0, "moment_center": (0.25, 0.0, 0.0)}
    result = reduce(tables, 4.0, frame=FRAME_XY, reference=reference)
    assert result.lift == pytest.approx(4023.0988, rel=1e-6)
    assert result.drag == pytest.approx(87.077385, rel=5e-6)
    # q = ½·1.4·101325·0.5² = 17731.875 Pa; C_L = 4023.0988 / (17731.875·0.5) = 0.45375...
    lift_coefficient = result.CL
    assert lift_coefficient == pytest.approx(4023.0988 / (17731.875 * 0.5), rel=1e-6)
    assert result.pitching_moment == pytest.approx(12.5, rel=1e-12)  # about +z at the centre


# --- force from direction tables only -------------------------------------------------------


def test_two_direction_tables_give_the_in_plane_force():
    """Tables along x and z alone determine the in-plane force (150, 0, 2500) N."""
    tables = blocks(force_along([1, 0, 0], 150.0), force_along([0, 0, 1], 2500.0))
    force, used = in_plane_force(tables, FRAME_XZ)
    np.testing.assert_allclose(force, [150.0, 0.0, 2500.0], rtol=1e-12, atol=1e-9)
    assert len(used) == 2
    result = reduce(tables + blocks(moment_about([0, 0, 0], [0, -1, 0], 0.0)))
    assert (result.drag, result.lift) == pytest.approx((150.0, 2500.0), rel=1e-12)


def test_redundant_consistent_direction_table_is_accepted():
    """A third table along (0.6, 0, 0.8) that agrees, 0.6·150 + 0.8·2500 = 90 + 2000 = 2090 N,
    is used and changes nothing."""
    tables = blocks(
        force_along([1, 0, 0], 150.0),
        force_along([0, 0, 1], 2500.0),
        force_along([0.6, 0, 0.8], 2090.0),
    )
    force, used = in_plane_force(tables, FRAME_XZ)
    np.testing.assert_allclose(force, [150.0, 0.0, 2500.0], rtol=1e-12, atol=1e-9)
    assert len(used) == 3


def test_inconsistent_direction_table_raises():
    """A third table 0.5 % off (2100.45 N instead of 2090 N) cannot come from the same solution."""
    tables = blocks(
        force_along([1, 0, 0], 150.0),
        force_along([0, 0, 1], 2500.0),
        force_along([0.6, 0, 0.8], 2090.0 * 1.005),
    )
    with pytest.raises(ReductionError, match="force tables disagree"):
        in_plane_force(tables, FRAME_XZ)


def test_one_direction_table_cannot_give_lift_and_drag():
    """Only a drag table: the error names the missing lift direction and what was found."""
    tables = blocks(force_along([1, 0, 0], 150.0), moment_about([0, 0, 0], [0, -1, 0], 0.0))
    with pytest.raises(ReductionError) as info:
        reduce(tables)
    message = str(info.value)
    assert "lift at α = 0 direction [0.0, 0.0, 1.0]" in message
    assert "a force table with direction [1.0, 0.0, 0.0] (<text>, line 1)" in message


def test_direction_tables_out_of_the_plane_do_not_count():
    """Tables along x and y (the symmetry-plane normal) still leave the lift undetermined."""
    tables = blocks(force_along([1, 0, 0], 150.0), force_along([0, 1, 0], -900.0))
    with pytest.raises(ReductionError, match=r"lift at α = 0 direction \[0.0, 0.0, 1.0\]"):
        in_plane_force(tables, FRAME_XZ)


def test_non_unit_direction_vector_raises():
    """A table along (1, 0, 1) (length √2 = 1.41421) is ambiguous and refused."""
    tables = blocks(force_along([1, 0, 0], 150.0), force_along([1, 0, 1], 2650.0))
    with pytest.raises(ReductionError, match=r"not a unit vector \(length 1.41421\)"):
        in_plane_force(tables, FRAME_XZ)


def test_no_force_table_raises():
    """A file with only moment tables has no force to reduce."""
    with pytest.raises(ReductionError, match="no force table"):
        reduce(blocks(moment_about([0, 0, 0], [0, -1, 0], 5.0)))


# --- half domain ----------------------------------------------------------------------------


def test_half_domain_doubles_in_plane_force_and_pitching_moment():
    """With half_domain the full rocket carries twice the half model's D, L and M."""
    tables = blocks(
        force_vector([80.0, -300.0, 1100.0]),
        moment_about([0, 0, 0], [0, -1, 0], 45.0),
    )
    half = reduce(tables, half_domain=True)
    full = reduce(tables, half_domain=False)
    # D = 2·80 = 160 N, L = 2·1100 = 2200 N, M = 2·45 = 90 N·m
    assert (half.drag, half.lift, half.pitching_moment) == pytest.approx((160, 2200, 90), rel=1e-12)
    assert (full.drag, full.lift, full.pitching_moment) == pytest.approx((80, 1100, 45), rel=1e-12)
    assert pytest.approx((2 * full.CL, 2 * full.CD, 2 * full.CM)) == (half.CL, half.CD, half.CM)


def test_half_domain_drops_out_of_plane_force_and_roll_yaw():
    """The side force and the roll and yaw moments of the half model do not enter L, D, M."""

    def loads(side, roll, yaw):
        tables = blocks(
            force_vector([80.0, side, 1100.0]),
            moment_vector([0.3, 0.1, -0.05], [roll, -45.0, yaw]),
        )
        reference = {"area": 1.0, "length": 1.0, "moment_center": (1.0, 0.0, 0.0)}
        result = reduce(tables, 3.0, half_domain=True, reference=reference)
        return result.drag, result.lift, result.pitching_moment

    base = loads(0.0, 0.0, 0.0)
    assert loads(-987.0, 12.0, -340.0) == pytest.approx(base, rel=1e-12)
    assert loads(5000.0, -75.0, 3.0) == pytest.approx(base, rel=1e-12)


# --- pitching moment ------------------------------------------------------------------------


def test_pitch_axis_is_freestream_cross_lift():
    """For flow along x and lift along z the pitch axis is x × z = −y."""
    np.testing.assert_array_equal(Frame((1.0, 0.0, 0.0), (0.0, 0.0, 1.0)).pitch_axis, [0, -1, 0])
    np.testing.assert_array_equal(Frame((1.0, 0.0, 0.0), (0.0, 1.0, 0.0)).pitch_axis, [0, 0, 1])


FORCE = force_vector([100.0, 0.0, 1000.0])


@pytest.mark.parametrize(
    ("moment_table", "expected"),
    [
        (moment_about([0, 0, 0], [0, 1, 0], 40.0), -40.0),  # about +y = −a: sign flipped
        (moment_about([0, 0, 0], [0, -1, 0], 40.0), 40.0),  # about −y = a: as printed
        (moment_vector([0, 0, 0], [3.0, -40.0, 5.0]), 40.0),  # (3, −40, 5)·(0, −1, 0) = 40
    ],
    ids=["about+y", "about-y", "vector"],
)
def test_pitching_moment_sign(moment_table, expected):
    """M is the moment about a = freestream × lift, whichever table gives it."""
    assert reduce(blocks(FORCE, moment_table)).pitching_moment == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("form", ["scalar", "vector"])
def test_moment_transfer_to_reference_center(form):
    """M_P = M_c + (c − P) × F, about a = −y.

    c = (0.5, 0, 0.2), P = (1.5, 0, 0), F = (100, 0, 1000) N, M_c·a = 50 N·m.
    c − P = (−1, 0, 0.2); (c − P) × F = (0·1000 − 0.2·0, 0.2·100 − (−1)·1000, −1·0 − 0·100)
          = (0, 1020, 0); its component along a = −y is −1020.
    M_P = 50 − 1020 = −970 N·m (lift 1 m ahead of P pitches the nose up: negative).
    """
    center = [0.5, 0, 0.2]
    table = (
        moment_about(center, [0, -1, 0], 50.0)
        if form == "scalar"
        else moment_vector(center, [7.0, -50.0, -2.0])
    )
    reference = {"area": 1.0, "length": 1.0, "moment_center": (1.5, 0.0, 0.0)}
    result = reduce(blocks(FORCE, table), reference=reference)
    assert result.pitching_moment == pytest.approx(-970.0, rel=1e-12)


def test_moment_tables_at_two_centres_agree():
    """A table at the nose and one at P = (1.5, 0, 0) of the same solution are both used.

    F = (100, 0, 1000) N; about the nose M_0·a = M_P + (P − 0) × F·a; (1.5, 0, 0) × (100, 0, 1000)
    = (0, −1500, 0), along a = −y: +1500; with M_P = −300: M_0 = 1200 N·m.
    """
    reference = {"area": 1.0, "length": 1.0, "moment_center": (1.5, 0.0, 0.0)}
    tables = blocks(
        FORCE,
        moment_about([0, 0, 0], [0, -1, 0], 1200.0),
        moment_about([1.5, 0, 0], [0, 1, 0], 300.0),
    )
    result = reduce(tables, reference=reference)
    assert result.pitching_moment == pytest.approx(-300.0, rel=1e-12)
    assert len(result.tables_used) == 3


def test_inconsistent_moment_tables_raise():
    """The same two tables with the nose moment 1 % off (1212 instead of 1200) are refused."""
    reference = {"area": 1.0, "length": 1.0, "moment_center": (1.5, 0.0, 0.0)}
    tables = blocks(
        FORCE,
        moment_about([0, 0, 0], [0, -1, 0], 1212.0),
        moment_about([1.5, 0, 0], [0, 1, 0], 300.0),
    )
    with pytest.raises(ReductionError, match="moment tables disagree"):
        reduce(tables, reference=reference)


def test_moment_tables_at_two_centres_agree_near_zero_pitching_moment():
    """Honest tables at two centres are accepted when M_P is small (a CG near the centre of
    pressure): the agreement must be judged against the size of the table values, not of M_P.

    F = (100, 0, 1234.5678) N, P = (1.5, 0, 0), M_P = 0.00123 N·m. About the nose:
    M_0 = M_P + 1.5·1234.5678 = 0.00123 + 1851.8517 = 1851.85293 N·m, which Fluent prints to 8
    digits as 1851.8529: 3e-5 N·m of rounding, 1.6e-8 of the table value, exactly what an
    honest export carries. The reduction compares that 3e-5 with 1e-5·|M_P| ≈ 1.2e-8 and
    reports the tables as coming from different solutions.
    """
    m_nose = 0.00123 + 1.5 * 1234.5678
    tables = blocks(
        force_vector([100.0, 0.0, 1234.5678]),
        moment_about([0, 0, 0], [0, -1, 0], m_nose),
        moment_about([1.5, 0, 0], [0, -1, 0], 0.00123),
    )
    reference = {"area": 1.0, "length": 1.0, "moment_center": (1.5, 0.0, 0.0)}
    result = reduce(tables, reference=reference)
    assert result.pitching_moment == pytest.approx(0.00123, abs=1e-4)


def test_moment_table_about_unusable_axis_raises():
    """A roll moment (about x) cannot give the pitching moment; the error says what was found."""
    with pytest.raises(ReductionError) as info:
        reduce(blocks(FORCE, moment_about([0, 0, 0], [1, 0, 0], 40.0)))
    message = str(info.value)
    assert "no moment table about the pitch axis ±[0.0, -1.0, 0.0]" in message
    assert "a moment table with axis [1.0, 0.0, 0.0]" in message


def test_no_moment_table_raises():
    """Force tables alone give no pitching moment."""
    with pytest.raises(ReductionError, match="no moment table at all"):
        reduce(blocks(FORCE))


def test_moment_center_and_value_in_the_table_unit():
    """A ``Moments (lbf-ft)`` table: centre (1 0 0) ft = 0.3048 m; values × 4.4482216·0.3048.

    Forces in N: F = (0, 0, 200). Table about +y at c = (0.3048, 0, 0) m: 10 lbf·ft
    = 10·4.4482216152605·0.3048 = 13.558179 N·m, about a = −y: −13.558179 N·m.
    Transfer to P = 0: (c − P) × F = (0.3048, 0, 0) × (0, 0, 200) = (0, −60.96, 0), along −y
    +60.96. M_P = −13.558179 + 60.96 = 47.401821 N·m.
    """
    table = moment_about([1, 0, 0], [0, 1, 0], 10.0, unit="lbf-ft")
    assert "Moments (lbf-ft)" in table.splitlines()[1]
    moment = loads_of(parse_blocks(table))
    assert moment[0].center == pytest.approx((FT, 0.0, 0.0), rel=1e-12)
    assert moment[0].total == pytest.approx((10 * LBF * FT,), rel=1e-12)
    result = reduce(blocks(force_vector([0.0, 0.0, 200.0])) + moment)
    assert result.pitching_moment == pytest.approx(-10 * LBF * FT + FT * 200.0, rel=1e-12)
    assert result.pitching_moment == pytest.approx(47.401821, rel=1e-7)


def test_force_table_in_lbf():
    """A ``Forces (lbf)`` table is converted: 100 lbf lift = 444.82216 N."""
    tables = blocks(
        force_vector([10.0, 0.0, 100.0], unit="lbf"), moment_about([0, 0, 0], [0, -1, 0], 0.0)
    )
    result = reduce(tables)
    assert result.lift == pytest.approx(100 * LBF, rel=1e-12)
    assert result.drag == pytest.approx(10 * LBF, rel=1e-12)


# --- coefficients ---------------------------------------------------------------------------


def test_flight_state_derived_quantities():
    """q = ½γpM² = ½·1.4·101325·0.25 = 17731.875 Pa; ρ = p/(RT); V = M·√(γRT)."""
    s = state(2.0, 0.5)
    assert s.dynamic_pressure == pytest.approx(17731.875, rel=1e-14)
    # R·T = 287.05·288.15 = 82713.4575; ρ = 101325 / 82713.4575 = 1.2250123 kg/m³
    assert s.density == pytest.approx(101325 / 82713.4575, rel=1e-14)
    assert s.density == pytest.approx(1.2250123, rel=1e-7)
    # γ·R·T = 1.4·82713.4575 = 115798.8405; V = 0.5·√115798.8405 = 0.5·340.29229 = 170.14614 m/s
    assert s.velocity == pytest.approx(0.5 * math.sqrt(115798.8405), rel=1e-14)
    assert s.velocity == pytest.approx(170.14614, rel=1e-7)
    # q is also ½ρV² for a perfect gas
    assert 0.5 * s.density * s.velocity**2 == pytest.approx(17731.875, rel=1e-12)


def test_coefficients_normalisation():
    """C_L = L/(q S), C_D = D/(q S), C_M = M/(q S d) with the case's q, S and d."""
    tables = blocks(force_vector([300.0, 0.0, 2000.0]), moment_about([0, 0, 0], [0, -1, 0], 150.0))
    reference = {"area": 0.04, "length": 0.15, "moment_center": (0.0, 0.0, 0.0)}
    result = reduce(tables, reference=reference, mach=0.6)
    # q = ½·1.4·101325·0.36 = 25533.9 Pa; q S = 1021.356 N; q S d = 153.2034 N·m
    assert result.dynamic_pressure == pytest.approx(25533.9, rel=1e-14)
    coefficients = (result.CL, result.CD, result.CM)
    assert coefficients == pytest.approx(
        (2000 / 1021.356, 300 / 1021.356, 150 / 153.2034), rel=1e-12
    )
    assert result.density == pytest.approx(101325 / 82713.4575, rel=1e-14)
    assert result.velocity == pytest.approx(0.6 * math.sqrt(115798.8405), rel=1e-14)


# --- the bundled example --------------------------------------------------------------------


@pytest.fixture(scope="module")
def example_settings():
    return load_settings(yaml.safe_load((ROOT / "config.yaml").read_text()))


def test_example_settings_match_the_example_geometry(example_settings):
    """config.yaml states the example's geometry: 0.5 ft² = 72 in², 0.5 ft = 6 in, 5 ft = 60 in."""
    reference = example_settings.reference
    assert reference.area == pytest.approx(72 * 0.0254**2, rel=1e-12)
    assert reference.length == pytest.approx(6 * 0.0254, rel=1e-12)
    assert reference.moment_center == pytest.approx((60 * 0.0254, 0.0, 0.0), rel=1e-12)
    assert example_settings.half_domain is True


def test_example_exports_reduce_to_the_coefficients_put_in(example_settings):
    """Every bundled export reduces to the C_L, C_D, C_M example_cases() wrote into it."""
    cases = read_manifest(ROOT / example_settings.manifest)
    expected = {c.file: c for c in example_cases()}
    assert sorted(c.file for c in cases) == sorted(expected)
    fs = example_settings.freestream
    for case in cases:
        flight = FlightState(
            case.alpha_deg, case.mach, fs.pressure, fs.temperature, fs.gamma, fs.gas_constant
        )
        settings = example_settings.reduction
        result = reduce_case(
            CaseLoads(tuple(loads_of(read_blocks(case.path))), settings.half_domain),
            flight,
            frame=settings.frame,
            reference=settings.reference,
        )
        want = expected[case.file]
        assert (case.alpha_deg, case.mach) == (want.alpha_deg, want.mach)
        for name in ("CL", "CD", "CM"):
            assert getattr(result, name) == pytest.approx(getattr(want, name), rel=1e-6), (
                case.file,
                name,
            )


def test_example_regenerates_the_committed_exports(tmp_path):
    """write_example reproduces the committed cfd_exports/ data, file for file (every export,
    report file and cases.csv of both forms; READMEs and the second form's config.yaml beside
    them are written by hand): byte for byte with the library versions that wrote them (those
    recorded in the commit's fits/coefficients.json, not the working tree's, which the README's
    first command rewrites with this machine's versions), and with others (a newer Python gets
    newer NumPy and SciPy wheels, whose QR, root finder and vectorised sin/exp may differ in
    the last bit) equal but for numbers agreeing to 1e-13 relative."""
    written = sorted(p.relative_to(tmp_path).as_posix() for p in write_example(tmp_path))
    committed = [
        name
        for name in committed_files("cfd_exports")
        if Path(name).suffix in {".frp", ".csv", ".out"}
    ]
    assert written == committed
    same_versions, _ = recorded_versions_installed()
    number = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")
    for name in written:
        mine = (tmp_path / name).read_text()
        theirs = committed_bytes(f"cfd_exports/{name}").decode()
        if same_versions:
            assert mine == theirs, name
            continue
        assert number.split(mine) == number.split(theirs), f"{name}: text differs"
        for new, old in zip(number.findall(mine), number.findall(theirs), strict=True):
            assert float(new) == pytest.approx(float(old), rel=1e-13, abs=1e-300), name


# --- properties -----------------------------------------------------------------------------

finite = {"allow_nan": False, "allow_infinity": False}


def _rotation(yaw: float, pitch: float, roll: float) -> np.ndarray:
    cz, sz = math.cos(yaw), math.sin(yaw)
    cy, sy = math.cos(pitch), math.sin(pitch)
    cx, sx = math.cos(roll), math.sin(roll)
    rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    return rz @ ry @ rx


rotated_problem = {
    "alpha": st.floats(-10, 10, **finite),
    "lift": st.floats(-5000, 5000, **finite),
    "drag": st.floats(1, 5000, **finite),
    "side": st.floats(-5000, 5000, **finite),
    "moment": st.floats(-500, 500, **finite),
    "angles": st.tuples(*[st.floats(-math.pi, math.pi, **finite)] * 3),
}


def _check_rotated_problem(alpha, lift, drag, side, moment, angles, with_vector):
    """Orient the export frame by `angles`; F = D·u + L·l + Y·n (n the symmetry-plane normal)
    written as tables along u and l (as typed, to 6 digits), with or without the vector table,
    plus the moment about a; the reduction must give back L, D and M. At α ≠ 0 the lift has
    the sign of α and stands out of the rounding and the side force, as a rocket's does (the
    reduction refuses other lift directions: test_bad_exports.py)."""
    scale = max(abs(lift), abs(drag), abs(side))
    assume(alpha == 0 or (lift * alpha > 0 and abs(lift) > max(0.02 * abs(side), 1e-4 * scale)))
    rotation = _rotation(*angles)
    e_inf, e_lift = rotation @ X, rotation @ Z
    axis = np.cross(e_inf, e_lift)
    frame = Frame(tuple(e_inf), tuple(e_lift))
    u, l_dir = wind_axes(frame, alpha)
    force = drag * u + lift * l_dir + side * np.cross(e_lift, e_inf)
    n_u, n_l, n_a = printed(u), printed(l_dir), printed(axis)
    tables = [
        force_along(n_u, float(force @ n_u)),  # Fluent projects on the vector as typed
        force_along(n_l, float(force @ n_l)),
        moment_about([0, 0, 0], n_a, moment),
    ]
    if with_vector:
        tables.append(force_vector(force))
    result = reduce(blocks(*tables), alpha, frame=frame)
    # 6-digit direction vectors put up to ~1e-6·|F| into each projection
    assert result.lift == pytest.approx(lift, abs=2e-5 * scale)
    assert result.drag == pytest.approx(drag, abs=2e-5 * scale)
    assert result.pitching_moment == pytest.approx(moment, abs=1e-7 * abs(moment) + 1e-12)


@settings(max_examples=60, deadline=None)
@given(**rotated_problem)
def test_rotated_problem_recovers_lift_drag_and_moment(alpha, lift, drag, side, moment, angles):
    """Any frame orientation and α ∈ [−10°, 10°]: vector and direction tables give L, D, M."""
    _check_rotated_problem(alpha, lift, drag, side, moment, angles, with_vector=True)


@settings(max_examples=60, deadline=None)
@given(**rotated_problem)
def test_rotated_problem_from_direction_tables_only(alpha, lift, drag, side, moment, angles):
    """The same with only the two direction tables along u and l (no vector table)."""
    _check_rotated_problem(alpha, lift, drag, side, moment, angles, with_vector=False)


coordinate = st.integers(-3000, 3000).map(lambda i: i / 1000)  # m, printed exactly by %g
point = st.tuples(coordinate, coordinate, coordinate)


force_component = st.floats(-3000, 3000, **finite)
point_load = st.tuples(point, st.tuples(force_component, force_component, force_component))


@settings(max_examples=60, deadline=None)
@given(loads=st.lists(point_load, min_size=1, max_size=3), p=point, c1=point, c2=point)
def test_moment_transfer_is_consistent_for_any_centre(loads, p, c1, c2):
    """Point loads f_i at r_i (side forces included): the moment about P computed directly,
    Σ (r_i − P) × f_i · a, is what the reduction gets from a table at any centre c holding
    Σ (r_i − c) × f_i · a, with the global force table Σ f_i."""
    axis = np.array([0.0, -1.0, 0.0])
    points = np.array([r for r, _ in loads])
    forces = np.array([f for _, f in loads])
    total = forces.sum(axis=0)

    def moment_about_point(center):
        return float(
            sum(
                np.cross(r - np.asarray(center), f) @ axis
                for r, f in zip(points, forces, strict=True)
            )
        )

    m_p = moment_about_point(p)
    reference = {"area": 1.0, "length": 1.0, "moment_center": p}
    for c in (c1, c2):
        m_c = moment_about_point(c)
        result = reduce(
            blocks(force_vector(total), moment_about(c, [0, -1, 0], m_c)), reference=reference
        )
        # %.8g rounds M_c and each force component by up to 5e-8 of their size; the sums
        # themselves lose up to ~1e-15 of their largest term
        lever = float(np.linalg.norm(np.subtract(p, c)))
        terms = float(np.sum(np.linalg.norm(points - p, axis=1) * np.linalg.norm(forces, axis=1)))
        tolerance = 1e-7 * (abs(m_c) + lever * float(np.linalg.norm(total))) + 1e-12 * terms + 1e-12
        assert result.pitching_moment == pytest.approx(m_p, abs=tolerance)
