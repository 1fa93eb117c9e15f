"""The closed-loop flight in JSBSim: the attitude controller as JSBSim flight-control
components (:mod:`.fcs`), the flight loop in Python only stepping and recording.

The vehicle flies from its pad (the export's root, :func:`tvcaero.export.jsbsim.write_root`,
with the controller's ``<system>`` when it has one) at JSBSim's step :data:`DT`. Every
1/sample_rate s the controller computes the attitude error against the reference profile,
the PID moment of :mod:`.design` with gains interpolated on q̄, and writes the gimbal command
δ = −M/(T l) to ``fcs/tvcaero/gimbal-{pitch,yaw}-cmd-rad``; the export's gimbal channel
(clip, lag, rate limit, clip) moves the gimbal. The command is held between samples.

Reference attitude: the attitude profile of the calm, perfectly aligned fins-only flight (the
nominal gravity turn), as a guidance program would command it; T and l of the allocation are
that flight's thrust and CG at the same time (the controller's a priori knowledge). The
controller is active while that thrust is above :data:`ACTIVE_THRUST_FRACTION` of its peak;
afterwards the gimbal is commanded to 0.

Launch rail: until the vehicle has travelled the rail's length (its height gain reaches
rail_length·sin θ_launch) its attitude and body rates are held (JSBSim's rotational
integrators set to none), as a rail holds it; then the integrators are set to
Adams–Bashforth 2. JSBSim's FCS components read the step size when the model is loaded, so
:data:`DT` is set before ``load_model``; the rotational rates and the attitude are both
integrated with Adams–Bashforth 2 (:data:`ROTATIONAL_INTEGRATOR`): with these the
short-period damping of a JSBSim gimbal step is the linear model's within 2 % at DT
(``test_step_damping_at_the_flight_step``; rectangular attitude integration put it 9 % low).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np

from tvcaero.control.linear import Condition
from tvcaero.export.jsbsim import GIMBAL_COMMANDS, GIMBAL_POSITIONS, MISALIGNMENTS
from tvcaero.settings.english_units import (
    KG_M2_PER_SLUG_FT2,
    KG_PER_SLUG,
    M_PER_FT,
    M_PER_IN,
    N_PER_LBF,
    PA_PER_PSF,
)

DT = 0.0025  # s, JSBSim's step (4 per controller sample at 100 Hz)
#: JSBSim's integrator of the rotational rates: 3 = Adams–Bashforth 2 (FGPropagate). Its
#: default, 1 = rectangular Euler, adds an anti-damping of ω²·dt/2 to an oscillation of ω:
#: 0.55 1/s at the short period's 14.8 rad/s and dt = 5 ms, a third of its true damping. The
#: same integrator for the attitude (the quaternion), else its rectangular step lags the rates.
ROTATIONAL_INTEGRATOR = 3
INTEGRATORS = ("simulation/integrator/rate/rotational", "simulation/integrator/position/rotational")
ACTIVE_THRUST_FRACTION = 0.05
SCHEDULE_THRUST_FRACTION = 0.10
#: Dynamic pressure [Pa] above which the powered phase's peak α and q̄·α count (the gain
#: schedule's first point; below it α is set by the wind over the low airspeed, not the vehicle).
QBAR_MIN = 1000.0
#: JSBSim's integrator "none": the rotational state held on the launch rail.
HELD = 0


@dataclass(frozen=True)
class Reference:
    """The nominal flight the controller follows: time [s], pitch θ and heading ψ [rad],
    thrust [N] and CG [m from the nose tip] at each recorded step."""

    time: np.ndarray
    theta: np.ndarray
    psi: np.ndarray
    thrust: np.ndarray
    x_cg: np.ndarray

    def at(self, t: float) -> tuple[float, float, float, float]:
        return tuple(  # type: ignore[return-value]
            float(np.interp(t, self.time, v))
            for v in (self.theta, self.psi, self.thrust, self.x_cg)
        )


@dataclass(frozen=True)
class Setup:
    """One flight: JSBSim root and aircraft (with the controller's system for TVC on), wind
    toward (north, east) [m/s], thrust misalignment (pitch, yaw) [rad], launch rail length
    [m], the columns recorded (:data:`COLUMNS` or :data:`OUTCOME_COLUMNS`) and those still
    recorded once the motor has burnt out (`coast`, e.g. :data:`COAST_COLUMNS`; empty: all)."""

    root: str
    name: str
    wind: tuple[float, float] = (0.0, 0.0)
    misalignment: tuple[float, float] = (0.0, 0.0)
    rail_length: float = 0.0
    t_max: float = 60.0
    columns: tuple[str, ...] = ()
    coast: tuple[str, ...] = ()


#: What a record can hold: column → (JSBSim property, factor to SI).
PROPERTIES = {
    "height": ("position/h-agl-ft", M_PER_FT),
    "phi": ("attitude/phi-rad", 1.0),
    "theta": ("attitude/theta-rad", 1.0),
    "psi": ("attitude/psi-rad", 1.0),
    "alpha_plane": ("aero/alpha-rad", 1.0),
    "beta": ("aero/beta-rad", 1.0),
    "airspeed": ("velocities/vt-fps", M_PER_FT),
    "mach": ("velocities/mach", 1.0),
    "dynamic_pressure": ("aero/qbar-psf", PA_PER_PSF),
    "gimbal_pitch": (GIMBAL_POSITIONS[0], 1.0),
    "gimbal_yaw": (GIMBAL_POSITIONS[1], 1.0),
    "command_pitch": (GIMBAL_COMMANDS[0], 1.0),
    "command_yaw": (GIMBAL_COMMANDS[1], 1.0),
    "thrust": ("propulsion/engine[0]/thrust-lbs", N_PER_LBF),
    "altitude": ("position/h-sl-ft", M_PER_FT),
    "mass": ("inertia/mass-slugs", KG_PER_SLUG),
    "inertia": ("inertia/iyy-slugs_ft2", KG_M2_PER_SLUG_FT2),
    "x_cg": ("inertia/cg-x-in", M_PER_IN),
    "q": ("velocities/q-rad_sec", 1.0),
}
#: The columns :func:`outcome` needs (a Monte Carlo flight records only these).
OUTCOME_COLUMNS = (
    "height", "phi", "theta", "psi", "alpha_plane", "beta", "mach", "dynamic_pressure",
    "gimbal_pitch", "gimbal_yaw", "command_pitch", "command_yaw", "thrust",
)  # fmt: skip
#: Every column (the nominal flight's, for the reference and the schedule; the figure's).
COLUMNS = tuple(PROPERTIES)
#: The columns :func:`outcome` needs after burnout (thrust 0 after it was lit: unpowered, so
#: neither α, q̄, the attitude error nor the clipped command counts there): the apogee, the
#: gimbal returning to 0 (its peak and its time at the rate limit) and the thrust.
COAST_COLUMNS = ("height", "gimbal_pitch", "gimbal_yaw", "thrust")


class Record:
    """Arrays per JSBSim step of the flight: ``time`` and the recorded columns, in SI; the
    total α (``alpha``: cos α_t = cos α cos β, JSBSim's α = atan2(w, u), β = asin(v/V))."""

    def __init__(self, columns: dict[str, np.ndarray]):
        self.columns = columns

    def __getitem__(self, key: str) -> np.ndarray:
        if key == "alpha":
            c = self.columns
            return np.arccos(np.clip(np.cos(c["alpha_plane"]) * np.cos(c["beta"]), -1.0, 1.0))
        return self.columns[key]

    def until(self, end: int) -> Record:
        """The record's first `end` steps (views of its arrays)."""
        return Record({k: v[:end] for k, v in self.columns.items()})


def start(root: str, name: str, dt: float = DT):
    """A JSBSim executive on the pad of `root`'s aircraft `name`, motor lit, at step `dt`
    (JSBSim's start-up banner off: its debug level is read from JSBSIM_DEBUG, once)."""
    os.environ.setdefault("JSBSIM_DEBUG", "0")
    import jsbsim

    fdm = jsbsim.FGFDMExec(root)
    fdm.set_debug_level(0)
    fdm.set_dt(dt)
    fdm.load_model(name)
    for prop in INTEGRATORS:
        fdm[prop] = ROTATIONAL_INTEGRATOR
    fdm.load_ic("launch", True)
    fdm.run_ic()
    fdm["fcs/throttle-cmd-norm[0]"] = 1.0
    return fdm


def fly(setup: Setup) -> Record:
    """Fly to apogee (3 m below it, or `t_max`); every step's time and columns. With
    `setup.coast`, from the step after the one where the thrust is first 0 after lift-off
    (the motor burnt out) only those columns are read; the others are NaN from there on."""
    fdm = start(setup.root, setup.name)
    for prop, value in zip(MISALIGNMENTS, setup.misalignment, strict=True):
        if value:
            fdm[prop] = value
    fdm["atmosphere/wind-north-fps"] = setup.wind[0] / M_PER_FT
    fdm["atmosphere/wind-east-fps"] = setup.wind[1] / M_PER_FT
    names = setup.columns or COLUMNS
    coast = [n for n in names if n in setup.coast] if setup.coast else []
    if coast and not {"height", "thrust"} <= set(coast):
        raise ValueError(f"the coast columns {coast} need height and thrust")
    manager = fdm.get_property_manager()
    # the height first (the apogee test reads it back), then the other columns; map() of the
    # node type's getter over the nodes reads them without a Python frame per value
    order = ["height", *(n for n in names if n != "height")]
    nodes = [manager.get_node(PROPERTIES[n][0]) for n in order]
    read = type(nodes[0]).get_double_value
    coast_order = [n for n in order if n in coast]
    coast_nodes = [nodes[order.index(n)] for n in coast_order]
    thrust = order.index("thrust") - len(order) if coast else 0  # in the last row
    run = fdm.run
    # the time after each step, JSBSim's clock summed as FGFDMExec sums it (sim_time += dt,
    # checked against its clock at the end): not read each step
    dt = fdm.get_delta_t()
    times = np.cumsum(np.full(math.ceil(setup.t_max / dt) + 2, dt))
    steps = 1 + int(np.count_nonzero(times[:-1] < setup.t_max))  # started before t_max
    rail_top = nodes[0].get_double_value()
    rail_top += setup.rail_length * math.sin(fdm["attitude/theta-rad"]) / M_PER_FT
    on_rail = setup.rail_length > 0.0
    if on_rail:
        for prop in INTEGRATORS:
            fdm[prop] = HELD
    values: list[float] = []  # a list: array("d").extend converts each float by PyArg_Parse
    keep = values.extend
    recorded, width = nodes, len(nodes)
    lit, switch = False, None  # switch: the number of full rows before the coast's
    top, drop = -math.inf, 3.0 / M_PER_FT
    for _ in range(steps):
        run()
        keep(map(read, recorded))
        h = values[-width]
        if on_rail and h >= rail_top:
            for prop in INTEGRATORS:
                fdm[prop] = ROTATIONAL_INTEGRATOR
            on_rail = False
        if h > top:
            top = h
        elif h < top - drop:
            break
        if coast and switch is None:
            if values[thrust] > 0.0:
                lit = True
            elif lit:
                switch = len(values) // width
                recorded, width = coast_nodes, len(coast_nodes)
    data = np.fromiter(values, np.float64, len(values))
    full = len(order)
    rows = len(data) // full if switch is None else switch
    head = data[: rows * full].reshape(rows, full)
    tail = data[rows * full :].reshape(-1, width) if switch is not None else None
    count = rows + (0 if tail is None else len(tail))
    if fdm.get_sim_time() != times[count - 1]:
        raise RuntimeError(
            f"JSBSim's clock reads {fdm.get_sim_time()!r} s after {count} steps of {dt!r} s,"
            f" not their sum {times[count - 1]!r}"
        )
    columns = {"time": times[:count]}
    for i, n in enumerate(order):
        if tail is None:
            column = head[:, i]
        elif n in coast_order:
            column = np.concatenate((head[:, i], tail[:, coast_order.index(n)]))
        else:
            column = np.concatenate((head[:, i], np.full(len(tail), math.nan)))
        columns[n] = column * PROPERTIES[n][1]
    return Record({"time": columns["time"], **{n: columns[n] for n in names}})


def attitude_error(phi, theta, psi, theta_ref, psi_ref):
    """(pitch, yaw) error [rad] of the body x axis against the reference direction
    t = (cos θ_r cos ψ_r, cos θ_r sin ψ_r, −sin θ_r) (local NED): t's components on body z and
    on −body y (3-2-1 Euler angles, Stevens & Lewis Eq. 1.3-20), in plain math:
    Δψ = ψ − ψ_r, A = sin θ cos θ_r cos Δψ − cos θ sin θ_r, B = cos θ_r sin Δψ,
    e_pitch = cos φ A + sin φ B, e_yaw = cos φ B − sin φ A (scalars or arrays)."""
    d_psi = psi - psi_ref
    a = np.sin(theta) * np.cos(theta_ref) * np.cos(d_psi) - np.cos(theta) * np.sin(theta_ref)
    b = np.cos(theta_ref) * np.sin(d_psi)
    return np.cos(phi) * a + np.sin(phi) * b, np.cos(phi) * b - np.sin(phi) * a


def reference_of(record: Record) -> Reference:
    """The reference profile of a (calm, aligned, fins-only) flight's record; the heading
    unwrapped (JSBSim's ψ is in [0, 2π): across north it jumps by 2π, and interpolating
    between the two sides would command ψ ≈ π)."""
    return Reference(
        record["time"], record["theta"], np.unwrap(record["psi"]), record["thrust"],
        record["x_cg"],
    )  # fmt: skip


def conditions_of(record: Record, x_gimbal: float, count: int = 8) -> list[Condition]:
    """`count` flight conditions of the burn for the schedule, evenly spaced in q̄ from 1 kPa
    to the burn's peak: at each level the first step reaching it with the thrust above
    :data:`SCHEDULE_THRUST_FRACTION` of its peak (so the tail-off is not a design point)."""
    thrust, qbar = record["thrust"], record["dynamic_pressure"]
    burning = thrust > SCHEDULE_THRUST_FRACTION * thrust.max()
    levels = np.linspace(1000.0, float(qbar[burning].max()), count)
    picks = [int(np.flatnonzero(burning & (qbar >= level))[0]) for level in levels]
    return [
        Condition(
            velocity=float(record["airspeed"][i]),
            altitude=float(record["altitude"][i]),
            mass=float(record["mass"][i]),
            inertia=float(record["inertia"][i]),
            x_cg=float(record["x_cg"][i]),
            x_gimbal=x_gimbal,
            thrust=float(thrust[i]),
        )
        for i in picks
    ]


@dataclass(frozen=True)
class Outcome:
    """What a flight review asks of one flight. Powered: the flight's own thrust above
    :data:`ACTIVE_THRUST_FRACTION` of its peak; α is the total angle of attack.

    - ``peak_alpha_deg``, ``peak_qbar_alpha_kpa_deg``: the largest α and q̄·α over the powered
      phase above :data:`QBAR_MIN` (the load the airframe sees, not the α of low airspeed);
    - ``peak_gimbal_deg``: the largest gimbal deflection on either axis;
    - ``time_at_gimbal_limit_s``: time with the command on either axis clipped by the gimbal
      limit (|δ_cmd| ≥ the limit, the gimbal channel's clip before the actuator, and the
      controller's anti-windup test) while the motor burns (thrust > 0): the controller asks
      for more than the gimbal has. Not the actuator's position at the limit: its lag closes on
      the stop asymptotically and never reaches it;
    - ``time_at_rate_limit_s``: time with either axis moving at the actuator's rate limit
      (JSBSim's rate limiter moves its output by exactly rate·dt a step while it limits);
    - ``peak_error_deg``: the largest attitude error against the reference, powered;
    - ``burnout_error_deg``: the attitude error (pointing) at burnout, the first step after
      the thrust peak where the thrust falls to the powered threshold;
    - ``outside_fit_fraction``: the fraction of the powered time above :data:`QBAR_MIN` with
      (α, Mach) outside the fitted range (the aerodynamics extrapolated);
    - ``apogee_m``: the largest height above the pad."""

    apogee_m: float
    peak_alpha_deg: float
    peak_qbar_alpha_kpa_deg: float
    peak_gimbal_deg: float
    time_at_gimbal_limit_s: float
    time_at_rate_limit_s: float
    peak_error_deg: float
    burnout_error_deg: float
    outside_fit_fraction: float


def outcome(record: Record, tvc, reference: Reference, model) -> Outcome:
    """The :class:`Outcome` of `record` (`tvc` the vehicle's :class:`Tvc`, `model` the
    :class:`~tvcaero.model.evaluator.AeroModel` whose fitted range counts)."""
    thrust = record["thrust"]
    powered = thrust > ACTIVE_THRUST_FRACTION * thrust.max()
    peak = int(np.argmax(thrust))
    burnout = peak + int(np.argmax(~powered[peak:]))
    # α and the attitude error only up to the last powered step and burnout (elementwise, so
    # the same values as over the whole record, on about a third of its steps)
    end = max(burnout, int(np.flatnonzero(powered)[-1])) + 1
    burn, powered = record.until(end), powered[:end]
    time, qbar = burn["time"], burn["dynamic_pressure"]
    loaded = powered & (qbar > QBAR_MIN)
    alpha = burn["alpha"]
    gimbal = np.maximum(np.abs(record["gimbal_pitch"]), np.abs(record["gimbal_yaw"]))
    command = np.maximum(np.abs(record["command_pitch"]), np.abs(record["command_yaw"]))
    clipped = (thrust > 0.0) & (command >= tvc.gimbal_limit)
    slew = np.maximum(
        np.abs(np.diff(record["gimbal_pitch"], prepend=0.0)),
        np.abs(np.diff(record["gimbal_yaw"], prepend=0.0)),
    )
    pitch, yaw = attitude_error(
        burn["phi"], burn["theta"], burn["psi"],
        np.interp(time, reference.time, reference.theta),
        np.interp(time, reference.time, reference.psi),
    )  # fmt: skip
    error = np.hypot(pitch, yaw)
    outside = model.extrapolated(np.degrees(alpha[loaded]), burn["mach"][loaded])
    return Outcome(
        apogee_m=float(record["height"].max()),
        peak_alpha_deg=math.degrees(float(alpha[loaded].max())),
        peak_qbar_alpha_kpa_deg=float((qbar * np.degrees(alpha))[loaded].max()) / 1000.0,
        peak_gimbal_deg=math.degrees(float(gimbal.max())),
        time_at_gimbal_limit_s=float(np.count_nonzero(clipped)) * DT,
        time_at_rate_limit_s=float(np.count_nonzero(slew >= tvc.rate_limit * DT * (1 - 1e-6))) * DT,
        peak_error_deg=math.degrees(float(error[powered].max())),
        burnout_error_deg=math.degrees(float(error[burnout])),
        outside_fit_fraction=float(np.mean(outside)) if outside.size else 0.0,
    )
