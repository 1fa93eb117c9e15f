"""The ``cfd`` block and the body of the ``geometry`` block, read into typed SI settings.

:func:`rocket_of` builds the :class:`~.shape.Rocket` from ``geometry`` (the fin set the damping
terms use, plus ``body``, ``fin_thickness``, ``fin_section``, ``fin_roll``) and checks that
the two describe one vehicle (the body radius at the fins, fins on the cylinder, behind the
nose and ahead of the base). :func:`cfd_of` reads the ``cfd`` block. Units with pint
(:mod:`tvcaero.settings.units`), messages with the key's file and line.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from tvcaero.aero.damping import FinGeometry
from tvcaero.aero.shape import Body, FinSet, Rocket
from tvcaero.errors import ConfigError
from tvcaero.settings.units import to_si

Where = Callable[[str], str]
#: The forceCoeffs function object of the whole rocket, which the pipeline reads
#: (``exports.openfoam.function_object`` when the cfd block is set).
TOTAL = "coeffs"
#: Relative tolerance of the checks that two keys give the same size.
_SAME = 1e-6


@dataclass(frozen=True)
class MeshSettings:
    """The background box [body lengths], its cell at level 0 [m], snappyHexMesh levels, the
    matrix's grid level and the ratio r between levels."""

    upstream: float
    downstream: float
    radial: float
    background_cell: float
    surface_level: tuple[int, int]
    fin_level: int
    feature_level: int
    wake_level: int
    level: int
    ratio: float

    def cell(self, level: int) -> float:
        """The background cell at grid `level` [m]: background_cell / ratio**level."""
        return self.background_cell / self.ratio**level


@dataclass(frozen=True)
class SolverSettings:
    """rhoSimpleFoam's iterations and residual target, the job's cores and cluster resources,
    the turbulence model and its freestream values."""

    iterations: int
    residual: float
    threads: int
    mem_mb: int
    runtime: int
    turbulence: str
    intensity: float
    viscosity_ratio: float


@dataclass(frozen=True)
class GridStudy:
    """The case solved on three grid levels (coarse, medium, fine)."""

    alpha_deg: float
    mach: float
    levels: tuple[int, int, int]


@dataclass(frozen=True)
class CfdSettings:
    """The run matrix (the product ``alpha_deg`` × ``mach``, then the single ``points``, each
    (α [deg], Mach)) and how each case is meshed and solved."""

    alpha_deg: tuple[float, ...]
    mach: tuple[float, ...]
    points: tuple[tuple[float, float], ...]
    cases: str
    template: str | None
    experiment: str | None
    mesh: MeshSettings
    solver: SolverSettings
    grid_study: GridStudy | None


def rocket_of(geometry: dict[str, Any], fins: FinGeometry, at: Where) -> Rocket | None:
    """The rocket of the ``geometry`` block, or None without ``geometry.body``."""
    section = geometry.get("body")
    if section is None:
        return None

    def length(key: str, text: object, may_be_zero: bool = False) -> float:
        value = to_si(text, "length", at(key))
        if value < 0 or (value == 0 and not may_be_zero):
            raise ConfigError(f"{at(key)}: {text!r} must be positive")
        return value

    boattail = length("geometry.body.boattail_length", section.get("boattail_length", "0 m"), True)
    aft = section.get("aft_diameter")
    if boattail > 0 and aft is None:
        raise ConfigError(
            f"{at('geometry.body.boattail_length')}: a boattail needs geometry.body.aft_diameter "
            "(the base diameter); add it, or set boattail_length to 0"
        )
    body = Body(
        nose_shape=section["nose_shape"],
        nose_length=length("geometry.body.nose_length", section["nose_length"]),
        length=length("geometry.body.length", section["length"]),
        diameter=length("geometry.body.diameter", section["diameter"]),
        boattail_length=boattail,
        # without a boattail the base is the cylinder's: no aft diameter, whatever is written
        aft_diameter=None
        if aft is None or boattail == 0
        else length("geometry.body.aft_diameter", aft),
    )
    if "fin_thickness" not in geometry:
        raise ConfigError(
            f"{at('geometry')}: geometry.body needs geometry.fin_thickness (the fins' thickness "
            "at their thickest chord station) for the rocket's surface; add it"
        )
    fin_set = FinSet(
        count=fins.fin_count,
        root_chord=fins.root_chord,
        tip_chord=fins.tip_chord,
        span=fins.span,
        sweep_length=fins.leading_edge_sweep_length,
        trailing_edge_from_nose=fins.fin_trailing_edge_from_nose,
        thickness=length("geometry.fin_thickness", geometry["fin_thickness"]),
        section=geometry.get("fin_section", "flat"),
        roll_deg=math.degrees(
            to_si(geometry.get("fin_roll", "45 deg"), "angle", at("geometry.fin_roll"))
        ),
    )
    _check(body, fin_set, fins, at)
    return Rocket(body=body, fins=fin_set)


def _check(body: Body, fin_set: FinSet, fins: FinGeometry, at: Where) -> None:
    def refuse(key: str, what: str) -> None:
        raise ConfigError(f"{at(key)}: {what}")

    if not body.nose_length < body.length - body.boattail_length:
        refuse("geometry.body.nose_length", "the nose and the boattail are longer than the body")
    if abs(body.radius - fins.body_radius_at_fins) > _SAME * body.radius:
        refuse(
            "geometry.body_radius_at_fins",
            f"{fins.body_radius_at_fins:g} m is not half geometry.body.diameter "
            f"({body.radius:g} m): the damping terms and the CFD surface would describe "
            "different rockets; make them agree",
        )
    if fin_set.root_leading_edge < body.nose_length * (1 - _SAME):
        refuse("geometry.fin_trailing_edge_from_nose", "the fins' root starts on the nose")
    if fin_set.trailing_edge_from_nose > (body.length - body.boattail_length) * (1 + _SAME):
        refuse(
            "geometry.fin_trailing_edge_from_nose",
            f"the fins end {fin_set.trailing_edge_from_nose:g} m from the nose tip, behind the "
            f"cylinder (which ends at {body.length - body.boattail_length:g} m): the fins must "
            "sit on the cylinder",
        )
    if not 0 < fin_set.thickness < min(fin_set.root_chord, fins.span):
        refuse("geometry.fin_thickness", "must be positive and smaller than the chord and span")
    if (
        body.aft_diameter is not None
        and body.boattail_length
        and not 0 < body.aft_radius < body.radius
    ):
        refuse("geometry.body.aft_diameter", "a boattail narrows: between 0 and the diameter")


def cfd_of(section: dict[str, Any] | None, rocket: Rocket | None, at: Where) -> CfdSettings | None:
    """The ``cfd`` block (schema defaults filled in), or None when it is absent."""
    if section is None:
        return None
    if rocket is None:
        raise ConfigError(
            f"{at('cfd')}: the CFD set-up builds the rocket's surface from geometry.body, which "
            "is missing; add geometry.body (nose_shape, nose_length, length, diameter) and "
            "geometry.fin_thickness"
        )
    for key in ("alpha_deg", "mach"):
        values = section[key]
        if len(set(values)) != len(values):
            raise ConfigError(f"{at('cfd.' + key)}: {values} lists a value twice")
    product = {(float(a), float(m)) for a in section["alpha_deg"] for m in section["mach"]}
    points: list[tuple[float, float]] = []
    for i, point in enumerate(section["points"]):
        state = (float(point["alpha_deg"]), float(point["mach"]))
        if state in product or state in points:
            raise ConfigError(
                f"{at(f'cfd.points[{i}]')}: alpha {state[0]:g} deg, Mach {state[1]:g} is already "
                "a case of the matrix"
            )
        points.append(state)
    mesh, solver = section["mesh"], section["solver"]
    cell = mesh.get("background_cell")
    background = (
        8.0 * rocket.body.diameter
        if cell is None
        else to_si(cell, "length", at("cfd.mesh.background_cell"))
    )
    low, high = mesh["surface_level"]
    if low > high:
        raise ConfigError(f"{at('cfd.mesh.surface_level')}: [{low}, {high}]: min above max")
    study = section.get("grid_study")
    return CfdSettings(
        alpha_deg=tuple(float(a) for a in section["alpha_deg"]),
        mach=tuple(float(m) for m in section["mach"]),
        points=tuple(points),
        cases=section["cases"],
        template=section["template"],
        experiment=section["experiment"],
        mesh=MeshSettings(
            upstream=float(mesh["upstream"]),
            downstream=float(mesh["downstream"]),
            radial=float(mesh["radial"]),
            background_cell=background,
            surface_level=(int(low), int(high)),
            fin_level=int(mesh["fin_level"]),
            feature_level=int(mesh["feature_level"]),
            wake_level=int(mesh["wake_level"]),
            level=int(mesh["level"]),
            ratio=float(mesh["ratio"]),
        ),
        solver=SolverSettings(**{k: solver[k] for k in SolverSettings.__dataclass_fields__}),
        grid_study=None
        if study is None
        else GridStudy(
            alpha_deg=float(study["alpha_deg"]),
            mach=float(study["mach"]),
            levels=tuple(int(v) for v in study["levels"]),  # type: ignore[arg-type]
        ),
    )
