"""Thrust-vector control (issue 14): the vehicle file's tvc block, the JSBSim actuator
channel, the pitch-plane linear model, the gain schedule and the closed-loop flight.

Independent routes: the tvc values typed from examples/data/vehicle.yaml; the actuator's lag,
rate limit and clip from JSBSim's own response to steps; the derivatives by finite
differences of AeroModel.loads (forces in newtons, another step and route than the module's
coefficient differences); the short-period roots by the textbook's closed-form expressions;
the margins by closing the loop at the margin's gain; the linear model against a gimbal step
flown in JSBSim.
"""

from __future__ import annotations

import math
import shutil

import numpy as np
import pytest
from scipy.optimize import curve_fit

from conftest import ROOT, committed_bytes
from tvcaero import AeroModel
from tvcaero.aero.atmosphere import standard_atmosphere
from tvcaero.errors import ConfigError
from tvcaero.export.vehicle import read_vehicle
from tvcaero.model.evaluator import ExtrapolationWarning

jsbsim = pytest.importorskip("jsbsim")
control = pytest.importorskip("control")

from tvcaero.control import design, dispersions, flight  # noqa: E402
from tvcaero.control.closed_loop import FLIGHTS, plan, three_flights  # noqa: E402
from tvcaero.control.linear import Condition, pitch_model, short_period  # noqa: E402
from tvcaero.export.jsbsim import GIMBAL_COMMANDS, GIMBAL_POSITIONS, write_jsbsim  # noqa: E402
from tvcaero.settings.english_units import (  # noqa: E402
    KG_M2_PER_SLUG_FT2,
    KG_PER_SLUG,
    M_PER_FT,
    M_PER_IN,
    N_PER_LBF,
    PA_PER_PSF,
)

pytestmark = pytest.mark.filterwarnings("ignore::tvcaero.model.evaluator.ExtrapolationWarning")

COEFFICIENTS = ROOT / "fits" / "coefficients.json"
VEHICLE = ROOT / "examples" / "data" / "vehicle.yaml"
#: A sustain-phase condition of the example's calm flight (JSBSim at t = 3 s).
SUSTAIN = Condition(209.3, 411.0, 20.53, 9.324, 1.4351, 2.33, 411.0)


@pytest.fixture(scope="module")
def model() -> AeroModel:
    return AeroModel.from_json(COEFFICIENTS)


@pytest.fixture(scope="module")
def spec():
    return read_vehicle(VEHICLE)


# ---------------------------------------------------------------------------------- tvc block


def test_tvc_block_in_si(spec):
    # typed from examples/data/vehicle.yaml: 5 deg, 150 deg/s, 20 ms, 2.33 m, 100 Hz
    assert spec.tvc.gimbal_limit == pytest.approx(5 * math.pi / 180, rel=1e-12)
    assert spec.tvc.rate_limit == pytest.approx(150 * math.pi / 180, rel=1e-12)
    assert spec.tvc.time_constant == pytest.approx(0.020, rel=1e-12)
    assert spec.tvc.gimbal_from_nose == 2.33
    assert spec.tvc.sample_rate == 100.0


def _bad_vehicle(tmp_path, old: str, new: str):
    target = tmp_path / "vehicle.yaml"
    text = VEHICLE.read_text(encoding="utf-8")
    assert old in text
    target.write_text(text.replace(old, new), encoding="utf-8")
    shutil.copy(VEHICLE.parent / "thrust_curve.csv", tmp_path)
    line = next(i for i, t in enumerate(target.read_text().splitlines(), 1) if new in t)
    return target, line


@pytest.mark.parametrize(
    ("old", "new", "words"),
    [
        ("gimbal_limit: 5 deg", "gimbal_limit: 5 ", ["tvc.gimbal_limit", "with a unit", "5 deg"]),
        ("gimbal_limit: 5 deg", "gimbal_limit: '5'", ["tvc.gimbal_limit", "no unit", "5 deg"]),
        ("rate_limit: 150 deg/s", "rate_limit: 150 m", ["tvc.rate_limit", "angular velocity"]),
        ("time_constant: 20 ms", "time_constant: -20 ms", ["tvc.time_constant", "positive"]),
        ("sample_rate: 100 Hz", "sample_rte: 100 Hz", ["unknown key", "sample_rte"]),
    ],
)
def test_tvc_block_errors_name_file_line_key(tmp_path, old, new, words):
    path, line = _bad_vehicle(tmp_path, old, new)
    with pytest.raises(ConfigError) as error:
        read_vehicle(path)
    message = str(error.value)
    assert str(path) in message
    assert f"line {line}" in message
    for word in words:
        assert word in message


def test_without_tvc_block_no_actuator(tmp_path):
    text = VEHICLE.read_text(encoding="utf-8")
    start, end = text.index("tvc:"), text.index("launch:")
    (tmp_path / "vehicle.yaml").write_text(text[:start] + text[end:], encoding="utf-8")
    shutil.copy(VEHICLE.parent / "thrust_curve.csv", tmp_path)
    assert read_vehicle(tmp_path / "vehicle.yaml").tvc is None
    name = write_jsbsim(COEFFICIENTS, tmp_path / "vehicle.yaml", tmp_path / "root")
    xml = (tmp_path / "root" / "aircraft" / name / f"{name}.xml").read_text()
    assert "<actuator" not in xml and "<pure_gain" in xml


# ------------------------------------------------------------------------- actuator channel


@pytest.fixture(scope="module")
def root(tmp_path_factory):
    directory = tmp_path_factory.mktemp("tvc")
    return str(directory), write_jsbsim(COEFFICIENTS, VEHICLE, directory)


def _gimbal_steps(root, command: float, steps: int, dt: float = 0.001):
    fdm = flight.start(*root, dt=dt)
    for _ in range(400):  # 0.4 s of boost: in flight, off the pad
        fdm.run()
    fdm[GIMBAL_COMMANDS[0]] = command
    positions = []
    for _ in range(steps):
        fdm.run()
        positions.append((fdm[GIMBAL_POSITIONS[0]], fdm["propulsion/engine[0]/pitch-angle-rad"]))
    return np.array(positions)


def test_actuator_rate_limit_and_clip(root, spec):
    """A 1 rad command: the gimbal slews at the rate limit, then stops at the limit. (The
    command is clipped to the limit first: the lag asks for (limit − y)/τ, above the rate
    limit until y = limit − rate·τ, 13 ms in, then closes on it with the lag's τ.)"""
    positions = _gimbal_steps(root, 1.0, 300)
    rated = (spec.tvc.gimbal_limit - spec.tvc.rate_limit * spec.tvc.time_constant) / (
        spec.tvc.rate_limit * 0.001
    )
    assert int(rated) == 13
    slope = np.diff(positions[: int(rated), 0]) / 0.001
    assert slope == pytest.approx(spec.tvc.rate_limit, rel=1e-9)
    assert positions[-1, 0] == pytest.approx(spec.tvc.gimbal_limit, rel=1e-6)
    assert positions[:, 0].max() <= spec.tvc.gimbal_limit * (1 + 1e-12)
    assert np.array_equal(positions[:, 0], positions[:, 1])  # engine angle: no misalignment


def test_actuator_lag_is_the_time_constant(root, spec):
    """A small step (far below the rate limit): JSBSim's lag filter C1/(s + C1), C1 = 1/τ,
    discretised by Tustin's rule (FGLagFilter: y_n = a(x_n + x_{n−1}) + b y_{n−1},
    a = C1 dt/(2 + C1 dt), b = (2 − C1 dt)/(2 + C1 dt)); it reaches 1 − 1/e at t ≈ τ."""
    command, dt, tau = 1e-4, 0.001, spec.tvc.time_constant
    positions = _gimbal_steps(root, command, 100, dt)[:, 0] / command
    c1 = 1 / tau
    a, b = c1 * dt / (2 + c1 * dt), (2 - c1 * dt) / (2 + c1 * dt)
    expected, y, x_before = [], 0.0, 0.0
    for _ in range(100):
        y = a * (1.0 + x_before) + b * y
        x_before = 1.0
        expected.append(y)
    assert positions == pytest.approx(expected, rel=1e-9)
    reached = np.interp(1 - math.exp(-1), positions, np.arange(1, 101) * dt)
    assert reached == pytest.approx(tau, rel=0.05)


def test_command_beyond_the_stop_does_not_wind_the_actuator_up(root, spec):
    """A command of twice the limit held 0.3 s, then 0: the gimbal comes off the stop on the
    same steps as after a command of exactly the limit (the command is clipped before the
    lag; clipped after it only, the lag's state runs on past the stop and holds the gimbal
    there ~30 ms after the release)."""
    limit = spec.tvc.gimbal_limit

    def release(command: float) -> np.ndarray:
        fdm = flight.start(*root, dt=0.001)
        for _ in range(400):
            fdm.run()
        fdm[GIMBAL_COMMANDS[0]] = command
        for _ in range(300):
            fdm.run()
        fdm[GIMBAL_COMMANDS[0]] = 0.0
        positions = []
        for _ in range(60):
            fdm.run()
            positions.append(fdm[GIMBAL_POSITIONS[0]])
        return np.array(positions)

    over, at = release(2 * limit), release(limit)
    assert at[0] < limit * (1 - 1e-3)  # off the stop on the first step
    assert over == pytest.approx(at, rel=1e-12, abs=1e-15)


def test_misalignment_adds_to_the_thrust_angle(root):
    fdm = flight.start(*root, dt=0.001)
    fdm["fcs/tvcaero/misalignment-pitch-rad"] = 0.004
    fdm[GIMBAL_COMMANDS[0]] = 0.01
    for _ in range(400):
        fdm.run()
    position = fdm[GIMBAL_POSITIONS[0]]
    assert position == pytest.approx(0.01, rel=1e-6)
    assert fdm["propulsion/engine[0]/pitch-angle-rad"] == pytest.approx(position + 0.004, rel=1e-12)


# ----------------------------------------------------------------------------- linear model


def _loads_derivatives(model, c: Condition, step_deg: float = 2e-4):
    """C_Lα, C_Mα [1/rad] about the condition's CG from AeroModel.loads in newtons (a small
    step: the C_M model's C·|α| term makes the central difference's error O(step))."""
    up = model.loads(step_deg, c.velocity, c.altitude, x_cg=c.x_cg)
    down = model.loads(-step_deg, c.velocity, c.altitude, x_cg=c.x_cg)
    qs = up["dynamic_pressure"] * model.reference_area
    per = 2 * math.radians(step_deg)
    cl = (up["lift"] - down["lift"]) / per / qs
    cm = (up["pitching_moment"] - down["pitching_moment"]) / per / (qs * model.reference_length)
    return cl, cm


def test_derivatives_match_finite_differences_of_loads(model):
    pitch = pitch_model(model, SUSTAIN)
    cl, cm = _loads_derivatives(model, SUSTAIN)
    assert pitch.derivatives.CL_alpha == pytest.approx(cl, rel=1e-5)
    assert pitch.derivatives.CM_alpha == pytest.approx(cm, rel=1e-5)
    assert cm > 0  # the example vehicle is statically stable (restoring C_M)


def test_short_period_roots_by_hand(model):
    """ω² = Z_α·(−M_q) − M_α(1 − Z_q), 2ζω = Z_α − M_q with every term computed here."""
    c = SUSTAIN
    cl, cm = _loads_derivatives(model, c)
    rates = model.rate_derivatives(c.mach, x_cg=c.x_cg)
    rho = standard_atmosphere(c.altitude).density
    qbar = 0.5 * rho * c.velocity**2
    s, d = model.reference_area, model.reference_length
    z_alpha = (qbar * s * cl + c.thrust) / (c.mass * c.velocity)
    z_q = qbar * s * rates["CL_qhat"] * d / (2 * c.velocity) / (c.mass * c.velocity)
    m_alpha = -qbar * s * d * cm / c.inertia
    m_q = -qbar * s * d * rates["CM_qhat"] * d / (2 * c.velocity) / c.inertia
    omega = math.sqrt(z_alpha * -m_q - m_alpha * (1 - z_q))
    zeta = (z_alpha - m_q) / (2 * omega)
    mode = short_period(pitch_model(model, c))
    assert mode.frequency == pytest.approx(omega, rel=1e-5)
    assert mode.damping == pytest.approx(zeta, rel=1e-5)
    assert mode.time_to_double is None
    # the gimbal column: −T/(mV) and −T·l/I
    pitch = pitch_model(model, c)
    assert pitch.B[0, 0] == pytest.approx(-c.thrust / (c.mass * c.velocity), rel=1e-12)
    assert pitch.B[1, 0] == pytest.approx(-c.thrust * (2.33 - c.x_cg) / c.inertia, rel=1e-12)


def test_unstable_vehicle_time_to_double(model):
    """With the CG moved aft of the centre of pressure the mode diverges: λ from the
    closed-form root of s² + 2ζω s + ω² = 0 with ω² < 0."""
    c = Condition(209.3, 411.0, 20.53, 9.324, 2.20, 2.33, 411.0)
    pitch = pitch_model(model, c)
    a = pitch.A[:2, :2]
    trace, det = a[0, 0] + a[1, 1], a[0, 0] * a[1, 1] - a[0, 1] * a[1, 0]
    assert det < 0
    growth = (trace + math.sqrt(trace**2 - 4 * det)) / 2
    mode = short_period(pitch)
    assert math.isnan(mode.frequency)
    assert mode.time_to_double == pytest.approx(math.log(2) / growth, rel=1e-9)


def _step_response(root, step: float, dt: float = 0.001, t_step: float = 4.0):
    fdm = flight.start(*root, dt=dt)
    q, times, condition = [], [], None
    while fdm.get_sim_time() < t_step + 2.5:
        if condition is None and fdm.get_sim_time() >= t_step - 1e-9:
            condition = Condition(
                velocity=fdm["velocities/vt-fps"] * M_PER_FT,
                altitude=fdm["position/h-sl-ft"] * M_PER_FT,
                mass=fdm["inertia/mass-slugs"] * KG_PER_SLUG,
                inertia=fdm["inertia/iyy-slugs_ft2"] * KG_M2_PER_SLUG_FT2,
                x_cg=fdm["inertia/cg-x-in"] * M_PER_IN,
                x_gimbal=2.33,
                thrust=fdm["propulsion/engine[0]/thrust-lbs"] * N_PER_LBF,
            )
            fdm[GIMBAL_COMMANDS[0]] = step
        fdm.run()
        times.append(fdm.get_sim_time())
        q.append(fdm["velocities/q-rad_sec"])
    return np.array(times), np.array(q), condition


def _fitted_mode(root, model, dt: float):
    """A 0.2° gimbal step in the sustain phase (t = 4 s, Mach 0.62, calm) flown at step `dt`:
    (natural frequency, damping ratio) fitted to the pitch-rate response minus that of the
    same flight without the step (a damped oscillation), and the linear model's short period
    at the step's condition."""
    t, q_step, condition = _step_response(root, math.radians(0.2), dt)
    _, q_free, _ = _step_response(root, 0.0, dt)
    response, start = q_step - q_free, 4.1  # after the actuator's transient (5 τ)
    window = t > start

    def oscillation(t, amplitude, sigma, omega_d, phase, offset):
        return (
            amplitude * np.exp(-sigma * (t - start)) * np.sin(omega_d * (t - start) + phase)
            + offset
        )

    guess = [np.abs(response[window]).max(), 1.0, 14.0, 0.0, 0.0]
    (_, sigma, omega_d, *_), _ = curve_fit(oscillation, t[window], response[window], p0=guess)
    omega = math.hypot(omega_d, sigma)
    return omega, sigma / omega, short_period(pitch_model(model, condition))


def test_linear_model_predicts_jsbsim_gimbal_step(root, model):
    """At dt = 1 ms the step's frequency and damping are the linear model's within 10 %."""
    omega, zeta, mode = _fitted_mode(root, model, 0.001)
    assert omega == pytest.approx(mode.frequency, rel=0.10)
    assert zeta == pytest.approx(mode.damping, rel=0.10)


def test_step_damping_at_the_flight_step(root, model):
    """At the flights' step DT (2.5 ms) the damping is the linear model's within 2 %: attitude
    and rates both integrated by Adams–Bashforth 2 (the attitude integrated rectangularly,
    JSBSim's default, puts it 9 % low; measured 1.0 % low with AB2)."""
    omega, zeta, mode = _fitted_mode(root, model, flight.DT)
    assert zeta == pytest.approx(mode.damping, rel=0.02)
    assert omega == pytest.approx(mode.frequency, rel=0.02)


# --------------------------------------------------------------------------------- schedule


@pytest.fixture(scope="module")
def example(tmp_path_factory, model, spec):
    p = plan(model, spec, tmp_path_factory.mktemp("plan"), str(COEFFICIENTS))
    return p, three_flights(p)


def test_coast_recording_gives_the_full_records_outcome(example, spec):
    """A flight recording only COAST_COLUMNS after burnout (the Monte Carlo's) has the outcome
    of the same flight recorded in full, every field equal; the other columns are NaN from
    the step after the thrust first reads 0 on, and the recorded ones are the full record's."""
    from dataclasses import asdict

    from tvcaero.control.closed_loop import setup as setup_of

    p, _ = example
    full = flight.fly(setup_of(p, True, columns=flight.OUTCOME_COLUMNS))
    coast = flight.fly(
        setup_of(p, True, columns=flight.OUTCOME_COLUMNS, coast=flight.COAST_COLUMNS)
    )
    assert asdict(flight.outcome(coast, spec.tvc, p.reference, p.model)) == asdict(
        flight.outcome(full, spec.tvc, p.reference, p.model)
    )
    thrust = full["thrust"]
    lit = int(np.flatnonzero(thrust > 0)[0])
    first = lit + int(np.flatnonzero(thrust[lit:] <= 0)[0])
    assert np.isnan(coast["theta"][first + 1 :]).all()
    assert not np.isnan(coast["theta"][: first + 1]).any()
    assert len(thrust) - first > 2 * first  # the coast is most of the flight
    for name in ("time", *flight.COAST_COLUMNS):
        assert np.array_equal(coast[name], full[name]), name


def test_schedule_margins(example, spec):
    p, _ = example
    q = [g.dynamic_pressure for g in p.gains]
    assert q == sorted(q) and len(q) == 8 and q[-1] > 20_000
    for g in p.gains:
        assert g.gain_margin_db >= design.GAIN_MARGIN_DB
        assert g.phase_margin_deg >= design.PHASE_MARGIN_DEG


def test_gain_margin_is_where_the_loop_goes_unstable(model, spec):
    """Closing the loop with its gain scaled by the gain margin puts a closed-loop pole on
    the imaginary axis; 0.9 × that keeps every pole in the left half-plane."""
    moment_max = 411.0 * (2.33 - SUSTAIN.x_cg) * spec.tvc.gimbal_limit
    gains = design.design(model, SUSTAIN, moment_max, spec.tvc)
    pitch = pitch_model(model, SUSTAIN)
    loop = design.loop(
        pitch, SUSTAIN, spec.tvc, gains.integral, gains.proportional, gains.derivative
    )
    k = 10 ** (gains.gain_margin_db / 20)

    def worst(scale):
        return max(p.real for p in control.poles(control.feedback(scale * loop, 1)))

    assert abs(worst(k)) < 1e-3
    assert worst(0.9 * k) < 0


# ------------------------------------------------------------------------------ closed loop


def test_closed_loop_holds_attitude_within_the_gimbal_limit(example, spec):
    """In the example's 3 m/s crosswind with the 0.25° misalignment, off the rail: TVC on
    stays within the gimbal limit and holds the reference attitude to 0.5° over the powered
    flight, a peak error at least 5× below the fins-only flight's, and its peak q̄·α (the
    load) at least 2× below it."""
    _, flights = example
    fins, tvc, vacuum = (flights[label][1] for label in FLIGHTS)
    limit = math.degrees(spec.tvc.gimbal_limit)
    assert tvc.peak_gimbal_deg < limit and tvc.time_at_gimbal_limit_s == 0
    assert fins.peak_gimbal_deg == 0
    assert tvc.peak_error_deg < 0.5
    assert fins.peak_error_deg >= 5 * tvc.peak_error_deg
    assert fins.peak_qbar_alpha_kpa_deg >= 2 * tvc.peak_qbar_alpha_kpa_deg
    # without aerodynamics only the misalignment is trimmed: the gimbal sits near −0.25°
    record = flights[FLIGHTS[2]][0]
    during = (record["time"] > 3.0) & (record["time"] < 7.5)
    assert np.median(record["gimbal_pitch"][during]) == pytest.approx(-math.radians(0.25), rel=0.05)
    assert vacuum.apogee_m > tvc.apogee_m  # no drag


def _commanded_flight(tmp_path, model, spec, amplitude: float, frequency: float, start: float):
    """A flight whose pitch command is the known δ_cmd(t) = amplitude·sin(2π f (t − start))
    for start ≤ t < start + 1 s and 0 otherwise (a ``<system>`` on the simulation time in
    place of the controller; yaw 0): its record, with the commands, in the Monte Carlo's
    columns."""
    from xml.etree.ElementTree import Element, SubElement

    from tvcaero.export.jsbsim import write_root

    t = "simulation/sim-time-sec"

    def node(parent, tag, *children):
        element = SubElement(parent, tag)
        for child in children:
            if isinstance(child, str):
                SubElement(element, "property").text = child
            elif isinstance(child, float):
                SubElement(element, "value").text = repr(child)
            else:
                child(element)
        return element

    def nest(tag, *children):
        return lambda parent: node(parent, tag, *children)

    system = Element("system", name="known command")
    channel = SubElement(system, "channel", name="known command")
    pitch = SubElement(channel, "fcs_function", name="fcs/test/pitch-command")
    wave = nest(
        "product",
        amplitude,
        nest("sin", nest("product", 2 * math.pi * frequency, nest("difference", t, start))),
    )
    window = nest("lt", nest("abs", nest("difference", t, start + 0.5)), 0.5)
    node(SubElement(pitch, "function"), "ifthen", window, wave, 0.0)
    SubElement(pitch, "output").text = GIMBAL_COMMANDS[0]
    yaw = SubElement(channel, "fcs_function", name="fcs/test/yaw-command")
    SubElement(SubElement(yaw, "function"), "value").text = "0.0"
    SubElement(yaw, "output").text = GIMBAL_COMMANDS[1]
    name = write_root(model, spec, tmp_path, str(COEFFICIENTS), controller=system)
    setup = flight.Setup(
        root=str(tmp_path), name=name, rail_length=spec.rail_length,
        columns=flight.OUTCOME_COLUMNS, coast=flight.COAST_COLUMNS,
    )  # fmt: skip
    return flight.fly(setup)


def _actuator(command: np.ndarray, tvc, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """The gimbal channel by hand, step by step: the command clipped to ± the limit, JSBSim's
    Tustin lag y_n = a(x_n + x_{n−1}) + b y_{n−1} (a = C1 dt/(2 + C1 dt), b = (2 − C1 dt)/
    (2 + C1 dt), C1 = 1/τ) and the rate limiter moving its output toward y_n by at most
    rate·dt: the positions and whether each step was rate-limited."""
    c1 = 1.0 / tvc.time_constant
    a, b = c1 * dt / (2 + c1 * dt), (2 - c1 * dt) / (2 + c1 * dt)
    x_before = y = out = 0.0
    positions, limited = [], []
    for x in np.clip(command, -tvc.gimbal_limit, tvc.gimbal_limit):
        y = a * (x + x_before) + b * y
        x_before = x
        step = y - out
        limited.append(abs(step) > tvc.rate_limit * dt)
        out += float(np.clip(step, -tvc.rate_limit * dt, tvc.rate_limit * dt))
        positions.append(out)
    return np.array(positions), np.array(limited)


@pytest.mark.parametrize("frequency", [2.0, 4.0])
def test_time_at_the_limits_of_a_known_command(tmp_path, model, spec, example, frequency):
    """A command of twice the gimbal limit, sin(2π f t) for 1 s of the burn: the controller
    asks for more than the limit while |sin| ≥ 1/2, 2/3 of the time (to within a step at
    each of the 4f edges): time_at_gimbal_limit_s is 2/3 s, though the lagged gimbal never
    quite reaches its stop (the position within 1e-9 of the limit counted about none of
    it). The rate-limited time is the steps where the channel by hand (:func:`_actuator`,
    its positions JSBSim's to 1e-12 rad) is rate-limited: none at 2 Hz (the clipped
    command's slope, at most 2π·2·10°/s = 126°/s, is below the 150°/s limit), some at 4 Hz."""
    p, _ = example
    tvc = spec.tvc
    record = _commanded_flight(tmp_path, model, spec, 2 * tvc.gimbal_limit, frequency, 2.0)
    burning = record["thrust"] > 0
    command = record["command_pitch"][burning]
    expected_command = np.where(
        np.abs(record["time"][burning] - 2.5) < 0.5,
        2 * tvc.gimbal_limit * np.sin(2 * math.pi * frequency * (record["time"][burning] - 2.0)),
        0.0,
    )
    lagging = np.abs(command - expected_command).max()
    assert lagging < 2 * tvc.gimbal_limit * 2 * math.pi * frequency * flight.DT  # ≤ a step
    result = flight.outcome(record, tvc, p.reference, p.model)
    assert result.time_at_gimbal_limit_s == pytest.approx(2 / 3, abs=4 * frequency * flight.DT)
    assert result.peak_gimbal_deg < math.degrees(tvc.gimbal_limit) * (1 - 1e-9)
    positions, limited = _actuator(command, tvc, flight.DT)  # the coast's command is 0
    assert positions == pytest.approx(record["gimbal_pitch"][burning], rel=0, abs=1e-12)
    assert np.abs(record["gimbal_pitch"][~burning]).max() < 1e-9
    assert result.time_at_rate_limit_s == pytest.approx(np.count_nonzero(limited) * flight.DT)
    assert (np.count_nonzero(limited) > 0) == (frequency == 4.0)


def test_rail_holds_the_attitude_until_its_length(example, spec):
    """Every flight leaves a rail of launch.rail_length: the attitude is the launch
    inclination until the height gain reaches rail_length·sin θ (85°), then it turns."""
    _, flights = example
    record = flights[FLIGHTS[0]][0]  # fins only, in the crosswind: it weathercocks off the rail
    theta, rise = record["theta"], record["height"] - record["height"][0]
    on_rail = rise < spec.rail_length * math.sin(math.radians(spec.inclination_deg)) - 0.05
    assert on_rail.sum() > 50
    assert np.abs(theta[on_rail] - math.radians(spec.inclination_deg)).max() < 1e-6
    assert np.abs(theta[~on_rail] - math.radians(spec.inclination_deg)).max() > math.radians(1)


class PythonController:
    """The controller of design.py written out in Python, another route than the JSBSim
    components of fcs.py: the attitude error from the body axes' cross product, the gains by
    np.interp, the integral frozen while the command is at the limit (issue 14's code)."""

    def __init__(self, p):
        self.p, self.integral = p, [0.0, 0.0]

    def command(self, fdm, t: float) -> tuple[float, float]:
        r, tvc = self.p.reference, self.p.spec.tvc
        theta_ref, psi_ref, thrust, x_cg = (
            float(np.interp(t, r.time, v)) for v in (r.theta, r.psi, r.thrust, r.x_cg)
        )
        if thrust <= flight.ACTIVE_THRUST_FRACTION * float(r.thrust.max()):
            return 0.0, 0.0
        phi, theta, psi = (fdm[f"attitude/{a}-rad"] for a in ("phi", "theta", "psi"))
        cf, sf, ct, st, cp, sp = (
            math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta), math.cos(psi),
            math.sin(psi),
        )  # fmt: skip
        x = np.array([ct * cp, ct * sp, -st])
        y = np.array([sf * st * cp - cf * sp, sf * st * sp + cf * cp, sf * ct])
        z = np.array([cf * st * cp + sf * sp, cf * st * sp - sf * cp, cf * ct])
        target = np.array(
            [math.cos(theta_ref) * math.cos(psi_ref), math.cos(theta_ref) * math.sin(psi_ref),
             -math.sin(theta_ref)]
        )  # fmt: skip
        rotation = np.cross(x, target)
        errors = (-float(rotation @ y), -float(rotation @ z))
        rates = (fdm["velocities/q-rad_sec"], fdm["velocities/r-rad_sec"])
        q = fdm["aero/qbar-psf"] * PA_PER_PSF
        ki, kp, kd = (
            float(
                np.interp(
                    q,
                    [g.dynamic_pressure for g in self.p.gains],
                    [getattr(g, k) for g in self.p.gains],
                )
            )
            for k in ("integral", "proportional", "derivative")
        )
        arm = thrust * (tvc.gimbal_from_nose - x_cg)
        deltas = []
        for axis in (0, 1):
            delta = (ki * self.integral[axis] + kp * errors[axis] + kd * rates[axis]) / arm
            if abs(delta) < tvc.gimbal_limit:
                self.integral[axis] += errors[axis] / tvc.sample_rate
            deltas.append(delta)
        return deltas[0], deltas[1]


def _commands(root: str, name: str, python=None):
    """(time, pitch and yaw command) at every controller sample of a flight to burnout in
    the example's crosswind and misalignment, off the pad without a rail."""
    fdm = flight.start(root, name)
    fdm["atmosphere/wind-east-fps"] = 3.0 / M_PER_FT
    fdm["fcs/tvcaero/misalignment-pitch-rad"] = math.radians(0.25)
    out, step = [], 0
    while fdm.get_sim_time() < 8.0:
        if step % 4 == 0:
            if python is not None:
                for prop, delta in zip(
                    GIMBAL_COMMANDS, python.command(fdm, fdm.get_sim_time()), strict=True
                ):
                    fdm[prop] = delta
            out.append((fdm.get_sim_time(), fdm[GIMBAL_COMMANDS[0]], fdm[GIMBAL_COMMANDS[1]]))
        fdm.run()
        step += 1
    return np.array(out)


def test_jsbsim_controller_commands_what_the_python_controller_does(example):
    """At every controller sample to burnout, the gimbal commands of the controller as
    JSBSim components (fcs.py) stay within 0.02° of those of the Python controller flying
    the same vehicle in the same crosswind (measured: 0.010° at most, against a peak command
    of 1.33°; the flights are each closed on its own controller, and the reference tables
    hold only their breakpoints)."""
    p, _ = example
    python = _commands(p.root, p.name, PythonController(p))
    jsbsim_ = _commands(p.tvc_root, p.name)
    assert np.array_equal(python[:, 0], jsbsim_[:, 0])
    commands, reference = jsbsim_[1:, 1:], python[1:, 1:]  # from the first sample's command
    peak = np.abs(reference).max()
    assert math.radians(0.5) < peak < math.radians(5)
    assert np.abs(commands - reference).max() < math.radians(0.02)


def test_reference_heading_is_continuous():
    """JSBSim's ψ is in [0, 2π): a heading that crosses north (the example's launch heading
    is 0°: the calm flight starts at 2π − 2e-6 rad, and a dispersed one may cross) jumps by
    2π. The reference is unwrapped, so the heading interpolated halfway between two recorded
    steps is within 0.01 rad of both (across a jump it would be ≈ π away)."""
    time = np.arange(200) * flight.DT
    truth = np.linspace(-0.02, 0.02, 200)  # through north
    columns = {"time": time, "theta": np.full(200, 1.4), "psi": np.mod(truth, 2 * math.pi)}
    columns |= {"thrust": np.full(200, 400.0), "x_cg": np.full(200, 1.5)}
    r = flight.reference_of(flight.Record(columns))
    assert np.abs(np.diff(columns["psi"])).max() > math.pi  # the record does jump
    halfway = np.array([r.at(t)[1] for t in 0.5 * (time[1:] + time[:-1])])
    assert np.abs(halfway - r.psi[1:]).max() < 0.01
    assert (
        np.abs(
            np.mod(halfway + math.pi, 2 * math.pi) - math.pi - 0.5 * (truth[1:] + truth[:-1])
        ).max()
        < 1e-12
    )


def test_publish_of_fits_carries_the_tvc_folder_over(tmp_path):
    """A publish of fits/ (the default run) keeps fits/tvc/ as the tvc target published it;
    a set that holds tvc/ files replaces it."""
    from tvcaero.pipeline.publish import publish

    target, source = tmp_path / "fits", tmp_path / "source.txt"
    source.write_text("new", encoding="utf-8")
    (target / "tvc").mkdir(parents=True)
    (target / "tvc" / "closed_loop.csv").write_text("flights", encoding="utf-8")
    (target / "old.txt").write_text("old", encoding="utf-8")
    publish({"coefficients.json": source}, target, tmp_path / "manifest.json")
    assert sorted(p.relative_to(target).as_posix() for p in target.rglob("*")) == [
        "coefficients.json",
        "tvc",
        "tvc/closed_loop.csv",
    ]
    assert (target / "tvc" / "closed_loop.csv").read_text() == "flights"
    publish({"tvc/closed_loop.csv": source}, target, tmp_path / "manifest.json")
    assert (target / "tvc" / "closed_loop.csv").read_text() == "new"


# ------------------------------------------------------------------------------ Monte Carlo


def test_montecarlo_reproducible_and_rows_refly(tmp_path, model, spec):
    """The same seed gives a byte-identical runs.csv whatever the number of processes, and
    the same from chunks flown apart and gathered (the Snakemake route); a row read back
    from runs.csv re-flies to its recorded outcomes from its draws alone (the model rebuilt
    from its parameters); another seed draws otherwise."""
    from tvcaero.control import montecarlo

    config = montecarlo.MonteCarloConfig(flights=3, chunk=2, seed=7)
    one, two, parts = tmp_path / "one", tmp_path / "two", tmp_path / "parts"
    montecarlo.run(COEFFICIENTS, VEHICLE, one, config, workers=2)
    montecarlo.run(COEFFICIENTS, VEHICLE, two, config, workers=1)
    assert (one / "runs.csv").read_bytes() == (two / "runs.csv").read_bytes()
    chunks = [parts / f"{i}.csv" for i in range(montecarlo.chunk_count(config))]
    assert len(chunks) == 2
    for i, path in reversed(list(enumerate(chunks))):  # in any order
        montecarlo.fly_chunk(COEFFICIENTS, VEHICLE, config, i, path)
    montecarlo.gather(COEFFICIENTS, VEHICLE, config, chunks, parts)
    assert (parts / "runs.csv").read_bytes() == (one / "runs.csv").read_bytes()
    rows = montecarlo.read_runs(one / "runs.csv")
    assert [r["index"] for r in rows] == [0, 1, 2]
    p = plan(model, spec, tmp_path / "plan", str(COEFFICIENTS))
    row = rows[2]
    draws = {k: v for k, v in row.items() if k not in montecarlo.OUTCOMES}
    again = montecarlo.fly_row(p, draws, str(COEFFICIENTS), config.roughness)
    for key in montecarlo.OUTCOMES:
        assert again[key] == row[key]
    # the row's draws are the draws of its seed and index
    redrawn, _ = montecarlo.draw(model, 7, 2, config.dispersions)
    assert redrawn == draws
    assert all(type(redrawn[k]) is type(draws[k]) for k in draws)  # ints read back as ints
    other, _ = montecarlo.draw(model, 8, 2, config.dispersions)
    assert other["wind_20ft_m_s"] != row["wind_20ft_m_s"]
    summary = (one / "summary.md").read_text()
    assert "| apogee [m] |" in summary and "never at the gimbal limit" in summary


def test_flights_do_not_silence_the_extrapolation_warning(tmp_path, model, spec):
    """plan() and fly_row leave ExtrapolationWarning on (they used to switch it off for the
    whole process): the gain design's first point, M ≈ 0.12, below the fitted 0.2, warns,
    and the warning filters are as they were after a flight."""
    import warnings

    from tvcaero.control import montecarlo

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("default")
        before = list(warnings.filters)
        p = plan(AeroModel.from_json(COEFFICIENTS), spec, tmp_path, str(COEFFICIENTS))
        row, _ = montecarlo.draw(model, 1, 0, dispersions.DISPERSIONS)
        montecarlo.fly_row(p, row, str(COEFFICIENTS), 0.04572)
        after = list(warnings.filters)
    assert after == before  # no filter added (the module's pytestmark ignores it elsewhere)
    assert any(
        issubclass(w.category, ExtrapolationWarning) and "Mach outside" in str(w.message)
        for w in caught
    )


def test_flight_streams_are_the_spawned_children():
    """Flight i's generator is the i-th child of SeedSequence(seed).spawn (numpy's documented
    parallel streams, spawned here the O(N) way), built directly: the same numbers."""
    from tvcaero.control.montecarlo import stream

    children = np.random.SeedSequence(11).spawn(50)
    for index in (0, 1, 17, 49):
        expected = np.random.default_rng(children[index]).random(5)
        assert np.array_equal(stream(11, index).random(5), expected)
    assert not np.array_equal(stream(11, 3).random(5), stream(12, 3).random(5))


def test_parameter_draws_are_prediction_level_joint_rows(model):
    """Each flight's aerodynamic draw is one prediction-level joint row, the numbers taken
    from its generator in AeroModel.sample's order (typed here): the ensemble row i (the
    same for CL, CD and CM) from integers, then per coefficient e = σ·T (T Student-t on the
    file's dof) and z standard normal, e and z to 7 significant digits; 500 draws, each
    checked against the file's rows and blocks."""
    from tvcaero.control.montecarlo import draw_parameters

    coefficients = model.document["coefficients"]
    names = ("CL", "CD", "CM")
    ensembles = {n: coefficients[n]["ensemble"] for n in names}
    sigma = np.array([coefficients[n]["prediction"]["relative_scatter"] for n in names])
    dof = np.array([coefficients[n]["prediction"]["dof"] for n in names])
    size = min(len(e["values"]) for e in ensembles.values())
    rng, expected = np.random.default_rng(0), np.random.default_rng(0)
    for _ in range(500):
        drawn, flown = draw_parameters(model, rng)
        row = int(expected.integers(0, size, size=1)[0])
        offsets = expected.standard_t(dof, size=(1, 3))[0] * sigma
        forms = expected.standard_normal((1, 3))[0]
        for name, e in ensembles.items():
            for p, v in zip(e["parameters"], e["values"][row], strict=True):
                assert drawn[f"{name}.{p}"] == v
        for j, name in enumerate(names):
            assert drawn[f"e.{name}"] == float(f"{offsets[j]:.7g}")
            assert drawn[f"z.{name}"] == float(f"{forms[j]:.7g}")
            assert flown.scatter[name] == (drawn[f"e.{name}"], drawn[f"z.{name}"])


def test_drawn_scatter_has_the_files_sigma_and_student_t_dof(model):
    """Over 20,000 flights' streams (seed 3) the drawn e/σ of each coefficient is Student-t
    on the file's dof: its standard deviation is √(dof/(dof − 2)) within 3 % (the sample
    standard deviation's relative standard error is below 0.7 % here, so 3 % is above 4 of
    them; a normal draw, √(dof/(dof − 2)) = 1.07–1.13 times smaller, fails), and the
    Kolmogorov–Smirnov distance to scipy's t(dof) is below its 0.1 % critical value
    1.95/√n. z is standard normal by the same two tests."""
    from scipy import stats

    from tvcaero.control.montecarlo import draw_parameters, stream

    n = 20_000
    rows = [draw_parameters(model, stream(3, i))[0] for i in range(n)]
    critical = 1.95 / math.sqrt(n)
    for name in ("CL", "CD", "CM"):
        block = model.document["coefficients"][name]["prediction"]
        sigma, dof = block["relative_scatter"], block["dof"]
        t = np.array([r[f"e.{name}"] for r in rows]) / sigma
        assert t.std(ddof=1) == pytest.approx(math.sqrt(dof / (dof - 2)), rel=0.03), name
        assert stats.kstest(t, stats.t(dof).cdf).statistic < critical, name
        z = np.array([r[f"z.{name}"] for r in rows])
        assert z.std(ddof=1) == pytest.approx(1.0, rel=0.03), name
        assert stats.kstest(z, stats.norm.cdf).statistic < critical, name


def test_scattered_model_by_hand(model):
    """AeroModel.scattered: C·(1 + e) inside the fitted range without a model-form term; with
    one of 4 %, at α = 7.5° (half the fitted 5° outside: g = 0.5) and Mach 0.1 (g = 0.2)
    C·(1 + e + z·0.04·(1 + 0.7))."""
    import copy

    scatter = {"CL": (0.02, 1.5), "CD": (-0.03, -1.0), "CM": (0.01, 2.0)}
    plain = model.coefficients(2.5, 0.5)
    drawn = model.scattered(scatter).coefficients(2.5, 0.5)
    for name, (e, _) in scatter.items():
        assert drawn[name] == pytest.approx(plain[name] * (1 + e), rel=1e-14)
    document = copy.deepcopy(dict(model.document))
    for name in scatter:
        document["coefficients"][name]["prediction"]["model_form_percent"] = 4.0
    base = AeroModel(document, "x")
    with pytest.warns(ExtrapolationWarning):
        plain = base.coefficients(7.5, 0.1)
        drawn = base.scattered(scatter).coefficients(7.5, 0.1)
    for name, (e, z) in scatter.items():
        factor = 1 + e + z * 0.04 * (1 + 0.5 + 0.1 / 0.5)
        assert drawn[name] == pytest.approx(plain[name] * factor, rel=1e-14)


def test_committed_closed_loop_table_is_what_the_flights_give(example):
    """fits/tvc/closed_loop.csv (committed, published by `snakemake tvc`) is the outcome table
    of the three flights flown here from the committed coefficients: a stale or hand-edited
    table fails."""
    import csv
    import io

    from tvcaero.control.closed_loop import outcomes_csv

    _, flights = example
    committed = (ROOT / "fits" / "tvc" / "closed_loop.csv").read_text()
    rows = [list(csv.reader(io.StringIO(text))) for text in (outcomes_csv(flights), committed)]
    flown, written = rows
    assert [r[0] for r in flown] == [r[0] for r in written]  # header and flight names
    for mine, theirs in zip(flown[1:], written[1:], strict=True):
        # the same to the printed digits with other library versions (numpy, control, Python)
        assert [float(v) for v in mine[1:]] == pytest.approx(
            [float(v) for v in theirs[1:]], rel=1e-4, abs=1e-6
        ), mine[0]


@pytest.mark.parametrize("missing", ["jsbsim", "control"])
def test_tvc_step_without_the_extra_says_how_to_install_it(tmp_path, monkeypatch, missing):
    """`snakemake tvc` (closed_loop.run) without jsbsim or control installed: a tvcaero error
    naming the module and the install command, not a traceback from inside a flight."""
    import sys

    from tvcaero.control import MissingExtraError
    from tvcaero.control.closed_loop import run

    monkeypatch.setitem(sys.modules, missing, None)  # import raises ImportError
    with pytest.raises(MissingExtraError, match=rf"{missing} is not installed: pip install"):
        run(COEFFICIENTS, VEHICLE, tmp_path)
    assert not any(tmp_path.iterdir())


def test_export_of_a_sampled_model_flies_its_draw(tmp_path, model, spec):
    """A model of a flight's draw (one prediction-level row) exports its own parameters and
    scatter, not the fit's its document holds: the same root as the model rebuilt from a
    document with the row's values, e and z (the Monte Carlo's re-fly route), holding C_M's
    factor 1 + e."""
    from tvcaero.control import montecarlo
    from tvcaero.export.jsbsim import write_root

    row, drawn = montecarlo.draw(model, 7, 2, dispersions.DISPERSIONS)
    rebuilt = montecarlo._model_of(dict(model.document), row, "x")
    assert drawn.parameters["CM"]["A"] != model.parameters["CM"]["A"]
    for m, folder in ((drawn, "drawn"), (rebuilt, "rebuilt")):
        write_root(m, spec, tmp_path / folder, "x")
    name = "tvcaero_example_vehicle"
    xml = [
        (tmp_path / f / "aircraft" / name / f"{name}.xml").read_text() for f in ("drawn", "rebuilt")
    ]
    assert xml[0] == xml[1]
    assert repr(drawn.parameters["CM"]["A"]) in xml[0]
    assert f"<value>{1.0 + row['e.CM']!r}</value>" in xml[0]


def test_committed_montecarlo_rows_are_config_draws_and_refly(tmp_path, model, spec):
    """fits/montecarlo/runs.csv (published by `snakemake montecarlo` with config.yaml's
    montecarlo section) has config.flights rows; the first and the last rows' inputs are
    those drawn from the config's seed and dispersions, and both re-fly from the row alone
    to their outcomes (to 1e-6: other JSBSim or numpy builds may round differently). The
    draws come from the committed coefficients file, the one the rows were drawn from (the
    README's `snakemake` refits it, and other library versions end the bootstrap ensemble
    elsewhere along C_M's flat valley)."""
    from tvcaero.control import montecarlo
    from tvcaero.settings.config import validate_config
    from tvcaero.settings.configfile import read_config

    merged, locator = read_config(ROOT / "config.yaml")
    validate_config(merged, locator.at)
    config = montecarlo.read_config(merged["montecarlo"], locator.at)
    rows = montecarlo.read_runs(ROOT / "fits" / "montecarlo" / "runs.csv")
    assert [r["index"] for r in rows] == list(range(config.flights))
    committed = tmp_path / "committed-coefficients.json"
    committed.write_bytes(committed_bytes("fits/coefficients.json"))
    drawn_from = AeroModel.from_json(committed)
    p = plan(model, spec, tmp_path, str(COEFFICIENTS))
    for row in (rows[0], rows[-1]):
        draws = {k: v for k, v in row.items() if k not in montecarlo.OUTCOMES}
        drawn = montecarlo.draw(drawn_from, config.seed, row["index"], config.dispersions)
        assert drawn[0] == draws
        again = montecarlo.fly_row(p, draws, str(COEFFICIENTS), config.roughness)
        for key in montecarlo.OUTCOMES:
            assert again[key] == pytest.approx(row[key], rel=1e-6, abs=1e-9), key
