"""The run matrix's cases and each case's dictionaries, from the settings.

Every (α, Mach) of ``cfd.alpha_deg`` × ``cfd.mach``, and each of ``cfd.points`` (single cases,
such as accepted suggestions of :mod:`tvcaero.design`), is one case at the ``freestream`` block's
pressure and temperature. Its freestream (the velocity vector at α, p, T, ρ = p/(R T), the
viscosity by Sutherland's law, k and ω of the stated intensity and viscosity ratio) fills the
case template (:mod:`.foam`); the function objects are written from ``reference`` and the
frame, so that the CFD's coefficients and the reduction's are the same numbers:

- ``CofR`` = ``reference.moment_center``, ``lRef`` = ``reference.length``, ``Aref`` =
  ``reference.area`` (halved for a half model, ``exports.half_domain``: the half model's
  coefficients are then the full rocket's, and the reduction doubles the half model's loads);
- ``dragDir`` along the flow at α and ``liftDir`` normal to it toward the lift at α = 0
  (positive α tilts the flow toward ``exports.frame.lift_at_zero_alpha``: the flow direction
  is f·cos α + l·sin α), so that the function object's ``Cd`` and ``Cl`` are the project's
  C_D and C_L; OpenFOAM takes ``CmPitch`` about liftDir × dragDir = l × f (it derives that
  axis whatever the dictionary says, and writes it in the file's header, which the reader
  follows), the opposite of the project's pitch axis f × l: the project's C_M = −CmPitch;
- ``pRef`` = the freestream pressure: the half model's open cut would otherwise carry the
  absolute pressure's side force (it cancels in lift, drag and pitching moment either way).

One forceCoeffs function object, :data:`TOTAL`, integrates every rocket patch (the one the
pipeline reads); one per patch (:data:`COMPONENTS`) gives the split between nose and body,
fins and base.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tvcaero.aero.shape import Rocket
from tvcaero.cases.manifest import Case, case_id
from tvcaero.cfd.foam import fill, number, template_files, vector
from tvcaero.cfd.surface import PATCHES
from tvcaero.settings.cfd import TOTAL, CfdSettings
from tvcaero.settings.config import Frame, Reference, Settings
from tvcaero.settings.config import Freestream as Gas

#: One function object per surface patch.
COMPONENTS = tuple(f"coeffs_{patch}" for patch in PATCHES)
FUNCTIONS = (TOTAL, *COMPONENTS)
#: The file forceCoeffs writes in ``postProcessing/<name>/<startTime>/`` (OpenFOAM v1912 on).
COEFFICIENT_FILE = "coefficient.dat"
#: The case's record of its run, beside its dictionaries (:mod:`.run`).
SOLVER_RECORD = "solver.json"
#: Sutherland's law for air, μ = A_s T^1.5/(T + T_s) (White, *Viscous Fluid Flow*, Table 1-2);
#: the template's thermophysicalProperties uses the same constants.
SUTHERLAND = (1.458e-6, 110.4)
#: The universal gas constant [J/(kmol K)] (CODATA 2018), for OpenFOAM's molWeight.
UNIVERSAL_GAS_CONSTANT = 8314.462618


@dataclass(frozen=True)
class Setup:
    """What setting up and running the CFD reads of the settings (and nothing else, so that a
    change elsewhere, a fit setting say, reruns no CFD): the matrix and its numerics, the
    rocket, the frame, the default freestream, the reference values, whether the model is a
    half model, the nose tip and the manifest's path."""

    cfd: CfdSettings
    rocket: Rocket
    frame: Frame
    gas: Gas
    reference: Reference
    half_domain: bool
    nose_tip: tuple[float, float, float]
    manifest: str

    @classmethod
    def of(cls, settings: Settings) -> Setup:
        assert settings.cfd is not None and settings.rocket is not None  # cfd_of checks
        return cls(
            cfd=settings.cfd,
            rocket=settings.rocket,
            frame=settings.frame,
            gas=settings.freestream,
            reference=settings.reference,
            half_domain=settings.half_domain,
            nose_tip=settings.geometry.nose_tip,
            manifest=settings.manifest,
        )


@dataclass(frozen=True)
class PlannedCase:
    """One case of the matrix: its name, state, folder (from the working directory) and the
    grid level of its mesh."""

    id: str
    alpha_deg: float
    mach: float
    pressure: float
    temperature: float
    folder: str
    level: int

    def force_files(self) -> list[str]:
        """The function objects' files the solve writes, relative to the case folder."""
        return [f"postProcessing/{name}/0/{COEFFICIENT_FILE}" for name in FUNCTIONS]


def case_name(alpha_deg: float, mach: float) -> str:
    return f"alpha{alpha_deg:g}_mach{mach:g}"


def cases_folder(setup: Setup) -> Path:
    """Where the case folders go: ``cfd.cases`` beside the manifest."""
    return Path(setup.manifest).parent / setup.cfd.cases


def planned_case(alpha_deg: float, mach: float, setup: Setup, folder: Path) -> PlannedCase:
    """The case at (`alpha_deg`, `mach`) on the matrix's mesh and freestream, in
    ``folder/<case>``."""
    return PlannedCase(
        id=case_name(alpha_deg, mach),
        alpha_deg=alpha_deg,
        mach=mach,
        pressure=setup.gas.pressure,
        temperature=setup.gas.temperature,
        folder=(folder / case_name(alpha_deg, mach)).as_posix(),
        level=setup.cfd.mesh.level,
    )


def plan(setup: Setup) -> list[PlannedCase]:
    """The matrix's cases: the product ``cfd.alpha_deg`` × ``cfd.mach``, α fastest, in the
    order of the config's lists, then the single ``cfd.points`` in their order."""
    folder = cases_folder(setup)
    states = [(alpha, mach) for mach in setup.cfd.mach for alpha in setup.cfd.alpha_deg]
    return [planned_case(a, m, setup, folder) for a, m in (*states, *setup.cfd.points)]


def grid_cases(setup: Setup) -> list[PlannedCase]:
    """The grid study's case on each of its levels (coarse, medium, fine), in
    ``<cfd.cases>-grid/level<L>/``; none without ``cfd.grid_study``."""
    study = setup.cfd.grid_study
    if study is None:
        return []
    folder = cases_folder(setup).with_name(f"{setup.cfd.cases}-grid")
    name = case_name(study.alpha_deg, study.mach)
    return [
        PlannedCase(
            id=name,
            alpha_deg=study.alpha_deg,
            mach=study.mach,
            pressure=setup.gas.pressure,
            temperature=setup.gas.temperature,
            folder=(folder / f"level{level}" / name).as_posix(),
            level=level,
        )
        for level in study.levels
    ]


@dataclass(frozen=True)
class Freestream:
    """A case's freestream in SI: velocity vector, speed, density, viscosity, k, ω."""

    velocity: np.ndarray
    speed: float
    density: float
    viscosity: float
    k: float
    omega: float


def freestream(case: PlannedCase, setup: Setup) -> Freestream:
    """V = M √(γ R T) along f cos α + l sin α; ρ = p/(R T); μ by Sutherland; k = 1.5 (I V)²
    and ω = ρ k/(μ·ratio) (so that μ_t = ρk/ω is `ratio` times μ; Spalart & Rumsey, AIAA J 45,
    2007, recommend freestream ratios of order 1 or below)."""
    gas = setup.gas
    speed = case.mach * math.sqrt(gas.gamma * gas.gas_constant * case.temperature)
    alpha = math.radians(case.alpha_deg)
    frame = setup.frame
    direction = np.asarray(frame.freestream) * math.cos(alpha) + np.asarray(frame.lift) * math.sin(
        alpha
    )
    density = case.pressure / (gas.gas_constant * case.temperature)
    a_s, t_s = SUTHERLAND
    viscosity = a_s * case.temperature**1.5 / (case.temperature + t_s)
    solver = setup.cfd.solver
    k = 1.5 * (solver.intensity * speed) ** 2
    omega = density * k / (viscosity * solver.viscosity_ratio)
    return Freestream(speed * direction, speed, density, viscosity, k, omega)


def function_objects(case: PlannedCase, setup: Setup) -> str:
    """The controlDict's forceCoeffs entries (module docstring)."""
    flow = freestream(case, setup)
    alpha = math.radians(case.alpha_deg)
    f, lift = np.asarray(setup.frame.freestream), np.asarray(setup.frame.lift)
    drag_dir = f * math.cos(alpha) + lift * math.sin(alpha)
    lift_dir = -f * math.sin(alpha) + lift * math.cos(alpha)
    area = setup.reference.area * (0.5 if setup.half_domain else 1.0)
    entries = []
    for name in FUNCTIONS:
        patches = "(rocket)" if name == TOTAL else f"(rocket_{name.removeprefix('coeffs_')})"
        entries.append(
            f"""    {name}
    {{
        type            forceCoeffs;
        libs            ("libforces.so");
        writeControl    timeStep;
        writeInterval   1;
        log             false;
        patches         {patches};
        rho             rho;
        rhoInf          {number(flow.density)};
        magUInf         {number(flow.speed)};
        lRef            {number(setup.reference.length)};
        Aref            {number(area)};
        pRef            {number(case.pressure)};
        CofR            {vector(setup.reference.moment_center)};
        liftDir         {vector(lift_dir)};
        dragDir         {vector(drag_dir)};
        pitchAxis       {vector(np.cross(lift, f))};
    }}"""
        )
    return "\n".join(entries)


def placeholders(case: PlannedCase, setup: Setup) -> dict[str, str]:
    """The values of the template's placeholders for `case`."""
    flow = freestream(case, setup)
    gas = setup.gas
    solver = setup.cfd.solver
    return {
        "velocity": vector(flow.velocity),
        "pressure": number(case.pressure),
        "temperature": number(case.temperature),
        "k": number(flow.k),
        "omega": number(flow.omega),
        "mol_weight": number(UNIVERSAL_GAS_CONSTANT / gas.gas_constant),
        "cp": number(gas.gamma * gas.gas_constant / (gas.gamma - 1.0)),
        "simulation_type": "RAS" if solver.turbulence == "kOmegaSST" else "laminar",
        "iterations": str(solver.iterations),
        "residual": number(solver.residual),
        "threads": str(solver.threads),
        "min_temperature": number(0.4 * case.temperature),
        "max_temperature": number(2.5 * case.temperature),
        "functions": function_objects(case, setup),
    }


def case_files(case: PlannedCase, setup: Setup) -> dict[str, str]:
    """Every dictionary of the case, {path in the case folder: text}, sorted by path."""
    values = placeholders(case, setup)
    files = template_files(setup.cfd.template)
    return {path: fill(text, values, where) for path, (text, where) in sorted(files.items())}


def digest(files: dict[str, str]) -> str:
    """SHA-256 of the case's dictionaries (paths and texts): what a solve's result depends on
    besides the mesh, the solve rule's rerun trigger."""
    sha = hashlib.sha256()
    for path, text in sorted(files.items()):
        sha.update(path.encode() + b"\0" + text.encode() + b"\0")
    return sha.hexdigest()


def case_digest(case: PlannedCase, setup: Setup) -> str:
    """The digest of `case`'s dictionaries (the solve job's param)."""
    return digest(case_files(case, setup))


def exports(case: PlannedCase, setup: Setup) -> list[Path]:
    """What the reduction reads of the solved case: its ``system/`` dictionaries and the
    function objects' files (:func:`tvcaero.cases.readers.openfoam_case.case_files` of the
    folder)."""
    names = [p for p in case_files(case, setup) if p.startswith("system/")]
    return sorted(Path(case.folder) / p for p in (*names, *case.force_files()))


def manifest_text(setup: Setup) -> str:
    """The manifest of the matrix (``exports.manifest``): one row per case folder, the
    freestream left to the config."""
    rows = [
        f"{Path(c.folder).relative_to(Path(setup.manifest).parent).as_posix()},{c.alpha_deg:g},{c.mach:g}"
        for c in plan(setup)
    ]
    return "file,alpha_deg,mach\n" + "\n".join(rows) + "\n"


def manifest_cases(setup: Setup) -> list[Case]:
    """The manifest's cases as :func:`tvcaero.cases.manifest.read_manifest` reads them once the
    cases are solved, from the plan (before they are: their exports are the solve jobs' outputs)."""
    cases = []
    for line, case in enumerate(plan(setup), start=2):
        file = Path(case.folder).relative_to(Path(setup.manifest).parent).as_posix()
        cases.append(
            Case(
                id=case_id(file),
                file=file,
                path=Path(case.folder),
                alpha_deg=case.alpha_deg,
                mach=case.mach,
                pressure=None,
                temperature=None,
                line=line,
                exports=tuple(exports(case, setup)),
            )
        )
    return cases
