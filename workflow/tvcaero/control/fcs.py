"""The attitude controller of :mod:`.design` as JSBSim flight-control components (issue 22),
and the Monte Carlo's wind (:func:`wind_system`).

The controller runs inside ``FGFDMExec.run()``: a ``<system>`` generated from the gain
schedule and the reference flight, inserted into the aircraft before the gimbal channel
(:func:`tvcaero.export.jsbsim.write_root`'s `controller`), so the flight loop in Python only
steps JSBSim and records. Its channel runs every ``steps_per_sample`` JSBSim steps
(``execrate``: the sample rate of the vehicle file's ``tvc`` block) and computes, with
every property in SI (rad, rad/s, N·m):

- the reference: θ_ref, ψ_ref (unwrapped), the allocation's arm T·(x_gimbal − x_cg) and
  whether the controller acts (the reference thrust above the active fraction of its peak),
  tables on the simulation time holding only the rows that linear interpolation needs to
  reproduce every step of the reference flight within :data:`ANGLE_TOLERANCE` or
  :data:`RELATIVE_TOLERANCE` (a few hundred rows instead of ten thousand: loading is fast);
- the attitude error of the body axis against the reference direction
  t = (cos θ_r cos ψ_r, cos θ_r sin ψ_r, −sin θ_r) in local NED, as its components on the body
  z and −y axes (:func:`tvcaero.control.flight.attitude_error`, the same plain math): with
  Δψ = ψ − ψ_r, A = sin θ cos θ_r cos Δψ − cos θ sin θ_r, B = cos θ_r sin Δψ,
  e_pitch = cos φ A + sin φ B and e_yaw = cos φ B − sin φ A;
- the gains K_i, K_p, K_d: tables on q̄ (``aero/qbar-psf``, the schedule's q̄ in psf),
  linear between points and held beyond the ends (JSBSim's tables clamp);
- the command δ = (K_i ∫e + K_p e + K_d ω)/(T l) on each axis (ω = q in pitch, r in yaw;
  δ = −M/(T l) with M = −(K_i ∫e + K_p e + K_d ω), :mod:`.design`), 0 while inactive, written
  to the gimbal command (clipped and lagged by the gimbal channel);
- the integral ∫e advanced by e/sample_rate (rectangular, after the command, as the sample's
  command uses the integral so far) only while active and |δ| below the gimbal limit
  (conditional integration, the anti-windup of :mod:`.design`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from xml.etree.ElementTree import Element, SubElement

import numpy as np

from tvcaero.control.design import Gains
from tvcaero.control.speed import gate
from tvcaero.export.jsbsim import GIMBAL_COMMANDS
from tvcaero.export.vehicle import Tvc
from tvcaero.settings.english_units import M_PER_FT, PA_PER_PSF

PREFIX = "fcs/tvcaero/controller"
#: How closely the reference tables reproduce the reference flight between their rows: angles
#: [rad], and the thrust and arm relative to their peaks (:func:`breakpoints`).
ANGLE_TOLERANCE = 1e-5
RELATIVE_TOLERANCE = 1e-4
AXES = (("pitch", "velocities/q-rad_sec"), ("yaw", "velocities/r-rad_sec"))


def _op(parent: Element, tag: str, *children) -> Element:
    """An operation of a JSBSim ``<function>`` whose arguments are property names (str),
    numbers (float) or elements made by callables (``lambda e: _op(e, ...)``)."""
    element = SubElement(parent, tag)
    for child in children:
        if isinstance(child, str):
            SubElement(element, "property").text = child
        elif isinstance(child, float | int):
            SubElement(element, "value").text = repr(float(child))
        else:
            child(element)
    return element


def op(tag: str, *children):
    return lambda parent: _op(parent, tag, *children)


def _function(channel: Element, name: str, build, output: str | None = None) -> str:
    component = SubElement(channel, "fcs_function", name=f"{PREFIX}/{name}")
    build(SubElement(component, "function"))
    if output is not None:
        SubElement(component, "output").text = output
    return f"{PREFIX}/{name}"


def breakpoints(x: np.ndarray, y: np.ndarray, tolerance: float) -> np.ndarray:
    """Indices of the rows of (x, y) that a table needs: between consecutive kept rows the
    linear interpolation reproduces every dropped row within `tolerance` (Ramer–Douglas–
    Peucker in y: a span's row farthest from its chord is kept and both halves examined
    again, until every chord is within `tolerance`; the first and last rows kept)."""
    keep, spans = {0, len(x) - 1}, [(0, len(x) - 1)]
    while spans:
        i, j = spans.pop()
        if j - i < 2:
            continue
        inner = slice(i + 1, j)
        deviation = np.abs(np.interp(x[inner], (x[i], x[j]), (y[i], y[j])) - y[inner])
        k = int(np.argmax(deviation))
        if deviation[k] > tolerance:
            keep.add(i + 1 + k)
            spans += [(i, i + 1 + k), (i + 1 + k, j)]
    return np.array(sorted(keep))


def _table(variable: str, xs, ys, tolerance: float | None = None):
    """A ``<table>`` on `variable`; with `tolerance`, only the rows :func:`breakpoints` keeps."""
    xs, ys = np.asarray(xs, float), np.asarray(ys, float)
    if tolerance is not None:
        rows = breakpoints(xs, ys, tolerance)
        xs, ys = xs[rows], ys[rows]

    def build(parent: Element) -> Element:
        table = SubElement(parent, "table")
        SubElement(table, "independentVar", lookup="row").text = variable
        data = SubElement(table, "tableData")
        data.text = "\n" + "".join(
            f"{float(x)!r} {float(y)!r}\n" for x, y in zip(xs, ys, strict=True)
        )
        return table

    return build


def controller_system(
    reference, gains: list[Gains], tvc: Tvc, steps_per_sample: int, active_fraction: float
) -> Element:
    """The controller's ``<system>`` (module docstring); `reference` a
    :class:`~tvcaero.control.flight.Reference`, `gains` sorted by q̄."""
    system = Element("system", name="tvcaero controller")
    integrals = {axis: f"{PREFIX}/integral-{axis}-rad_s" for axis, _ in AXES}
    for prop in integrals.values():
        SubElement(system, "property", value="0.0").text = prop
    channel = SubElement(
        system, "channel", name="tvcaero controller", execrate=str(steps_per_sample)
    )
    t, time = "simulation/sim-time-sec", reference.time
    theta_ref = _function(
        channel, "theta-ref-rad", _table(t, time, reference.theta, ANGLE_TOLERANCE)
    )
    psi_ref = _function(channel, "psi-ref-rad", _table(t, time, reference.psi, ANGLE_TOLERANCE))
    arm_values = reference.thrust * (tvc.gimbal_from_nose - reference.x_cg)
    arm = _function(
        channel,
        "arm-n_m_rad",
        _table(t, time, arm_values, RELATIVE_TOLERANCE * float(np.abs(arm_values).max())),
    )
    peak = float(reference.thrust.max())
    rows = breakpoints(time, reference.thrust, RELATIVE_TOLERANCE * peak)
    thrust_times, thrusts = time[rows], reference.thrust[rows]
    active = _function(
        channel,
        "active",
        op("gt", _table(t, thrust_times, thrusts), active_fraction * peak),
    )
    phi, theta, psi = (f"attitude/{a}-rad" for a in ("phi", "theta", "psi"))
    d_psi = _function(channel, "delta-psi-rad", op("difference", psi, psi_ref))
    a = _function(
        channel,
        "error-a",
        op(
            "difference",
            op("product", op("sin", theta), op("cos", theta_ref), op("cos", d_psi)),
            op("product", op("cos", theta), op("sin", theta_ref)),
        ),
    )
    b = _function(channel, "error-b", op("product", op("cos", theta_ref), op("sin", d_psi)))
    errors = {
        "pitch": _function(
            channel,
            "error-pitch-rad",
            op("sum", op("product", op("cos", phi), a), op("product", op("sin", phi), b)),
        ),
        "yaw": _function(
            channel,
            "error-yaw-rad",
            op("difference", op("product", op("cos", phi), b), op("product", op("sin", phi), a)),
        ),
    }
    q_psf = [g.dynamic_pressure / PA_PER_PSF for g in gains]
    k = {
        key: _function(
            channel, f"k{key[0]}", _table("aero/qbar-psf", q_psf, [getattr(g, key) for g in gains])
        )
        for key in ("integral", "proportional", "derivative")
    }
    for (axis, rate), command in zip(AXES, GIMBAL_COMMANDS, strict=True):
        moment = op(
            "sum",
            op("product", k["integral"], integrals[axis]),
            op("product", k["proportional"], errors[axis]),
            op("product", k["derivative"], rate),
        )
        delta = _function(
            channel,
            f"delta-{axis}-rad",
            op("ifthen", active, op("quotient", moment, arm), 0.0),
            output=command,
        )
        within = op("lt", op("abs", delta), float(tvc.gimbal_limit))
        step = op("product", errors[axis], 1.0 / tvc.sample_rate, active, within)
        _function(
            channel,
            f"integral-{axis}-next",
            op("sum", integrals[axis], step),
            output=integrals[axis],
        )
    # constant from the reference's last burning row on: between and after rows of thrust 0
    # the table is 0, so inactive, δ = 0 and the integral advanced by 0
    burning = np.flatnonzero(thrusts != 0.0)
    if burning.size and burning[-1] + 1 < len(thrusts):
        settled = op("ge", t, float(thrust_times[burning[-1] + 1]))
        gate(system, channel, "controller", settled, lasting=True)
    return system


@dataclass(frozen=True)
class Wind:
    """A flight's wind, SI: the speed W20 at 20 ft (6.1 m) and the direction it blows toward
    [rad from north], sheared with height by MIL-F-8785C's logarithmic profile (§3.7.3.3,
    Eq. for the low-altitude mean wind) W(h) = W20 ln(h/z0)/ln(20 ft/z0) with the surface
    roughness z0, h held within [:data:`WIND_FLOOR`, 1000 ft] (the profile's range); plus a
    discrete 1-cosine gust (MIL-HDBK-1797 §A.3.7.3.1, MIL-F-8785C §3.7.5) of amplitude V_m
    toward its own direction, in time: v = V_m/2 (1 − cos(π (t − t0)/T)) for t0 ≤ t ≤ t0 + 2T
    (the gust of length d_m = V T crossed at airspeed V)."""

    speed_20ft: float
    toward: float
    roughness: float
    gust_amplitude: float = 0.0
    gust_toward: float = 0.0
    gust_onset: float = 0.0
    gust_half_duration: float = 1.0


WIND_FLOOR = 1.0  # m: below it (on the pad) the log profile is held at its value there
WIND_CEILING = 1000.0 * M_PER_FT  # m: MIL-F-8785C's low-altitude profile ends at 1000 ft


def wind_system(w: Wind) -> Element:
    """The ``<system>`` writing ``atmosphere/wind-{north,east}-fps`` every step (:class:`Wind`)."""
    system = Element("system", name="tvcaero wind")
    channel = SubElement(system, "channel", name="tvcaero wind")
    height = op(
        "min",
        op("max", "position/h-agl-ft", WIND_FLOOR / M_PER_FT),
        WIND_CEILING / M_PER_FT,
    )
    z0 = w.roughness / M_PER_FT
    scale = w.speed_20ft / M_PER_FT / math.log(20.0 / z0)
    steady = _function(
        channel, "wind-fps", op("product", scale, op("ln", op("quotient", height, z0)))
    )
    t = "simulation/sim-time-sec"
    centre = w.gust_onset + w.gust_half_duration
    shape = op(
        "product",
        0.5 * w.gust_amplitude / M_PER_FT,
        op(
            "difference",
            1.0,
            op(
                "cos",
                op("product", math.pi / w.gust_half_duration, op("difference", t, w.gust_onset)),
            ),
        ),
    )
    gust = _function(
        channel,
        "gust-fps",
        op(
            "ifthen",
            op("lt", op("abs", op("difference", t, centre)), w.gust_half_duration),
            shape,
            0.0,
        ),
    )
    for axis, trig in (("north", math.cos), ("east", math.sin)):
        _function(
            channel,
            f"wind-{axis}-fps",
            op(
                "sum",
                op("product", steady, trig(w.toward)),
                op("product", gust, trig(w.gust_toward)),
            ),
            output=f"atmosphere/wind-{axis}-fps",
        )
    # constant from where the profile is held at its ceiling (min(h, ceiling) = ceiling) and
    # the gust has passed (t − centre ≥ T: the gust's test is false and it is 0 from then on)
    settled = op(
        "and",
        op("ge", op("difference", t, centre), w.gust_half_duration),
        op("ge", "position/h-agl-ft", WIND_CEILING / M_PER_FT),
    )
    gate(system, channel, "wind", settled)
    return system


def steps_per_sample(sample_rate: float, dt: float) -> int:
    """JSBSim steps per controller sample (at least 1)."""
    return max(1, round(1.0 / (sample_rate * dt)))


__all__ = ["Wind", "controller_system", "steps_per_sample", "wind_system"]
