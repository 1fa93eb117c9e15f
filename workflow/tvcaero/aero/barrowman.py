"""Barrowman's estimate of the normal-force slope and centre of pressure, for comparison with
the fitted static models (printed beside the fitted centre of pressure; docs/cfd.md).

J. S. Barrowman, *The Practical Calculation of the Aerodynamic Characteristics of Slender
Finned Vehicles*, M.S. thesis, Catholic University of America, 1967; as set out in the
OpenRocket technical documentation (S. Niskanen, 2013), section 3.2:

- a body segment between stations x₀ < x₁ of cross-sections A₀, A₁ and volume V (slender-body
  theory, techdoc Eqs 3.18 and 3.28): (C_Nα) = 2(A₁ − A₀)/S_ref per radian at
  x_cp = (x₁A₁ − x₀A₀ − V)/(A₁ − A₀) (a cone: 2/3 of its length); the cylinder carries none;
- the fin set: :func:`tvcaero.aero.damping.fin_set_normal_force_slope` (techdoc Eqs 3.40 and 3.56,
  the Diederich slope with N/2 fins and body interference) at the quarter chord of the mean
  aerodynamic chord, :func:`tvcaero.aero.damping.fin_aerodynamic_center` (techdoc Eq 3.34, which
  equals Barrowman's fin centre-of-pressure formula).

The rocket's slope is the sum and its centre of pressure the slope-weighted mean. Slender-body
theory ignores body lift at angle of attack and the fins' thickness: at small α this is the
estimate teams use (OpenRocket, RockSim), not a measurement.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import quad

from tvcaero.aero.damping import FinGeometry, fin_aerodynamic_center, fin_set_normal_force_slope
from tvcaero.aero.shape import Body


@dataclass(frozen=True)
class Estimate:
    """(C_Nα) [1/rad] referenced to S_ref, and the centre of pressure [m aft of the nose tip]."""

    normal_force_slope: float
    center_of_pressure: float


def body_segment(body: Body, start: float, end: float, reference_area: float) -> Estimate:
    """The slope and centre of pressure of the body between `start` and `end` [m]."""
    area = lambda x: math.pi * float(body.radius_at(x)) ** 2  # noqa: E731
    a0, a1 = area(start), area(end)
    volume = quad(area, start, end, limit=200, points=[body.nose_length])[0] if end > start else 0
    if a1 == a0:
        return Estimate(0.0, 0.5 * (start + end))
    return Estimate(2.0 * (a1 - a0) / reference_area, (end * a1 - start * a0 - volume) / (a1 - a0))


def estimate(
    body: Body,
    fins: FinGeometry,
    mach: float,
    reference_area: float,
    *,
    fin_count_factor: bool = True,
    body_interference: bool = True,
) -> Estimate:
    """The rocket's Barrowman slope and centre of pressure at `mach` (module docstring)."""
    parts = [body_segment(body, 0.0, body.nose_length, reference_area)]
    if body.boattail_length:
        parts.append(
            body_segment(body, body.length - body.boattail_length, body.length, reference_area)
        )
    slope = fin_set_normal_force_slope(
        fins,
        mach,
        reference_area,
        fin_count_factor=fin_count_factor,
        body_interference=body_interference,
    )
    parts.append(Estimate(float(slope), fin_aerodynamic_center(fins)))
    total = sum(p.normal_force_slope for p in parts)
    center = float(
        np.dot([p.normal_force_slope for p in parts], [p.center_of_pressure for p in parts])
    )
    return Estimate(total, center / total)
