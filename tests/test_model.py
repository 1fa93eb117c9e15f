"""AeroModel on the bundled fits/coefficients.json: the paper's Eqs 1a–1d, 3, 4, 6 and the
corrected damping terms, evaluated by hand from the file's parameters and geometry.

The hand formulas are written out here from the paper (static terms) and
docs/damping-formulas.md (rate terms); ρ and a come from ambiance.
"""

from __future__ import annotations

import copy
import functools
import json
import math
import warnings

import numpy as np
import pytest
from ambiance import Atmosphere
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import ROOT
from tvcaero.errors import CoefficientsFileError
from tvcaero.model.evaluator import AeroModel, EvaluationError, ExtrapolationWarning

PATH = ROOT / "fits" / "coefficients.json"
DOCUMENT = json.loads(PATH.read_text())
P = {
    name: {k: v["value"] for k, v in c["parameters"].items()}
    for name, c in DOCUMENT["coefficients"].items()
}


@functools.cache
def shared_model() -> AeroModel:
    """One model for the tests that do not look at warnings (loaded on first use, so that a
    file the loader rejects fails each test with its message rather than the collection)."""
    return AeroModel.from_json(PATH)


INCH = 0.0254
# The example's geometry (config.yaml), in inches: 4 fins, c_r 8, c_t 4, s 6, x_t 4, r_t 3,
# x_l 96, CG 60; S_ref = 72 in², d = 6 in.
S_REF, D, X_CG = 72 * INCH**2, 6 * INCH, 60 * INCH
# Fins' aerodynamic centre from the nose: x_l − c_r + ȳ·x_t/s + c̄/4 with ȳ = 8/3 in,
# c̄ = 56/9 in: 96 − 8 + 16/9 + 14/9 = 91.3333 in (so x_AC = 31.3333 in about the 60 in CG).
X_AC_NOSE = (96 - 8 + 16 / 9 + 14 / 9) * INCH
# Σ = (12/2)·9·6 + (16/3)·3·36 + (20/12)·216 = 324 + 576 + 360 = 1260 in⁴, so
# 2π·N·Σ/(S_ref·d) = 2π·4·1260/(72·6) in = 2π·(35/3) in.
ROLL_LENGTH = 35 / 3 * INCH

KEYS = ("CL", "CD", "CM", "CL_q", "CM_q", "Cl_p", "CL_total", "CD_total", "CM_total", "Cl_total")
LOAD_KEYS = (
    "lift",
    "drag",
    "pitching_moment",
    "rolling_moment",
    "mach",
    "dynamic_pressure",
    "density",
)


def hand_static(alpha, mach):
    """Paper Eqs 3, 4, 6 with the file's A, B, C, D (|α| in Eq 4 and in the C term of Eq 6)."""
    root = math.sqrt(1 - mach**2)
    cl = P["CL"]["A"] * alpha / (P["CL"]["B"] + root)
    cd = P["CD"]["A"] * abs(alpha) + P["CD"]["B"]
    cm = alpha * (P["CM"]["A"] / (P["CM"]["B"] + root) + P["CM"]["C"] * abs(alpha) + P["CM"]["D"])
    return cl, cd, cm


def hand_slope(mach):
    """(N/2)(1 + r_t/(s + r_t))·2π(s²/S_ref)/(1 + √(1 + (β s²/(A_fin cos Γ_c))²)) with
    s²/S_ref = 36/72 = 1/2, s²/A_fin = 1, tan Γ_c = (4 + 2 − 4)/6 = 1/3 so 1/cos²Γ_c = 10/9:
    2·(4/3)·π / (1 + √(1 + (10/9)(1 − M²)))."""
    return (8 * math.pi / 3) / (1 + math.sqrt(1 + 10 / 9 * (1 - mach**2)))


def hand_rates(mach, q, p, velocity, x_cg=X_CG):
    """(C_L)_q = slope·atan(q x_AC/V), (C_M)_q = (x_AC/d)(C_L)_q, (C_l)_p = −(2π/β)(35/3 in)p/V."""
    arm = X_AC_NOSE - x_cg
    cl_q = hand_slope(mach) * math.atan(q * arm / velocity)
    cm_q = arm / D * cl_q
    cl_p = -2 * math.pi / math.sqrt(1 - mach**2) * ROLL_LENGTH * p / velocity
    return cl_q, cm_q, cl_p


def fresh_model() -> AeroModel:
    """A model no call has warned yet."""
    return AeroModel.from_json(PATH)


def test_file_geometry_is_the_example():
    """The JSON holds the geometry the hand formulas assume (and the 60 in CG)."""
    g = {
        k: (v if k == "fin_count" else v["value"])
        for k, v in DOCUMENT["dynamic"]["geometry"].items()
    }
    inches = {
        "root_chord": 8,
        "tip_chord": 4,
        "span": 6,
        "leading_edge_sweep_length": 4,
        "body_radius_at_fins": 3,
        "fin_trailing_edge_from_nose": 96,
        "cg_from_nose": 60,
    }
    assert g["fin_count"] == 4
    for key, value in inches.items():
        assert g[key] == pytest.approx(value * INCH, rel=1e-12), key
    assert shared_model().reference_area == pytest.approx(S_REF, rel=1e-12)
    assert shared_model().reference_length == pytest.approx(D, rel=1e-12)
    assert shared_model().cg_from_nose == pytest.approx(X_CG, rel=1e-12)
    assert DOCUMENT["dynamic"]["options"] == {"fin_count_factor": True, "body_interference": True}


# --- static terms ------------------------------------------------------------------------------


@pytest.mark.parametrize("alpha, mach", [(0.0, 0.2), (2.5, 0.4), (5.0, 0.7), (3.7, 0.55)])
def test_static_terms_are_eqs_3_4_6(alpha, mach):
    """CL, CD, CM equal the paper's formulas with the file's parameters."""
    c = shared_model().coefficients(alpha, mach)
    cl, cd, cm = hand_static(alpha, mach)
    assert c["CL"] == pytest.approx(cl, rel=1e-13, abs=1e-15)
    assert c["CD"] == pytest.approx(cd, rel=1e-13)
    assert c["CM"] == pytest.approx(cm, rel=1e-13, abs=1e-15)
    # no rates, no rate terms; totals are the static terms (Eqs 1a–1d)
    assert c["CL_q"] == c["CM_q"] == c["Cl_p"] == 0.0
    assert (c["CL_total"], c["CD_total"], c["CM_total"], c["Cl_total"]) == (
        c["CL"],
        c["CD"],
        c["CM"],
        0.0,
    )


@settings(max_examples=80, deadline=None)
@given(alpha=st.floats(-5.0, 5.0), mach=st.floats(0.2, 0.7))
def test_negative_alpha_symmetry(alpha, mach):
    """CL and CM are odd in α, CD even."""
    plus, minus = (
        shared_model().coefficients(alpha, mach),
        shared_model().coefficients(-alpha, mach),
    )
    assert minus["CL"] == pytest.approx(-plus["CL"], rel=1e-15, abs=1e-300)
    assert minus["CM"] == pytest.approx(-plus["CM"], rel=1e-15, abs=1e-300)
    assert minus["CD"] == plus["CD"]
    cl, cd, cm = hand_static(alpha, mach)
    assert plus["CL"] == pytest.approx(cl, rel=1e-12, abs=1e-15)
    assert plus["CD"] == pytest.approx(cd, rel=1e-12)
    assert plus["CM"] == pytest.approx(cm, rel=1e-12, abs=1e-15)


# --- rate terms -------------------------------------------------------------------------------


def test_rate_terms_by_hand():
    """α = 3°, M = 0.5, q = 0.8 rad/s, p = 2 rad/s, V = 170 m/s. By hand: slope =
    (8π/3)/(1 + √(1 + (10/9)·0.75)) = 8.37758/2.35401 = 3.55887; x_AC = 31.333 in = 0.79587 m;
    α_q = atan(0.8·0.79587/170) = 3.7452e-3; (C_L)_q = 0.013329; (C_M)_q = (0.79587/0.1524)·
    0.013329 = 0.069605; (C_l)_p = −(2π/0.86603)·0.29633·2/170 = −0.025293."""
    c = shared_model().coefficients(3.0, 0.5, pitch_rate=0.8, roll_rate=2.0, velocity=170.0)
    cl, cd, cm = hand_static(3.0, 0.5)
    cl_q, cm_q, cl_p = hand_rates(0.5, 0.8, 2.0, 170.0)
    assert cl_q == pytest.approx(0.013329, rel=1e-4)  # the comment's arithmetic
    assert cm_q == pytest.approx(0.069605, rel=1e-4)
    assert cl_p == pytest.approx(-0.025293, rel=1e-4)
    assert c["CL_q"] == pytest.approx(cl_q, rel=1e-12)
    assert c["CM_q"] == pytest.approx(cm_q, rel=1e-12)
    assert c["Cl_p"] == pytest.approx(cl_p, rel=1e-12)
    # Eqs 1a–1d
    assert c["CL_total"] == pytest.approx(cl + cl_q, rel=1e-12)
    assert c["CD_total"] == pytest.approx(cd, rel=1e-12)
    assert c["CM_total"] == pytest.approx(cm + cm_q, rel=1e-12)
    assert c["Cl_total"] == pytest.approx(cl_p, rel=1e-12)


def test_switched_off_options_scale_the_pitch_terms():
    """options.fin_count_factor and body_interference off: (C_L)_q and (C_M)_q divided by
    (N/2)(4/3) = 8/3; roll damping unchanged."""
    document = copy.deepcopy(DOCUMENT)
    document["dynamic"]["options"] = {"fin_count_factor": False, "body_interference": False}
    bare = AeroModel(document)
    a = shared_model().coefficients(2.0, 0.4, 0.5, 1.0, 140.0)
    b = bare.coefficients(2.0, 0.4, 0.5, 1.0, 140.0)
    assert a["CL_q"] / b["CL_q"] == pytest.approx(8 / 3, rel=1e-13)
    assert a["CM_q"] / b["CM_q"] == pytest.approx(8 / 3, rel=1e-13)
    assert a["Cl_p"] == b["Cl_p"]


# --- loads ------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "alpha, velocity, altitude, q, p",
    [
        (3.0, 180.0, 1500.0, 0.0, 0.0),
        (-2.0, 120.0, 0.0, 0.4, -3.0),
        (4.5, 200.0, 4000.0, -0.2, 1.5),
    ],
)
def test_loads_by_hand(alpha, velocity, altitude, q, p):
    """lift = q̄ S CL_total, drag = q̄ S CD, M = q̄ S d CM_total, l = q̄ S d Cl_p with
    q̄ = ½ρV², ρ and a from ambiance at the altitude and M = V/a."""
    air = Atmosphere(altitude)
    rho, a = float(air.density[0]), float(air.speed_of_sound[0])
    mach = velocity / a
    qbar = 0.5 * rho * velocity**2
    cl, cd, cm = hand_static(alpha, mach)
    cl_q, cm_q, cl_p = hand_rates(mach, q, p, velocity)
    loads = shared_model().loads(alpha, velocity, altitude, pitch_rate=q, roll_rate=p)
    assert loads["density"] == pytest.approx(rho, rel=1e-12)
    assert loads["mach"] == pytest.approx(mach, rel=1e-12)
    assert loads["dynamic_pressure"] == pytest.approx(qbar, rel=1e-12)
    assert loads["lift"] == pytest.approx(qbar * S_REF * (cl + cl_q), rel=1e-11)
    assert loads["drag"] == pytest.approx(qbar * S_REF * cd, rel=1e-11)
    assert loads["pitching_moment"] == pytest.approx(qbar * S_REF * D * (cm + cm_q), rel=1e-11)
    assert loads["rolling_moment"] == pytest.approx(qbar * S_REF * D * cl_p, rel=1e-11, abs=1e-300)


def test_cg_aft_reduces_static_moment_by_normal_force_arm():
    """Moving the CG aft by Δ = 0.1 m changes the static pitching moment by −Δ·N, with
    N = L cos α + D sin α (the normal force), and C_M by −(Δ/d)(C_L cos α + C_D sin α)."""
    delta, alpha = 0.1, 4.0
    base = shared_model().loads(alpha, 180.0, 1500.0)
    moved = shared_model().loads(alpha, 180.0, 1500.0, x_cg=X_CG + delta)
    a = math.radians(alpha)
    normal = base["lift"] * math.cos(a) + base["drag"] * math.sin(a)
    assert moved["pitching_moment"] - base["pitching_moment"] == pytest.approx(
        -delta * normal, rel=1e-10
    )
    assert moved["lift"] == base["lift"] and moved["drag"] == base["drag"]
    cl, cd, cm = hand_static(alpha, 0.5)
    c = shared_model().coefficients(alpha, 0.5, x_cg=X_CG + delta)
    assert c["CM"] == pytest.approx(
        cm - delta / D * (cl * math.cos(a) + cd * math.sin(a)), rel=1e-12
    )


def test_cg_moves_the_damping_arm():
    """With the CG at x_cg, x_AC = 91.333 in − x_cg: (C_M)_q follows (hand formula)."""
    for x_cg in (50 * INCH, 70 * INCH):
        c = shared_model().coefficients(1.0, 0.45, pitch_rate=0.6, velocity=150.0, x_cg=x_cg)
        _, cm_q, _ = hand_rates(0.45, 0.6, 0.0, 150.0, x_cg)
        assert c["CM_q"] == pytest.approx(cm_q, rel=1e-12)
    forward = shared_model().coefficients(1.0, 0.45, pitch_rate=0.6, velocity=150.0, x_cg=50 * INCH)
    aft = shared_model().coefficients(1.0, 0.45, pitch_rate=0.6, velocity=150.0, x_cg=70 * INCH)
    assert forward["CM_q"] > aft["CM_q"] > 0  # the longer arm damps more


def test_cg_at_the_fitted_point_changes_nothing():
    """x_cg equal to the fitted CG (as a new float) gives the default result."""
    model = shared_model()
    cg = float(repr(model.cg_from_nose))  # equal value, another object
    same = model.coefficients(3.0, 0.5, 0.2, 0.1, 160.0, x_cg=cg)
    default = model.coefficients(3.0, 0.5, 0.2, 0.1, 160.0)
    for key in KEYS:
        assert same[key] == pytest.approx(default[key], rel=1e-14, abs=1e-300)


# --- vectorised == scalar ---------------------------------------------------------------------

states = st.tuples(
    st.floats(-5.0, 5.0),
    st.floats(0.2, 0.7),
    st.floats(-2.0, 2.0),
    st.floats(-10.0, 10.0),
    st.floats(50.0, 230.0),
    st.floats(1.3, 1.8),
)


@pytest.mark.filterwarnings("ignore::tvcaero.model.evaluator.ExtrapolationWarning")
@settings(max_examples=40, deadline=None)
@given(st.lists(states, min_size=1, max_size=8))
def test_vectorised_coefficients_equal_scalar(rows):
    """Arrays of states give, elementwise, the scalar results."""
    _assert_vector_equals_scalar(shared_model().coefficients, rows, KEYS, 1e-15)


@pytest.mark.filterwarnings("ignore::tvcaero.model.evaluator.ExtrapolationWarning")
@settings(max_examples=40, deadline=None)
@given(
    st.lists(
        st.tuples(
            st.floats(-5.0, 5.0),
            st.floats(70.0, 220.0),
            st.floats(0.0, 5000.0),
            st.floats(-2.0, 2.0),
            st.floats(-10.0, 10.0),
        ),
        min_size=1,
        max_size=8,
    )
)
def test_vectorised_loads_equal_scalar(rows):
    """Arrays of flight states (altitudes spanning the troposphere) give the scalar loads."""
    _assert_vector_equals_scalar(shared_model().loads, rows, LOAD_KEYS, 1e-12)


def _assert_vector_equals_scalar(method, rows, keys, absolute):
    """`method` on the rows stacked as arrays equals `method` on each row alone."""
    vector = method(*(np.array(c) for c in zip(*rows, strict=True)))
    for i, row in enumerate(rows):
        scalar = method(*row)
        for key in keys:
            assert vector[key][i] == pytest.approx(scalar[key], rel=1e-12, abs=absolute), key


def test_two_dimensional_broadcast():
    """alpha of shape (3, 1) with velocity of shape (1, 4) gives (3, 4) results equal to the
    scalar ones, for coefficients and for loads."""
    alphas = np.array([[-2.0], [1.0], [4.0]])
    velocities = np.array([[90.0, 130.0, 170.0, 210.0]])
    c = shared_model().coefficients(alphas, 0.5, 0.3, 1.2, velocities)
    loads = shared_model().loads(alphas, velocities, 2000.0, 0.3, 1.2)
    for key in KEYS:
        assert c[key].shape == (3, 4), key
    for key in LOAD_KEYS:
        assert loads[key].shape == (3, 4), key
    for i in range(3):
        for j in range(4):
            a, v = float(alphas[i, 0]), float(velocities[0, j])
            sc = shared_model().coefficients(a, 0.5, 0.3, 1.2, v)
            sl = shared_model().loads(a, v, 2000.0, 0.3, 1.2)
            for key in KEYS:
                assert c[key][i, j] == pytest.approx(sc[key], rel=1e-12, abs=1e-15)
            for key in LOAD_KEYS:
                assert loads[key][i, j] == pytest.approx(sl[key], rel=1e-12)


@pytest.mark.parametrize(
    "args",
    [
        (3.0, 0.5),
        (3, 0.5),  # ints
        (2.0, 0.4, 0.5, 1.0, 150.0),
        (2, 0.4, 1, -1, 150, 1.6),
    ],
)
def test_scalar_coefficients_are_python_floats(args):
    """Python numbers in: every coefficient is a float."""
    for key, value in shared_model().coefficients(*args).items():
        assert type(value) is float, key


@pytest.mark.parametrize("args", [(3.0, 180.0, 1500.0), (3, 180, 1500, 1, 2, 1.6)])
def test_scalar_loads_are_python_floats(args):
    """Python numbers in: every load is a float."""
    for key, value in shared_model().loads(*args).items():
        assert type(value) is float, key


def test_numpy_scalar_inputs_return_floats():
    """NumPy scalars are scalars too ("scalars in give floats out", model.py docstring);
    standard_atmosphere already returns floats for them."""
    c = shared_model().coefficients(np.float64(3.0), np.float64(0.5))
    loads = shared_model().loads(np.float64(3.0), np.float64(180.0), np.float64(1500.0))
    for key, value in (c | loads).items():
        assert type(value) is float, key


def test_empty_inputs_give_empty_results():
    """Empty arrays (e.g. a filtered Monte Carlo batch) give empty results of the broadcast
    shape, for coefficients and loads."""
    empty = np.array([])
    c = shared_model().coefficients(empty, empty, empty, empty, empty)
    loads = shared_model().loads(np.zeros((0, 3)), 100.0, 1000.0)
    assert all(np.shape(v) == (0,) for v in c.values())
    assert all(np.shape(v) == (0, 3) for v in loads.values())


# --- errors -----------------------------------------------------------------------------------


@pytest.mark.parametrize("mach", [1.0, 1.3, [0.5, 1.1]])
def test_mach_one_or_more_raises(mach):
    """The model is subsonic: Mach ≥ 1 is an EvaluationError (also in an array)."""
    with pytest.raises(EvaluationError, match="Mach"):
        shared_model().coefficients(2.0 if np.ndim(mach) == 0 else [2.0, 2.0], mach)


@pytest.mark.parametrize("velocity", [400.0, [100.0, 400.0]])
def test_loads_at_supersonic_velocity_raise(velocity):
    """400 m/s at 1500 m (a ≈ 334 m/s) is Mach 1.2: EvaluationError."""
    with pytest.raises(EvaluationError, match="Mach"):
        shared_model().loads(2.0, velocity, 1500.0)


@pytest.mark.parametrize(
    "rates", [{"pitch_rate": 0.1}, {"roll_rate": -1.0}, {"pitch_rate": np.array([0.0, 0.2])}]
)
def test_rate_without_velocity_raises(rates):
    """A non-zero rate needs the airspeed."""
    with pytest.raises(EvaluationError, match="velocity"):
        shared_model().coefficients(2.0, 0.5, **rates)


@pytest.mark.parametrize("velocity", [0.0, -10.0, np.array([100.0, 0.0])])
def test_non_positive_velocity_raises(velocity):
    """coefficients() and loads() reject V ≤ 0."""
    with pytest.raises(EvaluationError, match="velocity"):
        shared_model().coefficients(2.0, 0.5, 0.1, 0.0, velocity)
    with pytest.raises(EvaluationError, match="velocity"):
        shared_model().loads(2.0, velocity, 1000.0)


def _write(tmp_path, document) -> str:
    path = tmp_path / "coefficients.json"
    path.write_text(json.dumps(document, indent=2))
    return str(path)


def test_wrong_schema_version_names_it(tmp_path):
    """schema_version 0.9.0: CoefficientsFileError naming 0.9.0, the version read and the file."""
    document = copy.deepcopy(DOCUMENT)
    document["schema_version"] = "0.9.0"
    path = _write(tmp_path, document)
    with pytest.raises(CoefficientsFileError) as raised:
        AeroModel.from_json(path)
    message = str(raised.value)
    assert "0.9.0" in message and DOCUMENT["schema_version"] in message and path in message


@pytest.mark.parametrize("where", [("validity",), ("dynamic", "geometry", "span")])
def test_missing_key_names_it(tmp_path, where):
    """A file without a required key: CoefficientsFileError naming the key."""
    document = copy.deepcopy(DOCUMENT)
    parent = document
    for key in where[:-1]:
        parent = parent[key]
    del parent[where[-1]]
    with pytest.raises(CoefficientsFileError, match=repr(where[-1])):
        AeroModel.from_json(_write(tmp_path, document))


@pytest.mark.parametrize(
    "name, edit",
    [
        ("D", lambda parameters: parameters["CM"].pop("D")),  # CM without its D
        ("C", lambda parameters: parameters["CL"].update(C=parameters["CM"]["C"])),  # CL with C
    ],
    ids=["CM-without-D", "CL-with-C"],
)
def test_wrong_parameter_set_is_rejected_on_load(tmp_path, name, edit):
    """A model whose parameters are not its formula's (CM without D, CL with a C) must be
    rejected by from_json with a CoefficientsFileError naming the parameter, not accepted and
    then fail with a TypeError at the first evaluation."""
    document = copy.deepcopy(DOCUMENT)
    edit({name: c["parameters"] for name, c in document["coefficients"].items()})
    path = _write(tmp_path, document)
    with pytest.raises(CoefficientsFileError, match=rf"\b{name}\b"):
        AeroModel.from_json(path).coefficients(2.0, 0.5)


def test_not_json_names_the_line(tmp_path):
    """Broken JSON: CoefficientsFileError with the file and the line of the error."""
    path = tmp_path / "broken.json"
    path.write_text('{\n  "schema_version": "1.1.0",\n  oops\n}\n')
    with pytest.raises(CoefficientsFileError) as raised:
        AeroModel.from_json(path)
    assert "line 3" in str(raised.value) and str(path) in str(raised.value)


def test_not_an_object_raises(tmp_path):
    """A JSON list is not a coefficients document."""
    with pytest.raises(CoefficientsFileError):
        AeroModel.from_json(_write(tmp_path, [1, 2]))


# --- inputs that are not numbers ---------------------------------------------------------------

#: A valid value of every argument: α and Mach inside the fitted range, non-zero rates.
VALID = {
    "alpha_deg": 3.0,
    "mach": 0.5,
    "pitch_rate": 0.2,
    "roll_rate": -1.0,
    "velocity": 170.0,
    "altitude": 1500.0,
    "x_cg": 1.5,
}
COEFFICIENT_ARGS = ("alpha_deg", "mach", "pitch_rate", "roll_rate", "velocity", "x_cg")
LOAD_ARGS = ("alpha_deg", "velocity", "altitude", "pitch_rate", "roll_rate", "x_cg")
NON_FINITE = st.sampled_from([math.nan, math.inf, -math.inf])


def _call(method: str, arguments: tuple[str, ...], changed: str, value, as_array: bool):
    """model.<method>(**VALID) over `arguments` with `changed` set to `value` (as arrays of
    two elements if `as_array`)."""
    kwargs = {name: VALID[name] for name in arguments} | {changed: value}
    if as_array:
        kwargs = {
            k: np.array([VALID[k], v]) if k == changed else np.full(2, v) for k, v in kwargs.items()
        }
    return getattr(shared_model(), method)(**kwargs)


@settings(max_examples=60, deadline=None)
@given(
    call=st.sampled_from(
        [("coefficients", COEFFICIENT_ARGS, a) for a in COEFFICIENT_ARGS]
        + [("loads", LOAD_ARGS, a) for a in LOAD_ARGS]
        + [("rate_derivatives", ("mach", "x_cg"), a) for a in ("mach", "x_cg")]
    ),
    value=NON_FINITE,
    as_array=st.booleans(),
)
def test_any_non_finite_input_is_refused_naming_it(call, value, as_array):
    """NaN or ±inf in any argument of coefficients, loads or rate_derivatives, as a number
    or inside an array: EvaluationError whose message starts with that argument's name (not a
    NaN result, not an error about a derived quantity)."""
    method, arguments, changed = call
    with pytest.raises(EvaluationError) as raised:
        _call(method, arguments, changed, value, as_array)
    assert str(raised.value).startswith(changed + " "), str(raised.value)


@pytest.mark.parametrize(
    "method, arguments, changed",
    [("coefficients", COEFFICIENT_ARGS, a) for a in COEFFICIENT_ARGS[:4]]
    + [("loads", LOAD_ARGS, a) for a in LOAD_ARGS[:5]]
    + [("rate_derivatives", ("mach",), "mach")],
)
@pytest.mark.parametrize("as_array", [False, True], ids=["number", "array"])
def test_none_input_is_refused_naming_it(method, arguments, changed, as_array):
    """None where a number is required (velocity and x_cg of coefficients may be None):
    EvaluationError naming the argument, not TypeError, and not NumPy's silent nan."""
    kwargs = {name: VALID[name] for name in arguments} | {changed: None}
    if as_array:  # the other arguments arrays: the NumPy path
        kwargs = {k: None if v is None else np.full(2, v) for k, v in kwargs.items()}
    with pytest.raises(EvaluationError, match=rf"^{changed} is None"):
        getattr(shared_model(), method)(**kwargs)


def test_none_inside_a_list_is_refused_naming_it():
    """[3.0, None] reads as [3, nan] in NumPy: refused, naming alpha_deg."""
    with pytest.raises(EvaluationError, match=r"^alpha_deg holds nan"):
        shared_model().coefficients([3.0, None], 0.5)


@settings(max_examples=200, deadline=None)
@given(
    alpha=st.floats(-20, 20),
    mach=st.floats(0.0, 0.9),
    q=st.floats(-5, 5),
    p=st.floats(-50, 50),
    velocity=st.floats(1.0, 300.0),
    x_cg=st.floats(0.5, 2.2),
    above=st.floats(0.9, 1.0, exclude_min=True, exclude_max=True),
)
def test_finite_inputs_up_to_max_mach_give_finite_outputs(alpha, mach, q, p, velocity, x_cg, above):
    """Every finite state with 0 ≤ Mach ≤ max_mach = 0.9 gives finite coefficients (the
    denominators have no zero there); any Mach above it in (0.9, 1) is refused."""
    model = shared_model()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ExtrapolationWarning)
        values = model.coefficients(alpha, mach, q, p, velocity, x_cg)
        with pytest.raises(EvaluationError, match="max_mach"):
            model.coefficients(alpha, above, q, p, velocity, x_cg)
    assert all(math.isfinite(v) for v in values.values())


# --- max_mach ---------------------------------------------------------------------------------


def _with_max_mach(limit, version="1.2.0"):
    """The bundled document as schema `version` with validity.max_mach `limit` (None: absent)."""
    document = copy.deepcopy(DOCUMENT)
    document["schema_version"] = version
    document["validity"].pop("max_mach", None)
    if limit is not None:
        document["validity"]["max_mach"] = limit
    return document


def test_mach_above_max_mach_is_refused_with_the_way_out():
    """Mach 0.95 with max_mach 0.9 (below 1, where the old model still evaluated):
    EvaluationError naming the value, the limit and config model.max_mach; also in arrays and
    through loads (300 m/s at sea level is Mach 0.882 < 0.9 < 320 m/s, Mach 0.940)."""
    model = AeroModel(_with_max_mach(0.9), "c.json")
    for call in (
        lambda: model.coefficients(2.0, 0.95),
        lambda: model.coefficients([2.0, 2.0], [0.5, 0.95]),
        lambda: model.rate_derivatives(0.95),
        lambda: model.loads(2.0, 320.0, 0.0),
    ):
        with pytest.raises(EvaluationError) as raised:
            call()
        message = str(raised.value)
        assert "max_mach = 0.9" in message and "model.max_mach" in message and "c.json" in message
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ExtrapolationWarning)
        assert math.isfinite(model.loads(2.0, 300.0, 0.0)["lift"])


def test_between_fitted_range_and_max_mach_warns():
    """Mach 0.85: beyond the fitted 0.7, below max_mach 0.9: a number and an
    ExtrapolationWarning naming Mach, as before."""
    model = AeroModel(_with_max_mach(0.9), "c.json")
    caught = _recorded(lambda: model.coefficients(2.0, 0.85))
    assert len(caught) == 1 and "Mach" in str(caught[0].message)


def test_max_mach_is_read_from_the_file():
    """max_mach 0.8 in the file: Mach 0.85 is refused; 0.8 is not."""
    model = AeroModel(_with_max_mach(0.8))
    assert model.max_mach == 0.8
    with pytest.raises(EvaluationError, match=r"max_mach = 0\.8"):
        model.coefficients(2.0, 0.85)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ExtrapolationWarning)
        model.coefficients(2.0, 0.8)


def test_schema_1_1_file_without_max_mach_reads_the_default():
    """A 1.1.0 file (no max_mach) is read with the config default 0.9, pole check included;
    a 1.2.0 file without it is refused, naming max_mach."""
    assert AeroModel(_with_max_mach(None, "1.1.0")).max_mach == 0.9
    with pytest.raises(CoefficientsFileError, match="'max_mach' is a required property"):
        AeroModel(_with_max_mach(None, "1.2.0"))


def _pole_document(name, b, limit=0.9):
    document = _with_max_mach(limit)
    document["coefficients"][name]["parameters"]["B"]["value"] = b
    return document


def test_bundled_models_have_no_pole():
    """Whatever models the example publishes (C_M is Kármán–Tsien by the selection rule), each
    coefficient is finite at every Mach up to max_mach, and every denominator parameter B is
    held at B >= 0."""
    model = AeroModel.from_json(ROOT / "fits/coefficients.json")
    mach = np.linspace(0.0, 0.9, 91)
    with pytest.warns(ExtrapolationWarning, match="outside the fitted range"):
        values = model.coefficients(alpha_deg=np.full(mach.shape, 2.0), mach=mach)
    for name in ("CL", "CD", "CM"):
        assert np.all(np.isfinite(values[name])), name
    for name in ("CL", "CM"):
        if "B" in P[name]:
            assert P[name]["B"] >= 0


def test_pole_above_max_mach_loads():
    """B = −0.0648 (the example's C_M fit before B was bounded at 0) in the paper's denominator
    B + √(1 − M²) puts the pole at √(1 − B²) ≈ 0.9979, above 0.9: a file with it loads (fits now
    end at B ≥ 0)."""
    AeroModel(_pole_document("CL", -0.0648))


def test_denominator_zero_below_max_mach_is_refused():
    """B = −0.5: B + √(1 − M²) = 0 at M = √0.75 = 0.866025 < 0.9: CoefficientsFileError naming
    the coefficient, the pole, B and the way out; with max_mach 0.86 it loads. (C_L carries the
    paper's denominator in the example; C_M's Eq 6 has the same one.)"""
    name = "CL"
    with pytest.raises(CoefficientsFileError) as raised:
        AeroModel(_pole_document(name, -0.5), "c.json")
    message = str(raised.value)
    assert f"c.json: coefficients/{name}" in message
    assert "Mach 0.866025" in message and "B = -0.5" in message and "model.max_mach" in message
    AeroModel(_pole_document(name, -0.5, limit=0.86))


@pytest.mark.parametrize("b", [-1.0, -0.9, -0.436])
def test_every_pole_in_the_range_is_refused(b):
    """B = −1 (pole at M = 0), −0.9 (0.436), −0.436 (0.8999): all inside [0, 0.9]."""
    assert math.sqrt(1 - b * b) <= 0.9
    with pytest.raises(CoefficientsFileError, match="is zero at Mach"):
        AeroModel(_pole_document("CL", b))


def test_fitted_range_beyond_max_mach_is_refused():
    """Fitted up to Mach 0.7 with max_mach 0.6: the file contradicts itself."""
    with pytest.raises(CoefficientsFileError, match=r"validity/mach.*max_mach = 0.6"):
        AeroModel(_with_max_mach(0.6))


# --- numbers a coefficients file must not hold ------------------------------------------------


@pytest.mark.parametrize(
    "path, literal",
    [
        (("coefficients", "CM", "parameters", "B", "value"), "NaN"),
        (("coefficients", "CL", "parameters", "A", "value"), "Infinity"),
        (("coefficients", "CD", "parameters", "B", "value"), "-Infinity"),
        (("coefficients", "CD", "parameters", "A", "value"), "1e999"),
        (("reference", "length", "value"), "NaN"),
        (("validity", "mach", "max"), "NaN"),
        (("validity", "alpha_deg", "min"), "NaN"),
        (("dynamic", "geometry", "span", "value"), "NaN"),
    ],
)
def test_non_finite_numbers_in_the_file_are_refused(tmp_path, path, literal):
    """NaN, ±Infinity (which Python's json reads by default) and 1e999 (read as inf) written
    into a copy of the bundled file: CoefficientsFileError naming the file and the key path."""
    marker = "__VALUE__"
    document = copy.deepcopy(DOCUMENT)
    parent = document
    for key in path[:-1]:
        parent = parent[key]
    parent[path[-1]] = marker
    file = tmp_path / "coefficients.json"
    file.write_text(json.dumps(document, indent=2).replace(f'"{marker}"', literal))
    with pytest.raises(CoefficientsFileError) as raised:
        AeroModel.from_json(file)
    message = str(raised.value)
    assert str(file) in message and "/".join(path) in message and "not finite" in message


def test_zero_span_is_refused(tmp_path):
    """A fin of zero span has no lift slope: refused on load, naming the key."""
    document = copy.deepcopy(DOCUMENT)
    document["dynamic"]["geometry"]["span"]["value"] = 0.0
    with pytest.raises(CoefficientsFileError, match="dynamic/geometry/span/value"):
        AeroModel.from_json(_write(tmp_path, document))


# --- files that are not UTF-8 JSON ------------------------------------------------------------


@pytest.mark.parametrize(
    "make",
    [
        lambda text: text.encode("utf-16"),  # with its BOM
        lambda text: text.encode("utf-16-le"),  # without
        lambda text: text.encode("utf-16-be"),
        lambda text: (ROOT / "fits" / "figures" / "fig5_lift_vs_mach.png").read_bytes(),  # binary
        lambda text: text.encode("latin-1", "replace") + b"\xff\xfe\xe9",  # not UTF-8
    ],
    ids=["utf-16-bom", "utf-16-le", "utf-16-be", "png", "latin-1"],
)
def test_binary_or_utf16_file_gets_one_message(tmp_path, make):
    """The bundled file re-encoded as UTF-16, a PNG, bytes that are not UTF-8: one
    CoefficientsFileError naming the file (not UnicodeDecodeError, not "not valid JSON")."""
    file = tmp_path / "coefficients.json"
    file.write_bytes(make(PATH.read_text()))
    with pytest.raises(CoefficientsFileError) as raised:
        AeroModel.from_json(file)
    message = str(raised.value)
    assert message.startswith(str(file)) and "UTF-8" in message
    error = raised.value  # one message: no decoding error chained under it
    assert error.__cause__ is None and (error.__context__ is None or error.__suppress_context__)


def test_utf8_bom_is_accepted(tmp_path):
    """RFC 8259 lets a parser ignore a UTF-8 byte-order mark."""
    file = tmp_path / "coefficients.json"
    file.write_bytes(b"\xef\xbb\xbf" + PATH.read_bytes())
    assert AeroModel.from_json(file).reference_length == DOCUMENT["reference"]["length"]["value"]


@pytest.mark.parametrize("depth", [100_000, 9])
def test_deep_nesting_gets_one_message(tmp_path, depth):
    """100,000 nested lists (Python's json raises RecursionError) and 9 (parses, but 12 levels
    deep is deeper than a coefficients file is) under variables.alpha: one CoefficientsFileError
    naming the file."""
    document = copy.deepcopy(DOCUMENT)
    document["variables"]["alpha"]["extra"] = "__DEEP__"  # the schema lets variables grow
    file = tmp_path / "coefficients.json"
    nested = "[" * depth + "]" * depth
    file.write_text(json.dumps(document).replace('"__DEEP__"', nested))
    with pytest.raises(CoefficientsFileError) as raised:
        AeroModel.from_json(file)
    message = str(raised.value)
    assert message.startswith(str(file)) and "nested" in message


# --- warnings ---------------------------------------------------------------------------------


def _recorded(call):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        call()
    return [w for w in caught if issubclass(w.category, ExtrapolationWarning)]


def test_alpha_extrapolation_warns_once_per_model():
    """|α| > 5° warns once (naming alpha); a second call does not; a new model warns again."""
    model = fresh_model()
    first = _recorded(lambda: model.coefficients(6.0, 0.5))
    assert len(first) == 1 and "alpha" in str(first[0].message)
    assert first[0].filename == __file__  # attributed to the caller
    assert _recorded(lambda: model.coefficients(-7.0, 0.5)) == []
    assert len(_recorded(lambda: fresh_model().coefficients(6.0, 0.5))) == 1


def test_mach_extrapolation_warns_once_per_quantity():
    """Mach outside 0.2…0.7 warns once, separately from α; loads() counts too."""
    model = fresh_model()
    first = _recorded(lambda: model.loads(2.0, 40.0, 0.0))  # Mach 0.12
    assert len(first) == 1 and "Mach" in str(first[0].message)
    assert _recorded(lambda: model.coefficients(2.0, 0.8)) == []
    alpha = _recorded(lambda: model.coefficients(np.array([1.0, 9.0]), 0.5))
    assert len(alpha) == 1 and "alpha" in str(alpha[0].message)
    assert _recorded(lambda: model.coefficients(9.0, 0.9)) == []


def test_inside_range_does_not_warn():
    """α within ±5° and Mach in [0.2, 0.7], edges included: no warning."""
    model = fresh_model()
    calls = [
        lambda: model.coefficients(5.0, 0.2),
        lambda: model.coefficients(-5.0, 0.7),
        lambda: model.coefficients(np.linspace(-5, 5, 11), np.linspace(0.2, 0.7, 11)),
        lambda: model.loads(3.0, 180.0, 1500.0, 0.1, 0.1),
    ]
    for call in calls:
        assert _recorded(call) == []


# --- immutability and repr --------------------------------------------------------------------


def test_model_is_immutable():
    """Setting any attribute, public or private, raises AttributeError."""
    model = fresh_model()
    for name in ("reference_area", "cg_from_nose", "_cg", "anything"):
        with pytest.raises(AttributeError):
            setattr(model, name, 1.0)
    assert model.cg_from_nose == pytest.approx(X_CG)


def test_repr_names_file_and_version():
    """repr shows the path and the schema version."""
    text = repr(shared_model())
    assert str(PATH) in text and DOCUMENT["schema_version"] in text


# --- signs ------------------------------------------------------------------------------------


@settings(max_examples=40, deadline=None)
@given(
    alpha=st.floats(0.1, 5.0),
    mach=st.floats(0.2, 0.7),
    rate=st.floats(0.01, 5.0),
    velocity=st.floats(70.0, 230.0),
)
def test_signs_of_a_stable_rocket(alpha, mach, rate, velocity):
    """This example is stable: CM > 0 for α > 0 (restoring), (C_M)_q > 0 for q > 0,
    (C_l)_p < 0 for p > 0; all flip with the sign of their input."""
    c = shared_model().coefficients(alpha, mach, rate, rate, velocity)
    assert c["CM"] > 0 and c["CM_q"] > 0 and c["Cl_p"] < 0
    n = shared_model().coefficients(-alpha, mach, -rate, -rate, velocity)
    assert n["CM"] < 0 and n["CM_q"] < 0 and n["Cl_p"] > 0


@pytest.mark.parametrize("p", [0.5, -2.0])
def test_rolling_moment_opposes_roll_rate(p):
    """The dimensional rolling moment has the sign opposite to p."""
    loads = shared_model().loads(1.0, 150.0, 1000.0, roll_rate=p)
    assert loads["rolling_moment"] * p < 0
    assert shared_model().loads(1.0, 150.0, 1000.0)["rolling_moment"] == 0.0
