"""The rocket's outer shape: a body of revolution (nose, cylinder, optional boattail) and a
set of equally spaced trapezoidal fins of finite thickness, in metres, nose tip at x = 0, the
body axis along +x (aft).

Nose profiles r(x), 0 ≤ x ≤ L_n, base radius R (Crowell, *The Descriptive Geometry of Nose
Cones*, 1996, the conic, tangent ogive and Haack series sections):

- cone: r = R·x/L_n;
- tangent ogive: ρ = (R² + L_n²)/(2R), r = √(ρ² − (L_n − x)²) + R − ρ;
- von Kármán (Haack series, C = 0): θ = arccos(1 − 2x/L_n), r = (R/√π)·√(θ − sin(2θ)/2).

A boattail is a conical frustum from R to the aft radius over its length, ending at the base.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

NOSE_SHAPES = ("cone", "tangent_ogive", "von_karman")
FIN_SECTIONS = ("flat", "wedge")


@dataclass(frozen=True)
class Body:
    """A body of revolution [m]: nose `nose_shape` of length `nose_length`, total `length`
    from the nose tip to the base, `diameter` of the cylinder, and an optional boattail of
    `boattail_length` ending at `aft_diameter` (0 length: none)."""

    nose_shape: str
    nose_length: float
    length: float
    diameter: float
    boattail_length: float = 0.0
    aft_diameter: float | None = None

    @property
    def radius(self) -> float:
        return 0.5 * self.diameter

    @property
    def aft_radius(self) -> float:
        """Radius of the base [m]."""
        if self.boattail_length == 0.0 or self.aft_diameter is None:
            return self.radius
        return 0.5 * self.aft_diameter

    def radius_at(self, x: np.ndarray | float) -> np.ndarray:
        """r(x) [m] for 0 ≤ x ≤ length (the profiles of the module docstring)."""
        x = np.asarray(x, dtype=float)
        big_r, nose = self.radius, self.nose_length
        xi = np.clip(x, 0.0, nose)
        if self.nose_shape == "cone":
            r_nose = big_r * xi / nose
        elif self.nose_shape == "tangent_ogive":
            rho = (big_r**2 + nose**2) / (2.0 * big_r)
            r_nose = np.sqrt(np.maximum(rho**2 - (nose - xi) ** 2, 0.0)) + big_r - rho
        elif self.nose_shape == "von_karman":
            theta = np.arccos(np.clip(1.0 - 2.0 * xi / nose, -1.0, 1.0))
            r_nose = big_r / math.sqrt(math.pi) * np.sqrt(theta - np.sin(2.0 * theta) / 2.0)
        else:  # settings refuse other names
            raise ValueError(f"unknown nose shape {self.nose_shape!r}")
        start = self.length - self.boattail_length
        along = np.clip((x - start) / self.boattail_length, 0.0, 1.0) if self.boattail_length else 0
        r_aft = big_r + (self.aft_radius - big_r) * along
        return np.where(x <= nose, r_nose, r_aft)


@dataclass(frozen=True)
class FinSet:
    """N equally spaced trapezoidal fins [m]: root chord `root_chord` ending (trailing edge) at
    `trailing_edge_from_nose`, `tip_chord`, `span` from the body surface, tip leading edge
    `sweep_length` aft of the root leading edge; `thickness` at the thickest chord station;
    `section` ``flat`` (constant thickness, square edges) or ``wedge`` (sharp leading edge,
    thickness growing linearly to `thickness` at a blunt trailing edge); the first fin at
    `roll_deg` from the lift direction about the body axis, the others every 360/N degrees."""

    count: int
    root_chord: float
    tip_chord: float
    span: float
    sweep_length: float
    trailing_edge_from_nose: float
    thickness: float
    section: str = "flat"
    roll_deg: float = 45.0

    @property
    def root_leading_edge(self) -> float:
        return self.trailing_edge_from_nose - self.root_chord

    def section_outline(self) -> np.ndarray:
        """The section as (chord fraction, thickness fraction of `thickness`) points, one
        closed polygon in order (first point not repeated), counter-clockwise seen from the
        tip."""
        if self.section == "wedge":
            return np.array([(0.0, 0.0), (1.0, -0.5), (1.0, 0.5)])
        if self.section == "flat":
            return np.array([(0.0, -0.5), (1.0, -0.5), (1.0, 0.5), (0.0, 0.5)])
        raise ValueError(f"unknown fin section {self.section!r}")  # settings refuse others

    def angles(self) -> np.ndarray:
        """Each fin's angle about +x from the lift direction [rad]."""
        return np.radians(self.roll_deg) + 2.0 * np.pi * np.arange(self.count) / self.count


@dataclass(frozen=True)
class Rocket:
    """The shape the mesh is cut around."""

    body: Body
    fins: FinSet
