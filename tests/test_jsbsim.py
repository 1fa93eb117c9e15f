"""The JSBSim export (tvcaero.export.jsbsim) flown in JSBSim and checked against AeroModel.

The example vehicle flies from its pad in JSBSim (the `jsbsim` wheel's FGFDMExec on the root
the export writes) in a wind that turns mid-flight and with a roll kick, so that α, both
transverse rates and the roll rate are excited. At every tenth frame after lift-off the
aerodynamic force and moment JSBSim applied (forces/fb[xyz]-aero-lbs, moments/[lmn]-aero-lbsft,
about the CG) must equal AeroModel at JSBSim's α, Mach, rates, airspeed, CG and density,
mapped into JSBSim's body axes here independently of the exporter (Gram–Schmidt for the lift
direction, the restoring moment about flow × lift, as tests/test_rocketpy.py does).
"""

from __future__ import annotations

import csv
import math
from xml.etree.ElementTree import Element, tostring

import numpy as np
import pytest

from conftest import ROOT

jsbsim = pytest.importorskip("jsbsim")

from tvcaero import AeroModel  # noqa: E402
from tvcaero.cli import main  # noqa: E402
from tvcaero.export import jsbsim_thrust  # noqa: E402
from tvcaero.export.formula_xml import FormulaError, formula_element, value_element  # noqa: E402
from tvcaero.export.jsbsim import write_jsbsim  # noqa: E402
from tvcaero.settings.english_units import (  # noqa: E402
    KG_M3_PER_SLUG_FT3,
    KG_PER_LB,
    M_PER_FT,
    M_PER_IN,
    N_PER_LBF,
)

pytestmark = pytest.mark.filterwarnings("ignore::tvcaero.model.evaluator.ExtrapolationWarning")

COEFFICIENTS = ROOT / "fits" / "coefficients.json"
VEHICLE = ROOT / "examples" / "data" / "vehicle.yaml"
CURVE = ROOT / "examples" / "data" / "thrust_curve.csv"
DT = 0.005
TOLERANCE = 1e-6
ROCKETPY_APOGEE = 3182.0  # m, examples/data/README.md (RocketPy 1.13, no wind)


@pytest.fixture(scope="module")
def model() -> AeroModel:
    return AeroModel.from_json(COEFFICIENTS)


@pytest.fixture(scope="module")
def root(tmp_path_factory):
    directory = tmp_path_factory.mktemp("jsbsim")
    return directory, write_jsbsim(COEFFICIENTS, VEHICLE, directory)


def _fly(root, wind=None, roll_rate=0.0, until_apogee=True, record=()):
    """Fly from the pad; returns the list of recorded property dicts, one per frame."""
    directory, name = root
    fdm = jsbsim.FGFDMExec(str(directory))
    fdm.set_debug_level(0)
    fdm.load_model(name)
    fdm.load_ic("launch", True)
    fdm["ic/p-rad_sec"] = roll_rate
    fdm.set_dt(DT)
    fdm.run_ic()
    fdm["fcs/throttle-cmd-norm[0]"] = 1.0
    frames, top = [], 0.0
    while fdm.get_sim_time() < 60.0:
        t = fdm.get_sim_time()
        if wind is not None:
            north, east = wind(t)
            fdm["atmosphere/wind-north-fps"] = north / M_PER_FT
            fdm["atmosphere/wind-east-fps"] = east / M_PER_FT
        fdm.run()
        frames.append({"t": fdm.get_sim_time(), **{p: fdm[p] for p in record}})
        height = fdm["position/h-agl-ft"]
        top = max(top, height)
        if until_apogee and height < top - 10.0:
            break
    return frames


FLOW = (
    "velocities/u-aero-fps",
    "velocities/v-aero-fps",
    "velocities/w-aero-fps",
    "velocities/p-aero-rad_sec",
    "velocities/q-aero-rad_sec",
    "velocities/r-aero-rad_sec",
    "velocities/mach",
    "atmosphere/rho-slugs_ft3",
    "inertia/cg-x-in",
    "forces/fbx-aero-lbs",
    "forces/fby-aero-lbs",
    "forces/fbz-aero-lbs",
    "moments/l-aero-lbsft",
    "moments/m-aero-lbsft",
    "moments/n-aero-lbsft",
    "position/h-agl-ft",
    "propulsion/engine[0]/thrust-lbs",
    "inertia/weight-lbs",
    "forces/fbx-gear-lbs",
)


def _wind(t: float) -> tuple[float, float]:
    """(north, east) [m/s]: 6 m/s from the west, turning to 8 m/s from the south-west at 4 s."""
    return (0.0, 6.0) if t < 4.0 else (5.6, 5.6)


@pytest.fixture(scope="module")
def windy(root):
    return _fly(root, wind=_wind, roll_rate=3.0, record=FLOW)


@pytest.fixture(scope="module")
def calm(root):
    return _fly(root, record=FLOW)


# ----------------------------------------------------------------------------------------------
# AeroModel in JSBSim's body axes, written out independently of the exporter

X = np.array([1.0, 0.0, 0.0])  # JSBSim's body x: along the axis, toward the nose


def expected_loads(model, frame, mutate=None):
    """(force [lbf], moment about the CG [lbf·ft]) in JSBSim's body axes from AeroModel at the
    frame's flow. `mutate` names a bug to build in (for the sensitivity check)."""
    velocity = np.array([frame[f"velocities/{c}-aero-fps"] for c in "uvw"])
    omega = np.array([frame[f"velocities/{c}-aero-rad_sec"] for c in "pqr"])
    speed = float(np.linalg.norm(velocity))
    flow = -velocity / speed
    crossflow = velocity - (velocity @ X) * X
    alpha = math.atan2(float(np.linalg.norm(crossflow)), float(velocity @ X))
    n = crossflow / np.linalg.norm(crossflow)
    lift_dir = X - (X @ flow) * flow  # Gram–Schmidt: normal to the flow, in the (axis, flow) plane
    lift_dir /= np.linalg.norm(lift_dir)
    axis = np.cross(flow, lift_dir)  # freestream × lift: the restoring sense of C_M
    pitch_rate = -float(omega @ axis)
    across = np.cross(X, n)
    across_rate = float(omega @ n)
    speed_m = speed * M_PER_FT
    alpha_deg = math.degrees(alpha)
    if mutate == "alpha in radians":
        alpha_deg = alpha
    if mutate == "damping rate off by 2":
        pitch_rate, across_rate = 2 * pitch_rate, 2 * across_rate
    if mutate == "speed in ft/s as m/s":
        speed_m = speed
    x_cg = frame["inertia/cg-x-in"] * M_PER_IN
    mach = frame["velocities/mach"]
    main = model.coefficients(alpha_deg, mach, pitch_rate, omega[0], speed_m, x_cg)
    side = model.coefficients(0.0, mach, across_rate, 0.0, speed_m, x_cg)
    area, length = model.reference_area / M_PER_FT**2, model.reference_length / M_PER_FT
    rho = frame["atmosphere/rho-slugs_ft3"]
    qs = 0.5 * rho * speed**2 * area
    sign = -1.0 if mutate == "C_m sign" else 1.0
    force = qs * (main["CL_total"] * lift_dir + main["CD_total"] * flow - side["CL_q"] * across)
    moment = (
        qs * length * (sign * main["CM_total"] * axis - side["CM_q"] * n + main["Cl_total"] * X)
    )
    return force, moment


def applied_loads(frame):
    force = np.array([frame[f"forces/fb{c}-aero-lbs"] for c in "xyz"])
    moment = np.array([frame[f"moments/{c}-aero-lbsft"] for c in "lmn"])
    return force, moment


def _relative(a, b) -> float:
    return float(np.linalg.norm(a - b) / np.linalg.norm(b))


def _flying(frames):
    """Every tenth frame after lift-off, with airflow and crossflow."""
    pad = frames[0]["position/h-agl-ft"]
    airborne = [
        f
        for f in frames
        if f["forces/fbx-gear-lbs"] == 0.0
        and f["position/h-agl-ft"] > pad + 1.0
        and math.hypot(f["velocities/v-aero-fps"], f["velocities/w-aero-fps"]) > 0
    ]
    return airborne[::10]


# ----------------------------------------------------------------------------------------------
# The cross-check


def test_applied_loads_equal_aeromodel_in_flight(windy, model):
    """What JSBSim applied is AeroModel, at 500+ states in burn and coast, signs included."""
    states = _flying(windy)
    worst = 0.0
    for frame in states:
        force, moment = expected_loads(model, frame)
        applied_force, applied_moment = applied_loads(frame)
        worst = max(worst, _relative(applied_force, force), _relative(applied_moment, moment))
    assert worst < TOLERANCE, worst
    assert len(states) >= 500
    times = [f["t"] for f in states]
    assert min(times) < 2.0 and max(times) > 20.0  # boost, sustain and coast
    # the states exercise both transverse planes and the roll damping
    assert max(abs(f["velocities/q-aero-rad_sec"]) for f in states) > 0.05
    assert max(abs(f["velocities/r-aero-rad_sec"]) for f in states) > 0.05
    assert max(abs(f["velocities/p-aero-rad_sec"]) for f in states) > 0.5


@pytest.mark.parametrize(
    "bug",
    ["C_m sign", "alpha in radians", "damping rate off by 2", "speed in ft/s as m/s"],
)
def test_the_cross_check_catches(windy, model, bug):
    """Each named exporter bug would move the loads far beyond the tolerance at these states:
    a wrong sign of C_m (C_m = +C_M), α in radians where the fits take degrees, a missing
    factor 2 in the damping's rate (q·d/2V read as q·d/V), a ft/s-for-m/s slip in V."""
    worst = 0.0
    for frame in _flying(windy):
        force, moment = expected_loads(model, frame, mutate=bug)
        applied_force, applied_moment = applied_loads(frame)
        worst = max(worst, _relative(applied_force, force), _relative(applied_moment, moment))
    assert worst > 1e3 * TOLERANCE, (bug, worst)


def test_prediction_draw_is_what_jsbsim_applies(tmp_path, model):
    """A prediction draw's C·(1 + e + z·σ_mf(α, M)) is in the export: a model-form term of 5 %
    (growing outside the fitted range) and e, z of a few per cent, flown in the windy case;
    the loads JSBSim applies equal the scattered AeroModel's at states inside and outside the
    fitted range, and are far from the unscattered model's."""
    import copy

    from tvcaero.export.jsbsim import write_root
    from tvcaero.export.vehicle import read_vehicle

    document = copy.deepcopy(dict(model.document))
    for name in ("CL", "CD", "CM"):
        document["coefficients"][name]["prediction"]["model_form_percent"] = 5.0
    drawn = AeroModel(document, "x").scattered(
        {"CL": (0.02, 1.5), "CD": (-0.03, -1.0), "CM": (0.01, 2.0)}
    )
    directory = tmp_path / "drawn"
    name = write_root(drawn, read_vehicle(VEHICLE), directory, "x")
    states = _flying(_fly((directory, name), wind=_wind, roll_rate=3.0, record=FLOW))
    worst, apart, outside = 0.0, math.inf, 0
    for frame in states:
        applied = applied_loads(frame)
        expected = expected_loads(drawn, frame)
        worst = max(worst, *(_relative(a, b) for a, b in zip(applied, expected, strict=True)))
        nominal = expected_loads(model, frame)
        apart = min(apart, _relative(applied[0], nominal[0]))
        outside += frame["velocities/mach"] < 0.2
    assert worst < TOLERANCE, worst
    assert apart > 1e3 * TOLERANCE, apart
    assert outside >= 10  # the model-form term grows there


def test_xml_text_is_what_elementtree_writes(model):
    """The export's files are the text ElementTree.write gives with encoding="utf-8" and its
    XML declaration (the serialisation xml_text replaces), byte for byte."""
    import io
    from xml.etree.ElementTree import ElementTree

    from tvcaero.export.jsbsim import aircraft, xml_text
    from tvcaero.export.vehicle import read_vehicle

    element = aircraft(model, read_vehicle(VEHICLE), "n", "m", "x")
    text = xml_text(element)
    buffer = io.BytesIO()
    ElementTree(element).write(buffer, encoding="utf-8", xml_declaration=True)
    assert text == buffer.getvalue().decode("utf-8") + "\n"


def test_mass_and_cg_through_the_burn(calm, model):
    """Lift-off 23.50 kg with the CG at 60 in (the coefficients' cg_from_nose); burnout
    19.50 kg at 55.04 in (examples/data/vehicle.yaml): catches lb/kg and in/m slips."""
    first, last = calm[0], calm[-1]
    assert first["inertia/weight-lbs"] * KG_PER_LB == pytest.approx(23.499, abs=2e-3)
    assert first["inertia/cg-x-in"] * M_PER_IN == pytest.approx(model.cg_from_nose, abs=2e-4)
    assert last["inertia/weight-lbs"] * KG_PER_LB == pytest.approx(19.5, abs=1e-3)
    # (16.9·1.2826 + 2.6·2.1484)/19.5 = 1.39804 m
    assert last["inertia/cg-x-in"] * M_PER_IN == pytest.approx(1.39804, abs=1e-5)


# ----------------------------------------------------------------------------------------------
# The thrust curve


def _curve():
    with CURVE.open() as f:
        rows = list(csv.reader(f))[1:]
    return np.array([float(t) for t, _ in rows]), np.array([float(f) for _, f in rows])


def test_thrust_table_integrates_to_the_curve():
    """The table integrated on its own (t = ∫ Isp/F dW over each linear piece, impulse
    Isp·W) against the CSV integrated by the trapezoid rule: impulse and burn time to 0.5 %."""
    t, f = _curve()
    impulse = float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(t)))  # 7446 N·s
    table = jsbsim_thrust.thrust_table(list(t), list(f), 3.9989529, "curve")
    burned = np.array([w for w, _ in table.rows])
    thrust = np.array([x for _, x in table.rows])
    dw, f0, f1 = np.diff(burned), thrust[:-1], thrust[1:]
    equal = np.isclose(f0, f1)
    ratio = np.where(equal, 1.0, np.log(f1 / f0) / np.where(equal, 1.0, f1 - f0))
    duration = table.isp * dw * np.where(equal, 1.0 / f0, ratio)
    burn_time = table.buildup_time + float(duration.sum())
    assert table.isp * burned[-1] * N_PER_LBF == pytest.approx(impulse, rel=1e-12)
    assert impulse == pytest.approx(7446.0, abs=1.0)
    assert burn_time == pytest.approx(t[-1], rel=5e-3)


def test_jsbsim_motor_delivers_the_curve(calm):
    """JSBSim's thrust summed over its frames: the curve's impulse and burn time to 0.5 %."""
    t, f = _curve()
    impulse = float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(t)))
    thrust = np.array([fr["propulsion/engine[0]/thrust-lbs"] for fr in calm]) * N_PER_LBF
    times = np.array([fr["t"] for fr in calm])
    assert float(thrust.sum()) * DT == pytest.approx(impulse, rel=5e-3)
    assert float(times[thrust > 0].max()) == pytest.approx(t[-1], rel=5e-3)
    # mid-sustain (5 s: 350 + 70·2.8/5.5 = 385.6 N on the curve, JSBSim 0.011 s early)
    at_five = thrust[np.argmin(np.abs(times - 5.0))]
    assert at_five == pytest.approx(np.interp(5.0, t, f), rel=1e-3)


# ----------------------------------------------------------------------------------------------
# The flight


def test_flight_leaves_the_pad_and_reaches_the_rocketpy_apogee(calm):
    """No wind: off the pad contacts within 0.1 s, apogee within 2 % of RocketPy's 3182 m."""
    lifted = next(f["t"] for f in calm if f["forces/fbx-gear-lbs"] == 0.0 and f["t"] > 0.01)
    assert lifted < 0.1
    apogee = max(f["position/h-agl-ft"] for f in calm) * M_PER_FT
    assert apogee == pytest.approx(ROCKETPY_APOGEE, rel=0.02), apogee
    mach = max(f["velocities/mach"] for f in calm)
    assert 0.6 < mach < 0.7


def test_density_is_the_standard_atmosphere(calm):
    """JSBSim's density is that of the ICAO atmosphere AeroModel.loads uses (to 1e-4)."""
    from tvcaero.aero.atmosphere import standard_atmosphere

    for frame in calm[::500]:
        height = frame["position/h-agl-ft"] * M_PER_FT
        rho = frame["atmosphere/rho-slugs_ft3"] * KG_M3_PER_SLUG_FT3
        assert rho == pytest.approx(standard_atmosphere(height).density, rel=1e-4)


# ----------------------------------------------------------------------------------------------
# The formula translation and the command line


def _xml(formula: str) -> str:
    parent = Element("function")
    bindings = {
        "alpha": lambda p: value_element(p, 2.0),
        "A": lambda p: value_element(p, 0.5),
    }
    formula_element(parent, formula, bindings, "test")
    return tostring(parent, encoding="unicode")


def test_formula_translation_by_hand():
    assert _xml("A * abs(alpha) + -1") == (
        "<function><sum><product><value>0.5</value><abs><value>2.0</value></abs></product>"
        "<product><value>-1.0</value><value>1.0</value></product></sum></function>"
    )
    assert _xml("sqrt(1 - alpha**2) / A") == (
        "<function><quotient><sqrt><difference><value>1.0</value><pow><value>2.0</value>"
        "<value>2.0</value></pow></difference></sqrt><value>0.5</value></quotient></function>"
    )


@pytest.mark.parametrize(
    "formula",
    ["__import__('os').system('true')", "alpha.real", "exp(alpha)", "alpha > 1", "beta * 2", "'a'"],
)
def test_formula_translation_refuses_what_is_not_a_formula(formula):
    with pytest.raises(FormulaError, match="cannot export"):
        _xml(formula)


def test_cli_export_prints_the_name(tmp_path, capsys):
    assert main(["export", "jsbsim", "--coefficients", str(COEFFICIENTS), "--vehicle",
                 str(VEHICLE), "--output", str(tmp_path)]) == 0  # fmt: skip
    assert capsys.readouterr().out == "tvcaero_example_vehicle\n"
    assert (tmp_path / "aircraft/tvcaero_example_vehicle/tvcaero_example_vehicle.xml").is_file()
    assert (tmp_path / "engine/thrust_curve.xml").is_file()
