"""The Monte Carlo's dispersed inputs: each one's distribution in SI (:class:`Distribution`), the
defaults (:data:`DISPERSIONS`) and what each input is (:data:`INPUTS`: its kind of quantity, its
``runs.csv`` column and the factor to that column's unit)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Distribution:
    """A dispersed input's distribution, in its SI unit: ``normal`` (a = mean, b = σ) or
    ``uniform`` (a = low, b = high)."""

    kind: str
    a: float
    b: float

    def draw(self, rng: np.random.Generator) -> float:
        if self.kind == "normal":
            return float(rng.normal(self.a, self.b)) if self.b > 0 else self.a
        return float(rng.uniform(self.a, self.b))

    def describe(self, unit: str, scale: float = 1.0) -> str:
        a, b = self.a * scale, self.b * scale
        if self.kind == "normal":
            return f"normal, mean {a:g} {unit}, σ {b:g} {unit}".replace(" %", "%")
        return f"uniform {a:g}–{b:g} {unit}".replace(" %", "%")


def normal(sigma: float, mean: float = 0.0) -> Distribution:
    return Distribution("normal", mean, sigma)


def uniform(low: float, high: float) -> Distribution:
    return Distribution("uniform", low, high)


@dataclass(frozen=True)
class Dispersions:
    """The dispersed inputs (SI; the relative ones are changes: 0.01 = +1 %); the defaults
    in :data:`DISPERSIONS`."""

    wind_speed: Distribution  # m/s at 20 ft
    wind_toward: Distribution  # rad from north
    gust_amplitude: Distribution  # m/s
    gust_toward: Distribution  # rad
    gust_onset: Distribution  # s
    gust_half_duration: Distribution  # s
    impulse: Distribution  # rel
    burn_time: Distribution  # rel
    dry_mass: Distribution  # rel
    cg: Distribution  # m, aft
    inertia: Distribution  # rel
    actuator_lag: Distribution  # rel
    rate_limit: Distribution  # rel
    misalignment_pitch: Distribution  # rad
    misalignment_yaw: Distribution  # rad


#: The default dispersions (config.yaml's ``montecarlo.dispersions`` replaces any of them).
DISPERSIONS = Dispersions(
    wind_speed=uniform(0.0, 5.0),
    wind_toward=uniform(0.0, 2 * math.pi),
    gust_amplitude=uniform(0.0, 5.0),
    gust_toward=uniform(0.0, 2 * math.pi),
    gust_onset=uniform(0.5, 8.0),
    gust_half_duration=uniform(0.1, 0.5),
    impulse=normal(0.01),
    burn_time=normal(0.01),
    dry_mass=normal(0.02),
    cg=normal(0.010),
    inertia=normal(0.05),
    actuator_lag=normal(0.10),
    rate_limit=normal(0.05),
    misalignment_pitch=normal(math.radians(0.25)),
    misalignment_yaw=normal(math.radians(0.25)),
)


#: Each dispersed input: its kind of quantity (tvcaero.settings.units; "relative": a fraction or
#: "%"), its runs.csv column and the factor from SI to that column's unit.
INPUTS = {
    "wind_speed": ("velocity", "wind_20ft_m_s", 1.0),
    "wind_toward": ("angle", "wind_toward_deg", 180 / math.pi),
    "gust_amplitude": ("velocity", "gust_m_s", 1.0),
    "gust_toward": ("angle", "gust_toward_deg", 180 / math.pi),
    "gust_onset": ("time", "gust_onset_s", 1.0),
    "gust_half_duration": ("time", "gust_half_duration_s", 1.0),
    "impulse": ("relative", "impulse_rel", 1.0),
    "burn_time": ("relative", "burn_time_rel", 1.0),
    "dry_mass": ("relative", "dry_mass_rel", 1.0),
    "cg": ("length", "cg_offset_m", 1.0),
    "inertia": ("relative", "inertia_rel", 1.0),
    "actuator_lag": ("relative", "actuator_lag_rel", 1.0),
    "rate_limit": ("relative", "rate_limit_rel", 1.0),
    "misalignment_pitch": ("angle", "misalignment_pitch_deg", 180 / math.pi),
    "misalignment_yaw": ("angle", "misalignment_yaw_deg", 180 / math.pi),
}
#: Inputs that must stay positive: drawn values for which the flight would be meaningless.
POSITIVE = ("wind_speed", "gust_half_duration")
