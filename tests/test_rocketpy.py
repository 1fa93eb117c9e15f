"""The RocketPy adapter (tvcaero.export.rocketpy) against AeroModel, in flight and at set states.

The example vehicle (examples/data) flies in RocketPy with the tvcaero surface as its only
aerodynamics, in the ICAO atmosphere with a wind that excites angle of attack and rates. At
states of that flight the force and moment RocketPy's equations of motion used (Flight.R1 …
M3, recorded from u_dot_generalized) must equal AeroModel.loads at the same state, mapped into
RocketPy's body frame here, independently of the adapter: drag along the flow, lift normal to it
in the plane of the body axis (Gram–Schmidt), the restoring moment about flow × lift.
"""

from __future__ import annotations

import importlib.util
import math

import numpy as np
import pytest

from conftest import ROOT

rocketpy = pytest.importorskip("rocketpy")

from rocketpy.mathutils.vector_matrix import Vector  # noqa: E402

from tvcaero import AeroModel, TvcaeroError  # noqa: E402
from tvcaero.aero.atmosphere import standard_atmosphere  # noqa: E402
from tvcaero.export import rocketpy as adapter  # noqa: E402

pytestmark = pytest.mark.filterwarnings("ignore::tvcaero.model.evaluator.ExtrapolationWarning")

COEFFICIENTS = ROOT / "fits" / "coefficients.json"
TOLERANCE = 1e-6  # relative, on the force and moment vectors
HEIGHTS = [0.0, 4000.0]  # the wind profile: linear in height, east and north components
WIND_EAST = [6.0, 12.0]
WIND_NORTH = [-3.0, 2.0]
Z = np.array([0.0, 0.0, 1.0])  # RocketPy's body axis, toward the nose


def _load_example():
    spec = importlib.util.spec_from_file_location("fly_rocketpy", ROOT / "examples/fly_rocketpy.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


example = _load_example()


@pytest.fixture(scope="module")
def model() -> AeroModel:
    return AeroModel.from_json(COEFFICIENTS)


@pytest.fixture(scope="module")
def vehicle():
    return example.load_vehicle()


@pytest.fixture(scope="module")
def x_cdm(vehicle) -> float:
    """The centre of dry mass from the vehicle file alone [m from the nose tip]."""
    airframe, motor = vehicle["rocket_without_motor"], vehicle["motor"]
    motor_dry = motor["nozzle_from_nose"] - motor["center_of_dry_mass_from_nozzle"]
    moment = airframe["mass"] * airframe["center_of_mass_from_nose"]
    moment += motor["dry_mass"] * motor_dry
    return moment / (airframe["mass"] + motor["dry_mass"])


def _environment():
    return example.build_environment(
        wind_u=list(zip(HEIGHTS, WIND_EAST, strict=True)),
        wind_v=list(zip(HEIGHTS, WIND_NORTH, strict=True)),
    )


@pytest.fixture(scope="module")
def windy(vehicle):
    """(flight, rocket, surface): rail at 85°, wind 6.7 m/s at the pad, to apogee."""
    rocket, surface = example.build_rocket(vehicle, COEFFICIENTS)
    flight = example.fly(rocket, _environment(), vehicle)
    return flight, rocket, surface


@pytest.fixture(scope="module")
def rolling(windy, vehicle):
    """A flight from the windy flight's state at 1 s with a 6 rad/s roll rate added, 1 s long
    (the fins damp the roll with a time constant of about 0.1 s)."""
    flight, rocket, _ = windy
    start = _row_near(flight, 1.0).copy()
    start[13] = 6.0  # ω3 [rad/s]
    return example.fly(
        rocket,
        _environment(),
        vehicle,
        initial_solution=list(start),
        max_time=start[0] + 1.0,
        max_time_step=0.01,
        terminate_on_apogee=False,
    )


# ----------------------------------------------------------------------------------------------
# The mapping of AeroModel's loads into RocketPy's body frame, written out independently


def _rotation(e0, e1, e2, e3) -> np.ndarray:
    """Body to inertial, from the unit quaternion (e0 scalar)."""
    return np.array(
        [
            [e0**2 + e1**2 - e2**2 - e3**2, 2 * (e1 * e2 - e0 * e3), 2 * (e1 * e3 + e0 * e2)],
            [2 * (e1 * e2 + e0 * e3), e0**2 - e1**2 + e2**2 - e3**2, 2 * (e2 * e3 - e0 * e1)],
            [2 * (e1 * e3 - e0 * e2), 2 * (e2 * e3 + e0 * e1), e0**2 - e1**2 - e2**2 + e3**2],
        ]
    )


def _plane_loads(model, v_body, omega, altitude, x_cg):
    """AeroModel's loads at the body-frame air-relative velocity `v_body` [m/s] and rates
    `omega` [rad/s], as (force, moment) in RocketPy's body axes, the moment about x_cg."""
    speed = float(np.linalg.norm(v_body))
    u = -v_body / speed  # flow direction
    crossflow = v_body - (v_body @ Z) * Z
    alpha = math.atan2(float(np.linalg.norm(crossflow)), float(v_body @ Z))  # (acos: no digits)
    if np.linalg.norm(crossflow) > 0:
        n = crossflow / np.linalg.norm(crossflow)
        lift_dir = Z - (Z @ u) * u  # Gram–Schmidt: normal to the flow, in the (axis, flow) plane
        lift_dir /= np.linalg.norm(lift_dir)
    else:
        n, lift_dir = np.array([1.0, 0.0, 0.0]), -np.array([1.0, 0.0, 0.0])
    axis = np.cross(u, lift_dir)  # freestream × lift: the restoring sense of C_M
    pitch_rate = -float(omega @ axis)  # nose-up, raising alpha
    across = np.cross(Z, n)  # crossflow direction of the perpendicular plane (alpha = 0 there)
    across_rate = float(omega @ n)  # that plane's nose-up rate: -omega·(e_inf × e_L) = omega·n
    roll_rate = float(omega @ Z)
    main = model.loads(math.degrees(alpha), speed, altitude, pitch_rate, roll_rate, x_cg=x_cg)
    side = model.loads(0.0, speed, altitude, across_rate, 0.0, x_cg=x_cg)
    force = main["lift"] * lift_dir + main["drag"] * u + side["lift"] * (-across)
    moment = (
        main["pitching_moment"] * axis
        + side["pitching_moment"] * np.cross(-Z, -across)
        + main["rolling_moment"] * Z
    )
    state = {"alpha_deg": math.degrees(alpha), "q": pitch_rate, "q_across": across_rate}
    return force, moment, state | {"p": roll_rate}


def _state_loads(model, row, x_cg):
    """Expected (force, moment) at a Flight solution row [t, x, y, z, v, e, ω], surface at the
    CDM (the state's point): velocity relative to the wind at the state's altitude."""
    _, _, _, z, vx, vy, vz, e0, e1, e2, e3, w1, w2, w3 = row
    wind = np.array([np.interp(z, HEIGHTS, WIND_EAST), np.interp(z, HEIGHTS, WIND_NORTH), 0.0])
    e = np.array([e0, e1, e2, e3]) / math.sqrt(e0**2 + e1**2 + e2**2 + e3**2)  # drifts from 1
    v_body = _rotation(*e).T @ (np.array([vx, vy, vz]) - wind)
    return _plane_loads(model, v_body, np.array([w1, w2, w3]), z, x_cg)


def _row_near(flight, time: float) -> np.ndarray:
    solution = np.asarray(flight.solution, dtype=float)
    return solution[np.argmin(np.abs(solution[:, 0] - time))]


def _applied(flight, time: float) -> tuple[np.ndarray, np.ndarray]:
    """The aerodynamic force and moment (about the CDM) RocketPy's equations used at the
    solution point `time`, as Flight recorded them."""
    values = []
    for name in ("R1", "R2", "R3", "M1", "M2", "M3"):
        function = getattr(flight, name)
        index = np.flatnonzero(function.x_array == time)
        assert index.size == 1, (name, time)
        values.append(float(function.y_array[index[0]]))
    return np.array(values[:3]), np.array(values[3:])


def _relative(actual: np.ndarray, expected: np.ndarray) -> float:
    return float(np.linalg.norm(actual - expected) / np.linalg.norm(expected))


# ----------------------------------------------------------------------------------------------
# The vehicle and its flight


def test_vehicle_matches_the_coefficients_file(windy, model, x_cdm):
    _, rocket, surface = windy
    assert rocket.center_of_mass(0) == pytest.approx(model.cg_from_nose, abs=1e-3)  # 60 in
    assert surface.moment_center_from_nose == pytest.approx(x_cdm, abs=1e-12)
    assert rocket.total_mass(0) == pytest.approx(23.5, abs=0.01)
    assert 2 * rocket.radius == pytest.approx(model.reference_length)
    assert surface.reference_area == model.reference_area
    assert surface.reference_length == model.reference_length
    assert [type(s) for s, _ in rocket.aerodynamic_surfaces] == [adapter.TvcaeroSurface]


def test_flight_is_stable_and_reaches_the_papers_envelope(windy, model):
    flight, _, _ = windy
    apogee = flight.apogee - flight.env.elevation
    assert 2500 < apogee < 3600, apogee  # the paper: about 10,000 ft
    assert 0.55 < flight.max_mach_number < 0.7, flight.max_mach_number  # "over Mach 0.6"
    # static stability about the full-motor CG: restoring C_M, margin of about a calibre
    c = model.coefficients(alpha_deg=2.0, mach=0.5)
    normal = c["CL"] * math.cos(math.radians(2)) + c["CD"] * math.sin(math.radians(2))
    assert 1.0 < c["CM"] / normal < 1.5
    # the wind's angle of attack at rail exit decays; no divergence while the speed is up
    time = np.asarray(flight.time, dtype=float)
    speed = np.asarray(flight.free_stream_speed(time), dtype=float)
    alpha = np.abs(np.asarray(flight.angle_of_attack(time), dtype=float))
    after_rail = time > flight.out_of_rail_time + 2.0
    fast = after_rail & (speed > 60.0)
    assert fast.sum() > 50
    assert alpha[fast].max() < 1.0
    rates = np.hypot(flight.w1(time), flight.w2(time))
    assert rates[fast].max() < 0.2


def test_applied_loads_equal_aeromodel_at_flight_states(windy, model, x_cdm):
    """The real check: what RocketPy integrated is AeroModel.loads, at every state of the
    flight off the rail, during burn and coast (about 600 states)."""
    flight, rocket, _ = windy
    solution = np.asarray(flight.solution, dtype=float)
    states, worst = [], 0.0
    for row in solution[solution[:, 0] > flight.out_of_rail_time]:
        force, moment, state = _state_loads(model, row, x_cdm)
        applied_force, applied_moment = _applied(flight, row[0])
        worst = max(worst, _relative(applied_force, force), _relative(applied_moment, moment))
        states.append(state | {"t": row[0]})
    assert worst < TOLERANCE  # measured: below 1e-9 (RocketPy 1.13)
    # the states exercise what they should: burn and coast, alpha, both transverse rates
    times = [s["t"] for s in states]
    assert len(states) > 300 and min(times) < rocket.motor.burn_out_time < max(times)
    assert max(s["alpha_deg"] for s in states) > 5.0
    assert max(abs(s["q"]) for s in states) > 0.3
    assert max(abs(s["q_across"]) for s in states) > 0.03


def test_roll_damping_in_flight(rolling, model, x_cdm):
    flight = rolling
    time = np.asarray(flight.time, dtype=float)
    roll = np.asarray(flight.w3(time), dtype=float)
    assert roll[0] == 6.0
    spinning = roll > 1e-6
    assert np.all(np.diff(roll[spinning]) < 0) and roll.min() > -1e-9  # damped, not reversed
    assert roll[-1] < 1e-3
    for delay in (0.01, 0.03, 0.06, 0.1):
        row = _row_near(flight, time[0] + delay)
        force, moment, state = _state_loads(model, row, x_cdm)
        assert abs(state["p"]) > 0.3
        applied_force, applied_moment = _applied(flight, row[0])
        assert _relative(applied_force, force) < TOLERANCE
        assert _relative(applied_moment, moment) < TOLERANCE
        assert applied_moment[2] * state["p"] < 0  # the rolling moment opposes the roll


# ----------------------------------------------------------------------------------------------
# The surface at set states


def test_surface_at_random_states(model):
    rng = np.random.default_rng(5)
    surface = adapter.rocketpy_surface(COEFFICIENTS, moment_center_from_nose=1.45)
    for _ in range(200):
        speed = rng.uniform(30.0, 230.0)
        alpha = math.radians(rng.uniform(0.0, 15.0))
        phi = rng.uniform(-math.pi, math.pi)
        v_body = speed * np.array(
            [math.sin(alpha) * math.cos(phi), math.sin(alpha) * math.sin(phi), math.cos(alpha)]
        )
        omega = rng.normal(0.0, 1.0, 3) * np.array([0.5, 0.5, 5.0])
        altitude = rng.uniform(0.0, 4000.0)
        air = standard_atmosphere(altitude)
        cp = Vector([0.0, 0.0, 0.0])
        result = surface.compute_forces_and_moments(
            Vector(list(-v_body)),
            speed,
            speed / air.speed_of_sound,
            air.density,
            cp,
            Vector(list(omega)),
            1e6,
        )
        force, moment, _ = _plane_loads(model, v_body, omega, altitude, 1.45)
        assert _relative(np.array(result[:3]), force) < 1e-10
        assert _relative(np.array(result[3:]), moment) < 1e-10


def test_surface_off_the_cdm_adds_the_lever_arm(model):
    surface = adapter.rocketpy_surface(COEFFICIENTS)
    v_body = np.array([3.0, -7.0, 150.0])
    omega = np.array([0.2, -0.1, 1.0])
    air = standard_atmosphere(500.0)
    speed = float(np.linalg.norm(v_body))
    arm = np.array([0.01, -0.02, -0.4])

    def call(cp):
        return surface.compute_forces_and_moments(
            Vector(list(-v_body)),
            speed,
            speed / air.speed_of_sound,
            air.density,
            Vector(list(cp)),
            Vector(list(omega)),
            1e6,
        )

    at_cdm, off = call(np.zeros(3)), call(arm)
    assert np.allclose(off[:3], at_cdm[:3], rtol=0, atol=0)
    expected = np.array(at_cdm[3:]) + np.cross(arm, np.array(at_cdm[:3]))
    assert np.allclose(off[3:], expected, rtol=1e-14, atol=1e-12)


def test_signs_in_rocketpys_convention(model):
    """RocketPy's α = atan2(v_y, v_z) > 0 with a stable rocket: the crossflow force opposes
    v_y, c_m = −C_M < 0 (standard sign, nose down), damping opposes every rate."""
    surface = adapter.rocketpy_surface(COEFFICIENTS)
    air = standard_atmosphere(1000.0)
    speed, mach, rho = 180.0, 180.0 / air.speed_of_sound, air.density
    qbar_sd = 0.5 * rho * speed**2 * model.reference_area * model.reference_length

    def call(v_body, omega):
        return surface.loads_in_body_axes(v_body, mach, rho, omega)

    a = math.radians(3.0)
    f1, f2, f3, m1, m2, m3 = call((0.0, speed * math.sin(a), speed * math.cos(a)), (0, 0, 0))
    c = model.coefficients(3.0, mach, x_cg=model.cg_from_nose)
    assert f2 < 0 and f3 < 0 and f1 == 0 and m2 == 0 and m3 == 0
    assert m1 / qbar_sd == pytest.approx(-c["CM"], rel=1e-12)  # c_m = −C_M
    assert surface.static_coefficients(a, 0.0, mach)["cm"] == pytest.approx(-c["CM"], rel=1e-12)
    assert surface.static_coefficients(a, 0.0, mach)["cL"] == pytest.approx(c["CL"], rel=1e-12)
    # sideslip: crossflow along +x, RocketPy's beta > 0; the moment restores through +M2
    f1, f2, f3, m1, m2, m3 = call((speed * math.sin(a), 0.0, speed * math.cos(a)), (0, 0, 0))
    assert f1 < 0 and f2 == 0 and m2 / qbar_sd == pytest.approx(c["CM"], rel=1e-12)
    # rates at alpha = 0: each damping moment opposes its rate; fins aft push against it
    axial = (0.0, 0.0, speed)
    assert call(axial, (0.5, 0, 0))[3] < 0 and call(axial, (0.5, 0, 0))[1] < 0
    assert call(axial, (0, 0.5, 0))[4] < 0 and call(axial, (0, 0.5, 0))[0] > 0
    assert call(axial, (0, 0, 3.0))[5] < 0 and call(axial, (0, 0, -3.0))[5] > 0
    # drag acts along the flow (wind axes), not along the body axis
    v_body = np.array([0.0, speed * math.sin(a), speed * math.cos(a)])
    force = np.array(call(tuple(v_body), (0, 0, 0))[:3])
    drag = -force @ v_body / speed
    d = model.loads(3.0, speed, 1000.0)["drag"]
    assert drag == pytest.approx(d, rel=1e-12)
    assert surface.loads_in_body_axes((0.0, 0.0, 0.0), 0.0, rho, (1, 1, 1)) == (0.0,) * 6


def test_moments_about_the_moving_cg(windy, model, x_cdm):
    """The surface's moments about the CDM, moved to the CG at any time of the burn by
    rigid-body transfer, are AeroModel's static moments about that CG exactly; with a pitch
    rate they differ by the documented non-fin term (C_Mα − C_Nα,fins·x_AC/d)·q·(x_CDM − x_CG)/V,
    about 11 % of the pitch damping at ignition."""
    _, rocket, surface = windy
    air = standard_atmosphere(300.0)
    speed, a = 100.0, math.radians(2.0)
    mach, rho = speed / air.speed_of_sound, air.density
    qbar_sd = 0.5 * rho * speed**2 * model.reference_area * model.reference_length
    v_cdm = np.array([0.0, speed * math.sin(a), speed * math.cos(a)])
    for time in (0.0, 1.0, 4.0, 8.0):
        x_cg = float(rocket.center_of_mass(time))
        r_cg = (x_cdm - x_cg) * Z  # the CG from the CDM, body axes (z toward the nose)
        out = np.array(surface.loads_in_body_axes(tuple(v_cdm), mach, rho, (0, 0, 0)))
        about_cg = out[3:] - np.cross(r_cg, out[:3])
        expected = _plane_loads(model, v_cdm, np.zeros(3), 300.0, x_cg)[1]
        assert _relative(about_cg, expected) < 1e-12
    # with a pitch rate, at ignition: the model about the current CG sees the CG's velocity
    x_cg = float(rocket.center_of_mass(0.0))
    r_cg = (x_cdm - x_cg) * Z
    q = 0.5
    omega = np.array([q, 0.0, 0.0])  # nose-up for this crossflow (+y)
    out = np.array(surface.loads_in_body_axes(tuple(v_cdm), mach, rho, tuple(omega)))
    about_cg = out[3:] - np.cross(r_cg, out[:3])
    v_cg = v_cdm + np.cross(omega, r_cg)
    ideal = _plane_loads(model, v_cg, omega, 300.0, x_cg)[1]
    difference = (about_cg - ideal)[0] / -qbar_sd  # in C_M (restoring +): M1 = −M_pitch
    step = 1e-4
    c_plus = model.coefficients(2.0 + step, mach, x_cg=x_cg)["CM"]
    c_minus = model.coefficients(2.0 - step, mach, x_cg=x_cg)["CM"]
    cm_alpha = (c_plus - c_minus) / math.radians(2 * step)
    rate = model.coefficients(2.0, mach, pitch_rate=q, velocity=speed, x_cg=x_cg)
    arm = model.document["dynamic"]["derived"]["aerodynamic_center_arm"]["value"]
    arm += model.cg_from_nose - x_cg
    fins_slope = rate["CL_q"] / math.atan(q * arm / speed)
    estimate = (cm_alpha - fins_slope * arm / model.reference_length) * q * (x_cdm - x_cg) / speed
    assert difference == pytest.approx(estimate, rel=0.05)
    assert 0.05 < difference / rate["CM_q"] < 0.15  # about 11 % of the damping moment


@pytest.mark.xfail(
    strict=False,
    reason="RocketPy 1.7-1.13 u_dot_generalized uses com_to_cdm_function (the CDM's position "
    "relative to the CM) as the CM's position relative to the CDM: a lateral force at the CDM "
    "turns the rocket the wrong way while the motor burns",
)
def test_rocketpy_moves_the_cdm_moments_to_the_cm(windy):
    """Angular acceleration from u_dot_generalized for a lateral force at the CDM, at rest
    during the burn: (r_CDM − r_CM) × F / I_CM by rigid-body mechanics."""
    flight, rocket, surface = windy
    time, force = 1.0, 100.0
    state = [0, 0, 100.0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0]
    original = surface.compute_forces_and_moments
    try:
        surface.compute_forces_and_moments = lambda *args: (0.0, force, 0.0, 0.0, 0.0, 0.0)
        w_dot = flight.u_dot_generalized(time, state)[10]
    finally:
        surface.compute_forces_and_moments = original
    x_cg = float(rocket.center_of_mass(time))
    lever = rocket.center_of_dry_mass_position - x_cg  # nose_to_tail: the CDM is ahead by −lever
    inertia = rocket.get_inertia_tensor_at_time(time)[0][0] - rocket.total_mass(time) * lever**2
    # r_CDM − r_CM = (x_CG − x_CDM)·ẑ; ẑ × ŷ = −x̂
    assert w_dot == pytest.approx(-(x_cg - rocket.center_of_dry_mass_position) * force / inertia)


# ----------------------------------------------------------------------------------------------
# Positions and errors


class _Axis:
    def __init__(self, orientation):
        self.coordinate_system_orientation = orientation


def test_positions_in_both_orientations():
    assert adapter.rocket_coordinate(_Axis("nose_to_tail"), 1.4, 0.0) == 1.4
    assert adapter.rocket_coordinate(_Axis("nose_to_tail"), 1.4, -0.5) == pytest.approx(0.9)
    assert adapter.rocket_coordinate(_Axis("tail_to_nose"), 1.4, 2.4384) == pytest.approx(1.0384)
    for axis in (_Axis("nose_to_tail"), _Axis("tail_to_nose")):
        z = adapter.rocket_coordinate(axis, 1.234, 0.7)
        assert adapter.distance_from_nose(axis, z, 0.7) == pytest.approx(1.234)
    with pytest.raises(adapter.RocketPyError, match="orientation"):
        adapter.rocket_coordinate(_Axis("sideways"), 1.0, 0.0)


def _bare_rocket(vehicle, drag=0):
    return rocketpy.Rocket(
        radius=vehicle["radius"],
        mass=16.9,
        inertia=(7.0, 7.0, 0.06),
        power_off_drag=drag,
        power_on_drag=drag,
        center_of_mass_without_motor=1.28,
        coordinate_system_orientation="nose_to_tail",
    )


def test_add_to_rocket_refuses_what_would_double_count(windy, vehicle):
    _, rocket, _ = windy
    with pytest.raises(adapter.RocketPyError, match="no motor"):
        adapter.add_to_rocket(_bare_rocket(vehicle), COEFFICIENTS, 0.0)
    dragging = _bare_rocket(vehicle, drag=0.4)
    dragging.add_motor(rocket.motor, vehicle["motor"]["nozzle_from_nose"])
    with pytest.raises(adapter.RocketPyError, match="power_off_drag=0"):
        adapter.add_to_rocket(dragging, COEFFICIENTS, 0.0)
    finned = _bare_rocket(vehicle)
    finned.add_motor(rocket.motor, vehicle["motor"]["nozzle_from_nose"])
    finned.add_trapezoidal_fins(4, root_chord=0.2032, tip_chord=0.1016, span=0.1524, position=2.235)
    with pytest.raises(adapter.RocketPyError, match="already has aerodynamic surfaces"):
        adapter.add_to_rocket(finned, COEFFICIENTS, 0.0)


def test_missing_rocketpy_says_how_to_install(monkeypatch):
    monkeypatch.setattr(adapter, "_GenericSurface", object)
    with pytest.raises(adapter.RocketPyError, match=r"pip install -e '\.\[rocketpy\]'"):
        adapter.rocketpy_surface(COEFFICIENTS)
    assert issubclass(adapter.RocketPyError, TvcaeroError)


def test_surface_refuses_mach_above_max_mach():
    """The surface evaluates the model at RocketPy's Mach: at 0.95 (below 1, which it took
    before) with the file's max_mach 0.9 it raises the model's EvaluationError naming the
    limit, in the force routine and in the inspection coefficients alike."""
    from tvcaero.model.evaluator import EvaluationError

    surface = adapter.rocketpy_surface(COEFFICIENTS)
    assert surface.model.max_mach == 0.9
    air = standard_atmosphere(0.0)
    speed = 0.95 * air.speed_of_sound
    with pytest.raises(EvaluationError, match=r"max_mach = 0\.9"):
        surface.loads_in_body_axes((0.0, 0.05 * speed, speed), 0.95, air.density, (0, 0, 0))
    with pytest.raises(EvaluationError, match=r"max_mach = 0\.9"):
        surface.static_coefficients(0.05, 0.0, 0.95)
