"""The attitude controller per schedule point: a PID on the pitch (and, identically, the yaw)
attitude error, gains by LQR, margins on the full linear model.

The controller commands a moment M [N·m, nose up] from the attitude error e = θ − θ_ref, its
integral and the rate q: M = −(K_i ∫e + K_p e + K_d q); the gimbal angle that makes it is
δ = −M/(T l) (the thrust T [N] of the thrust curve at the flight time, l the pivot's arm
aft of the CG; :mod:`.linear` for δ's sign). Designing in moment units makes the gains
independent of thrust, so one schedule over dynamic pressure q̄ serves both the boost and
the sustain phase (thrust-normalised gains).

Gains: LQR (``control.lqr``) on the frozen-flight-path model x = (∫e, e, q), where over the
short period the path angle is taken as constant, α' = q, so the aerodynamic stiffness and
damping act on the attitude: q' = M_α e + M_q q + M/I. Weights by Bryson's rule (Franklin,
Powell & Emami-Naeini, *Feedback Control of Dynamic Systems*, 7th ed., §7.6.1):
Q = diag(1/∫e_max², 1/e_max², 1/q_max²), R = 1/M_max² with the allowances below and M_max
the moment of the weakest thrust (the sustain phase) at the gimbal limit.

Margins (``control.stability_margins``): the loop broken at the moment command, on the full
(α, q, θ) model of :mod:`.linear`, in series with the actuator lag 1/(τ s + 1) and one
sample of delay (a first-order Padé approximant, ``control.pade``), the sample-and-hold's
half sample plus the computation's half sample.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tvcaero.control.linear import Condition, pitch_model
from tvcaero.model.evaluator import AeroModel

#: Bryson allowances: attitude error [rad], its integral [rad·s], pitch rate [rad/s].
ERROR_MAX = math.radians(1.0)
INTEGRAL_MAX = math.radians(2.0)
RATE_MAX = math.radians(30.0)
#: Required margins at every schedule point (the tests check them).
GAIN_MARGIN_DB = 6.0
PHASE_MARGIN_DEG = 30.0


@dataclass(frozen=True)
class Gains:
    """PID gains in moment units [N·m/rad·s, N·m/rad, N·m/(rad/s)] at one schedule point, the
    point's q̄ [Pa] and the loop's gain margin [dB] and phase margin [deg]."""

    dynamic_pressure: float
    integral: float
    proportional: float
    derivative: float
    gain_margin_db: float
    phase_margin_deg: float


def design(
    model: AeroModel, condition: Condition, moment_max: float, tvc, aero: bool = True
) -> Gains:
    """LQR PID gains at `condition` and their margins (module docstring); `tvc` the vehicle
    file's :class:`~tvcaero.export.vehicle.Tvc`."""
    import control

    pitch = pitch_model(model, condition, aero)
    m_alpha, m_q = pitch.A[1, 0], pitch.A[1, 1]
    inertia = condition.inertia
    A = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, m_alpha, m_q]])
    B = np.array([[0.0], [0.0], [1.0 / inertia]])
    Q = np.diag([INTEGRAL_MAX**-2, ERROR_MAX**-2, RATE_MAX**-2])
    K, _, _ = control.lqr(A, B, Q, np.array([[moment_max**-2]]))
    ki, kp, kd = (float(k) for k in np.asarray(K).ravel())
    gm, pm = margins(pitch, condition, tvc, ki, kp, kd)
    return Gains(condition.dynamic_pressure, ki, kp, kd, gm, pm)


def loop(pitch, condition: Condition, tvc, ki: float, kp: float, kd: float):
    """The loop transfer function broken at the moment command (a ``control`` system)."""
    import control

    arm = condition.x_gimbal - condition.x_cg
    per_moment = pitch.B / (-condition.thrust * arm)  # δ = −M/(T l)
    plant = control.ss(pitch.A, per_moment, np.array([[0, 0, 1.0], [0, 1.0, 0]]), 0)
    actuator = control.tf([1.0], [tvc.time_constant, 1.0])
    delay = control.tf(*control.pade(1.0 / tvc.sample_rate, 1))
    g = control.ss2tf(plant)
    theta, rate = g[0, 0], g[1, 0]
    s = control.tf("s")
    controller_theta = kp + ki / s
    return control.minreal((controller_theta * theta + kd * rate) * actuator * delay, verbose=False)


def margins(pitch, condition: Condition, tvc, ki: float, kp: float, kd: float):
    """(gain margin [dB], phase margin [deg]) of :func:`loop` (inf where never crossed)."""
    import control

    gm, pm, *_ = control.stability_margins(loop(pitch, condition, tvc, ki, kp, kd))
    gm_db = math.inf if not math.isfinite(gm) else 20.0 * math.log10(gm)
    return gm_db, float(pm)


def schedule(
    model: AeroModel, conditions: list[Condition], moment_max: float, tvc, aero: bool = True
) -> list[Gains]:
    """Gains at each condition, sorted by q̄ (the controller interpolates on q̄: :mod:`.fcs`)."""
    gains = [design(model, c, moment_max, tvc, aero) for c in conditions]
    return sorted(gains, key=lambda g: g.dynamic_pressure)
