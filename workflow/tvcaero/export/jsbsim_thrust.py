"""A thrust curve F(t) as the thrust table of a JSBSim solid ``rocket_engine``.

JSBSim's solid motor (``src/models/propulsion/FGRocket.cpp``) looks its vacuum thrust up in a
table of **propellant burned** W [lb], not of time, and burns ẇ = F/Isp [lb/s] each step; for
the first ``builduptime`` seconds it multiplies the thrust by sin(π/2·t/t_b). So a thrust curve
becomes a table by its cumulative impulse: W(t) = ∫₀ᵗ F dt / Isp, with Isp = I_total/W_prop
(lbf·s per lb of propellant, the vehicle's propellant mass), so that burning the whole
propellant delivers the curve's total impulse exactly. Three details:

- Between two rows of the CSV F is linear in t, so F(W) = √(F_a² + 2·(dF/dt)·Isp·(W − W_a)) is
  not linear in W; each segment is cut into :data:`SUBDIVISIONS` pieces of equal time so that
  JSBSim's linear interpolation in W follows it closely.
- A curve starting at F = 0 would never burn (ẇ = 0): its first segment, the linear ignition
  ramp 0 → F₁ over t₁, becomes JSBSim's sine build-up at constant table thrust F₁ with
  t_b = t₁·π/4, which delivers the ramp's impulse F₁t₁/2 (∫₀^t_b F₁ sin(πt/2t_b) dt = 2F₁t_b/π),
  so everything after it runs 0.215·t₁ early.
- A curve ending at F = 0 would, interpolated linearly in W, decay exponentially and never
  finish; the last row's thrust is x·F_{n−1} with 2(1 − x) = −ln x (x ≈ 0.2032), which makes the
  last piece last as long as on the curve, and the motor stops when the tank is empty.
Thrust between the first and the last row must be positive (a solid motor cannot relight).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from scipy.optimize import brentq

from tvcaero.errors import ConfigError
from tvcaero.settings.english_units import KG_PER_LB, N_PER_LBF

#: Pieces of equal time each linear segment of the thrust curve is cut into.
SUBDIVISIONS = 16
#: x with 2(1 − x) = −ln x: the last row's thrust over the previous one's (see module docstring).
TAIL_FRACTION = brentq(lambda x: 2.0 * (1.0 - x) + math.log(x), 0.01, 0.99, xtol=1e-15)


@dataclass(frozen=True)
class ThrustTable:
    """The engine's ``isp`` [s], ``builduptime`` [s] and table rows (propellant burned [lb],
    thrust [lbf]); the propellant weight [lb] the tank must hold."""

    isp: float
    buildup_time: float
    rows: tuple[tuple[float, float], ...]
    propellant_lb: float


def thrust_table(
    times: list[float], thrusts_n: list[float], propellant_kg: float, source: str
) -> ThrustTable:
    """The table of the curve (`times` [s], `thrusts_n` [N]) for `propellant_kg` of propellant;
    `source` names the curve in messages."""
    if any(f <= 0 for f in thrusts_n[1:-1]):
        raise ConfigError(
            f"{source}: the thrust is 0 between ignition and burnout; a JSBSim solid motor "
            "cannot relight: give a positive thrust at every row but the first and the last"
        )
    thrusts = [f / N_PER_LBF for f in thrusts_n]
    impulse = sum(
        0.5 * (thrusts[i] + thrusts[i + 1]) * (times[i + 1] - times[i])
        for i in range(len(times) - 1)
    )
    propellant_lb = propellant_kg / KG_PER_LB
    isp = impulse / propellant_lb
    start, buildup = 0, 0.0
    burned = 0.0
    rows = []
    if thrusts[0] == 0.0:  # the ignition ramp becomes the sine build-up (module docstring)
        buildup = times[1] * math.pi / 4.0
        burned = 0.5 * thrusts[1] * times[1] / isp
        rows.append((0.0, thrusts[1]))
        start = 1
    rows.append((burned, thrusts[start]))
    for i in range(start, len(times) - 1):
        f_a, f_b, duration = thrusts[i], thrusts[i + 1], times[i + 1] - times[i]
        for k in range(1, SUBDIVISIONS + 1):
            f_k = f_a + (f_b - f_a) * k / SUBDIVISIONS
            f_previous = f_a + (f_b - f_a) * (k - 1) / SUBDIVISIONS
            burned += 0.5 * (f_previous + f_k) * duration / SUBDIVISIONS / isp
            rows.append((burned, f_k))
    if rows[-1][1] == 0.0:
        rows[-1] = (rows[-1][0], TAIL_FRACTION * rows[-2][1])
    return ThrustTable(isp, buildup, tuple(rows), propellant_lb)
