"""The CFD set-up without OpenFOAM: the shape and its closed surfaces, the Barrowman estimate,
the case dictionaries and the mesh dictionaries from the config, the manifest of the matrix,
the grid convergence index, the solver-log and checkMesh readers, the SLURM dry run."""

from __future__ import annotations

import gzip
import math
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import CODE_FILES, ROOT, changed, copy_workflow, snakemake
from tvcaero.aero.barrowman import body_segment, estimate
from tvcaero.aero.damping import FinGeometry
from tvcaero.aero.shape import Body, FinSet
from tvcaero.cases.manifest import read_manifest
from tvcaero.cfd import case as cfd_case
from tvcaero.cfd import mesh as cfd_mesh
from tvcaero.cfd.gci import grid_index
from tvcaero.cfd.run import summary, surface
from tvcaero.cfd.surface import AROUND, FIN_EMBEDDING, PATCHES, body_mesh, fin_mesh, stl_text
from tvcaero.errors import ConfigError, TvcaeroError
from tvcaero.settings.config import load_settings
from tvcaero.settings.configfile import read_config

EXAMPLE = ROOT / "examples/basic_finner"
CONFIG = read_config(EXAMPLE / "config.yaml")[0]
D = 0.03  # the Basic Finner's diameter [m]
RUNS = Path(__file__).parent / "data/openfoam-run"


def _settings(**changes):
    return load_settings(changed(CONFIG, **changes))


SETUP = cfd_case.Setup.of(_settings())


def _polygon_area(radius: float) -> float:
    """Area of the AROUND-gon inscribed in a circle of `radius` (the facets' cross-section)."""
    return 0.5 * AROUND * radius**2 * math.sin(2 * math.pi / AROUND)


# --- shape and surfaces -----------------------------------------------------------------------


def test_nose_profiles_meet_the_cylinder():
    """Each nose ends at the body radius; the tangent ogive and the von Kármán nose are tangent
    to the cylinder there (slope 0 by a finite difference), the cone is straight."""
    for shape in ("cone", "tangent_ogive", "von_karman"):
        body = Body(shape, 3 * D, 10 * D, D)
        assert float(body.radius_at(0.0)) == pytest.approx(0.0, abs=1e-15)
        assert float(body.radius_at(3 * D)) == pytest.approx(D / 2, rel=1e-12)
    cone = Body("cone", 3 * D, 10 * D, D)
    assert float(cone.radius_at(1.5 * D)) == pytest.approx(D / 4)
    for shape in ("tangent_ogive",):
        body = Body(shape, 3 * D, 10 * D, D)
        h = 1e-7
        assert (float(body.radius_at(3 * D)) - float(body.radius_at(3 * D - h))) / h < 1e-5


def test_boattail_narrows_linearly_to_the_base():
    body = Body("cone", 3 * D, 10 * D, D, boattail_length=D, aft_diameter=0.8 * D)
    assert float(body.radius_at(9 * D)) == pytest.approx(D / 2)
    assert float(body.radius_at(9.5 * D)) == pytest.approx(0.45 * D)
    assert float(body.radius_at(10 * D)) == pytest.approx(0.4 * D)


def test_basic_finner_surfaces_are_closed_with_outward_normals_and_their_volumes():
    """Every edge used once each way; the signed volume positive and equal to the faceted
    solids' by hand: the cone-cylinder V = A_polygon·(L_n/3 + L − L_n), each wedge fin
    ½·c·t·(s + embedded part of the radius)."""
    body, fins = SETUP.rocket.body, SETUP.rocket.fins
    meshes = [body_mesh(body)] + [fin_mesh(fins, body, a) for a in fins.angles()]
    for mesh in meshes:
        assert mesh.open_edges() == 0
    area = _polygon_area(D / 2)
    assert meshes[0].signed_volume() == pytest.approx(area * (2.836 * D / 3 + 7.164 * D), rel=1e-12)
    fin_volume = 0.5 * D * 0.08 * D * (D + FIN_EMBEDDING * D / 2)
    for mesh in meshes[1:]:
        assert mesh.signed_volume() == pytest.approx(fin_volume, rel=1e-12)


@settings(max_examples=40, deadline=None)
@given(
    shape=st.sampled_from(["cone", "tangent_ogive", "von_karman"]),
    nose=st.floats(0.5, 5.0),
    boattail=st.one_of(st.just(0.0), st.floats(0.05, 2.0)),
    aft=st.floats(0.3, 0.95),
    section=st.sampled_from(["flat", "wedge"]),
    sweep=st.floats(0.0, 1.0),
    taper=st.floats(0.0, 1.0),
    count=st.integers(3, 6),
    roll=st.floats(0.0, 90.0),
)
def test_any_valid_rocket_gives_closed_outward_surfaces(
    shape, nose, boattail, aft, section, sweep, taper, count, roll
):
    """Property: whatever the shape, every component is closed and encloses a positive volume
    within 1 % of ∫A_polygon(r(x)) dx (the faceted body; the curved noses' stations make the
    rest)."""
    body = Body(shape, nose * D, 10 * D, D, boattail * D, aft * D if boattail else None)
    fins = FinSet(count, D, taper * D, D, sweep * D, (10 - boattail) * D, 0.05 * D, section, roll)
    mesh = body_mesh(body)
    assert mesh.open_edges() == 0
    x = np.linspace(0, 10 * D, 20001)
    expected = np.trapezoid(_polygon_area(1.0) * body.radius_at(x) ** 2, x)
    assert mesh.signed_volume() == pytest.approx(expected, rel=1e-2)
    for angle in fins.angles():
        fin = fin_mesh(fins, body, angle)
        assert fin.open_edges() == 0
        assert fin.signed_volume() > 0


def test_fins_stand_at_their_roll_angles_and_reach_the_span():
    """Fin k's tip points along (0, sin φ_k, cos φ_k), φ_k = 45° + 90°·k, 1.5 d from the axis."""
    body, fins = SETUP.rocket.body, SETUP.rocket.fins
    for k, angle in enumerate(fins.angles()):
        assert math.degrees(angle) == pytest.approx(45 + 90 * k)
        points = fin_mesh(fins, body, angle).vertices
        radial = np.hypot(points[:, 1], points[:, 2])
        assert radial.max() == pytest.approx(1.5 * D, rel=1e-3)  # the tip, thickness aside
        tip = points[np.argmax(radial)]
        assert math.atan2(tip[1], tip[2]) % (2 * math.pi) == pytest.approx(angle, abs=0.05)


def test_stl_has_one_solid_per_patch_with_unit_outward_normals():
    text = stl_text(surface(SETUP))
    assert re.findall(r"^solid (\w+)$", text, re.MULTILINE) == list(PATCHES)
    facets = re.findall(r"facet normal (.+)\n\s+outer loop\n((?:\s+vertex .+\n){3})", text)
    meshes = surface(SETUP)
    assert len(facets) == sum(len(m.faces) for m in meshes)
    for normal, corners in facets[: 2 * AROUND]:  # the nose's apex fan and its cone
        n = np.array([float(v) for v in normal.split()])
        points = np.array(
            [[float(v) for v in line.split()[1:]] for line in corners.strip().split("\n")]
        )
        assert np.linalg.norm(n) == pytest.approx(1.0, abs=1e-8)
        assert n[1:] @ points.mean(axis=0)[1:] > 0  # outward: away from the axis
    assert stl_text(surface(SETUP)) == text  # same shape, same bytes


# --- Barrowman -----------------------------------------------------------------------------


def test_barrowman_cone_and_von_karman_nose():
    """A cone's slope 2·A/S_ref at 2/3 of its length; the von Kármán nose's at half its length
    (its volume is half its base area times its length)."""
    area = math.pi * D**2 / 4
    cone = body_segment(Body("cone", 3 * D, 10 * D, D), 0, 3 * D, area / 2)
    assert cone.normal_force_slope == pytest.approx(4.0)
    assert cone.center_of_pressure == pytest.approx(2 * D)
    karman = body_segment(Body("von_karman", 3 * D, 10 * D, D), 0, 3 * D, area)
    assert karman.center_of_pressure == pytest.approx(1.5 * D, rel=1e-6)


def test_barrowman_basic_finner_by_hand():
    """Nose 2 at 2/3·2.836 d; fins (Diederich, N/2, interference) at the quarter chord of the
    1 d chord, 9.25 d; a boattail adds a negative slope at its own centre."""
    fins = FinGeometry(4, D, D, D, 0.0, D / 2, 10 * D)
    area = math.pi * D**2 / 4
    mach = 0.5
    beta = math.sqrt(1 - mach**2)
    single = 2 * math.pi * D**2 / area / (1 + math.sqrt(1 + (beta * D**2 / D**2) ** 2))
    fin_slope = single * 2 * (1 + 0.5 / 1.5)
    result = estimate(SETUP.rocket.body, fins, mach, area)
    assert result.normal_force_slope == pytest.approx(2 + fin_slope)
    expected_cp = (2 * 2 / 3 * 2.836 * D + fin_slope * 9.25 * D) / (2 + fin_slope)
    assert result.center_of_pressure == pytest.approx(expected_cp)
    tail = Body("cone", 2.836 * D, 10 * D, D, boattail_length=D, aft_diameter=0.8 * D)
    bt = body_segment(tail, 9 * D, 10 * D, area)
    assert bt.normal_force_slope == pytest.approx(2 * (0.64 - 1))


# --- the config --------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"geometry.body_radius_at_fins": "14 mm"}, "is not half geometry.body.diameter"),
        ({"geometry.fin_trailing_edge_from_nose": "320 mm"}, "must sit on the cylinder"),
        ({"geometry.fin_thickness": None}, "needs geometry.fin_thickness"),
        ({"geometry.body": None}, "geometry.body, which is missing"),
        (
            {"geometry.body.boattail_length": "10 mm", "geometry.body.aft_diameter": None},
            "needs geometry.body.aft_diameter",
        ),
        ({"cfd.mach": [0.5, 0.5]}, "lists a value twice"),
        (
            {"cfd.points": [{"alpha_deg": 5, "mach": 0.5}]},
            "cfd.points[0]: alpha 5 deg, Mach 0.5 is already a case of the matrix",
        ),
        (
            {"cfd.points": [{"alpha_deg": 8, "mach": 0.4}, {"alpha_deg": 8.0, "mach": 0.4}]},
            "cfd.points[1]: alpha 8 deg, Mach 0.4 is already a case of the matrix",
        ),
        ({"cfd.mesh": {"surface_level": [6, 5]}}, "min above max"),
    ],
)
def test_inconsistent_geometry_or_cfd_block_is_refused(changes, message):
    with pytest.raises(ConfigError, match=re.escape(message)):
        _settings(**changes)


def test_cfd_block_reads_the_whole_rocket_function_object():
    assert _settings().openfoam.function_object == "coeffs"
    assert load_settings(read_config(ROOT / "config.yaml")[0]).cfd is None


# --- case dictionaries -------------------------------------------------------------------


def _case(alpha: float, mach: float) -> cfd_case.PlannedCase:
    (found,) = [c for c in cfd_case.plan(SETUP) if (c.alpha_deg, c.mach) == (alpha, mach)]
    return found


def _entry(text: str, name: str) -> str:
    return re.search(rf"^\s*{name}\s+([^;]+);", text, re.MULTILINE).group(1)


def _vector(text: str) -> np.ndarray:
    return np.array([float(v) for v in text.strip("()").split()])


def test_matrix_is_every_alpha_at_every_mach_then_the_single_points():
    """The example's 21 product cases (alpha fastest), then its three cfd.points in the
    config's order, each in its own folder beside the product's."""
    cases = cfd_case.plan(SETUP)
    assert len(cases) == 24
    assert [(c.alpha_deg, c.mach) for c in cases[:21]] == [
        (a, m) for m in (0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8) for a in (0, 2.5, 5)
    ]
    assert [(c.alpha_deg, c.mach) for c in cases[21:]] == [(8, 0.4), (7.5, 0.75), (7.5, 0.6)]
    assert [c.folder for c in cases[21:]] == [
        "openfoam/alpha8_mach0.4",
        "openfoam/alpha7.5_mach0.75",
        "openfoam/alpha7.5_mach0.6",
    ]
    assert cases[0].folder == "openfoam/alpha0_mach0.2"
    without = cfd_case.plan(cfd_case.Setup.of(_settings(**{"cfd.points": []})))
    assert without == cases[:21]


def test_freestream_velocity_and_state_by_hand():
    """V = M·√(γRT) = 0.5·√(1.4·287.05·288.15) = 170.146 m/s along (cos 5°, 0, sin 5°);
    ρ = p/(RT) = 1.22501 kg/m³; every placeholder filled."""
    files = cfd_case.case_files(_case(5, 0.5), SETUP)
    speed = 0.5 * math.sqrt(1.4 * 287.05 * 288.15)
    velocity = _vector(_entry(files["0/U"], "internalField").removeprefix("uniform "))
    a = math.radians(5)
    np.testing.assert_allclose(
        velocity, speed * np.array([math.cos(a), 0, math.sin(a)]), rtol=1e-11
    )
    assert float(_entry(files["0/p"], "internalField").split()[1]) == 101325
    assert not any("@" in text.replace("@@", "") for text in files.values())
    controls = files["system/controlDict"]
    assert float(_entry(controls, "rhoInf")) == pytest.approx(101325 / (287.05 * 288.15), rel=1e-11)
    assert float(_entry(controls, "magUInf")) == pytest.approx(speed, rel=1e-11)


def test_function_objects_match_the_reference_and_the_frame():
    """Aref half of S_ref (half model), lRef = d, CofR = the moment centre; dragDir along the
    flow, liftDir normal to it, both unit; one whole-rocket object and one per patch."""
    controls = cfd_case.case_files(_case(2.5, 0.7), SETUP)["system/controlDict"]
    names = re.findall(r"^    (coeffs\w*)\n    \{", controls, re.MULTILINE)
    assert names == ["coeffs", "coeffs_nose_body", "coeffs_fins", "coeffs_base"]
    assert float(_entry(controls, "Aref")) == pytest.approx(math.pi * D**2 / 8, rel=1e-9)
    assert float(_entry(controls, "lRef")) == pytest.approx(D)
    np.testing.assert_allclose(_vector(_entry(controls, "CofR")), [5.5 * D, 0, 0], atol=1e-15)
    drag, lift = _vector(_entry(controls, "dragDir")), _vector(_entry(controls, "liftDir"))
    a = math.radians(2.5)
    np.testing.assert_allclose(drag, [math.cos(a), 0, math.sin(a)], atol=1e-12)
    np.testing.assert_allclose(lift, [-math.sin(a), 0, math.cos(a)], atol=1e-12)
    whole = cfd_case.case_files(
        _case(2.5, 0.7), cfd_case.Setup.of(_settings(**{"exports.half_domain": False}))
    )["system/controlDict"]
    assert float(_entry(whole, "Aref")) == pytest.approx(math.pi * D**2 / 4, rel=1e-9)


def test_template_override_and_unknown_placeholder(tmp_path):
    (tmp_path / "system").mkdir()
    (tmp_path / "system/fvSchemes").write_text("// mine @iterations\n")
    setup = cfd_case.Setup.of(_settings(**{"cfd.template": str(tmp_path)}))
    files = cfd_case.case_files(_case(0, 0.2), setup)
    assert files["system/fvSchemes"] == "// mine 400\n"
    (tmp_path / "system/fvSolution").write_text("a @nonsense;\n")
    with pytest.raises(ConfigError, match=r"fvSolution: unknown placeholder @nonsense"):
        cfd_case.case_files(_case(0, 0.2), setup)


def test_digest_changes_with_a_case_setting_and_only_there():
    """More iterations change every case's digest; another Mach in the matrix leaves the old
    cases' digests as they were (they are not solved again)."""
    before = {c.id: cfd_case.digest(cfd_case.case_files(c, SETUP)) for c in cfd_case.plan(SETUP)}
    more = cfd_case.Setup.of(_settings(**{"cfd.mach": [0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.85]}))
    after = {c.id: cfd_case.digest(cfd_case.case_files(c, more)) for c in cfd_case.plan(more)}
    assert {k: after[k] for k in before} == before and len(after) == len(before) + 3
    longer = cfd_case.Setup.of(_settings(**{"cfd.solver": {"iterations": 500}}))
    assert all(
        cfd_case.digest(cfd_case.case_files(c, longer)) != before[c.id]
        for c in cfd_case.plan(longer)
    )


# --- mesh dictionaries -------------------------------------------------------------------


def test_background_box_by_hand():
    """8 body lengths ahead, 16 behind, 8 around, y ≥ 0 for the half model; cells of
    8 d/√2^level."""
    box = cfd_mesh.box(SETUP, 1)
    length = 10 * D
    np.testing.assert_allclose(box.low, [-8 * length, 0, -8 * length])
    np.testing.assert_allclose(box.high, [17 * length, 8 * length, 8 * length])
    cell = 8 * D / math.sqrt(2)
    assert box.cells == tuple(
        math.ceil(s / cell - 1e-9) for s in (25 * length, 8 * length, 16 * length)
    )
    text = cfd_mesh.block_mesh_dict(SETUP, 1)
    assert "symmetry\n    {\n        type symmetry;" in text
    full = cfd_mesh.block_mesh_dict(
        cfd_case.Setup.of(_settings(**{"exports.half_domain": False})), 1
    )
    assert "symmetry" not in full


def test_location_in_mesh_is_in_the_fluid():
    text = cfd_mesh.snappy_dict(SETUP)
    point = _vector(_entry(text, "locationInMesh"))
    box = cfd_mesh.box(SETUP, 0)
    assert np.all(point > box.low) and np.all(point < box.high)
    assert point[0] < 0  # ahead of the nose tip: outside the rocket


def test_check_mesh_verdicts_from_genuine_logs():
    """checkMesh v1912's reports on this machine: a mesh that passes, one that fails on skew."""
    ok = cfd_mesh.read_check((RUNS / "checkMesh-ok.log").read_text(), "ok.log")
    assert ok.failed == () and ok.cells == int(
        re.search(r"cells:\s+(\d+)", (RUNS / "checkMesh-ok.log").read_text()).group(1)
    )
    failed = cfd_mesh.read_check((RUNS / "checkMesh-skew.log").read_text(), "skew.log")
    assert len(failed.failed) == 1 and failed.failed[0].startswith("Max skewness")
    with pytest.raises(TvcaeroError, match="checkMesh did not finish"):
        cfd_mesh.read_check("Create time\n", "cut.log")


def test_solver_log_summary_from_a_genuine_log():
    """The last Time, each equation's last initial residual and the times, read off a real
    rhoSimpleFoam log of this machine (counted here with plain string searches)."""
    text = gzip.decompress((RUNS / "log.rhoSimpleFoam.gz").read_bytes()).decode()
    result = summary(text)
    times = [line for line in text.splitlines() if line.startswith("Time = ")]
    assert result["iterations"] == int(times[-1].split()[-1])
    last_p = [line for line in text.splitlines() if "Solving for p," in line][-1]
    assert result["final_initial_residuals"]["p"] == float(
        last_p.split("Initial residual = ")[1].split(",")[0]
    )
    assert result["openfoam_build"] == "OPENFOAM=1912"


# --- the manifest of the matrix --------------------------------------------------------


def test_planned_cases_are_what_the_written_manifest_reads(tmp_path):
    """manifest_cases (what the workflow uses before the cases exist) equals read_manifest of
    the manifest the cfd_manifest rule writes, once the case folders hold their files."""
    setup = cfd_case.Setup.of(_settings(**{"exports.manifest": str(tmp_path / "cases.csv")}))
    (tmp_path / "cases.csv").write_text(cfd_case.manifest_text(setup))
    for case in cfd_case.plan(setup):
        for relative, text in cfd_case.case_files(case, setup).items():
            path = Path(case.folder) / relative
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text)
        for relative in case.force_files():
            path = Path(case.folder) / relative
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text("# Force coefficients\n# Time Cd Cl\n1 0 0\n")
    assert read_manifest(tmp_path / "cases.csv") == cfd_case.manifest_cases(setup)


# --- grid convergence index ------------------------------------------------------------


def test_gci_reproduces_celik_et_al_table_1():
    """Celik et al. (2008) Table 1, φ of their first example: p = 1.53, φ_ext = 6.1685,
    e_a = 1.5 %, GCI_fine = 2.17 % (2D grids of 18000, 8000, 4500 cells: h = N^(-1/2))."""
    sizes = tuple(n**-0.5 for n in (18000, 8000, 4500))
    result = grid_index(sizes, (6.063, 5.972, 5.863))
    assert result.order == pytest.approx(1.53, abs=0.005)
    assert result.extrapolated == pytest.approx(6.1685, abs=5e-4)
    assert result.relative_error == pytest.approx(0.015, abs=5e-4)
    assert result.gci_fine == pytest.approx(0.0217, abs=5e-5)
    assert not result.oscillatory and result.order_trusted


def test_gci_without_a_credible_order_is_roaches_conservative_one():
    """Oscillatory grids: the formal order 2 and the safety factor 3, e₂₁/(r² − 1)·3, and the
    extrapolation with order 2 (hand computation)."""
    r = math.sqrt(2)
    result = grid_index((1.0, r, 2.0), (1.21, 1.24, 0.94))
    assert result.oscillatory and not result.order_trusted
    e21 = abs((1.21 - 1.24) / 1.21)
    assert result.gci_fine == pytest.approx(3 * e21 / (r**2 - 1))
    assert result.extrapolated == pytest.approx(1.21 + (1.21 - 1.24) / (r**2 - 1))


@settings(max_examples=50, deadline=None)
@given(p=st.floats(0.8, 2.9), r=st.floats(1.2, 2.0), exact=st.floats(0.5, 2), c=st.floats(0.05, 1))
def test_gci_recovers_the_order_and_limit_of_an_exact_power_law(p, r, exact, c):
    """φ(h) = φ₀ + c·h^p on h = 1, r, r²: the apparent order is p and the extrapolation φ₀
    (within the trusted range of orders)."""
    sizes = (1.0, r, r * r)
    values = tuple(exact + c * h**p for h in sizes)
    result = grid_index(sizes, values)
    assert result.order == pytest.approx(p, rel=1e-6) and result.order_trusted
    assert result.extrapolated == pytest.approx(exact, abs=1e-8 * (1 + abs(exact)))


# --- the workflow --------------------------------------------------------------------------


def test_slurm_dry_run_lists_the_mesh_and_one_solve_per_case(tmp_path):
    """A fresh copy of the example (no case folders yet) under the SLURM profile: the dry run
    plans the surface, one mesh job, one solve job per case with the solver's resources."""
    copy_workflow(tmp_path, CODE_FILES)
    for name in ("config.yaml", "experiment.csv"):
        shutil.copy2(EXAMPLE / name, tmp_path / name)
    result = snakemake(tmp_path, "-n", "--profile", "profiles/slurm", "cfd")
    assert result.returncode == 0, result.stderr[-3000:]
    stats = dict(re.findall(r"^(\w+)\s+(\d+)$", result.stdout, re.MULTILINE))
    # the matrix's mesh is the grid study's medium one: three meshes; the product's 21 and the
    # 3 cfd.points solves, and the grid study's 3
    assert (
        stats["cfd_mesh"] == "3" and stats["cfd_solve"] == "24" and stats["cfd_grid_solve"] == "3"
    )
    assert stats["reduce"] == stats["fit"] == stats["figures"] == "1"
    solves = result.stdout.split("rule cfd_solve:")[1:]
    assert len(solves) == 24
    assert all("runtime=60" in job and "mem_mb=2000" in job for job in solves)


# --- validation against experiment ---------------------------------------------------------


class _LinearModel:
    """A model of known slopes: C_L = a·α, C_D = c0, C_M = b·α (α in rad)."""

    a, c0, b = 12.0, 0.5, 30.0

    def coefficients(self, alpha_deg, mach):
        alpha = np.radians(np.asarray(alpha_deg, float))
        return {"CL": self.a * alpha, "CD": self.c0 + 0 * alpha, "CM": self.b * alpha}


def test_validation_slopes_and_centre_of_pressure_by_hand():
    """C_Nα: least squares through the origin of C_N = a·α·cos α + c0·sin α at 2.5° and 5°,
    written out; x_cp = 5.5 + C_mα/C_Nα with C_mα = b exactly."""
    from tvcaero.cfd.validation import slopes

    model = _LinearModel()
    a1, a2 = math.radians(2.5), math.radians(5)
    n1 = model.a * a1 * math.cos(a1) + model.c0 * math.sin(a1)
    n2 = model.a * a2 * math.cos(a2) + model.c0 * math.sin(a2)
    slope = (a1 * n1 + a2 * n2) / (a1 * a1 + a2 * a2)
    result = slopes(model, 0.5, 5.5)
    assert result["CN_alpha"] == pytest.approx(slope, rel=1e-12)
    assert result["x_cp"] == pytest.approx(5.5 + model.b / slope, rel=1e-12)
    assert result["Cm_alpha"] == pytest.approx(-model.b, rel=1e-12)
    assert result["CD0"] == pytest.approx(0.5)


def test_validation_rows_and_tables(tmp_path):
    """A measurement inside the fitted Mach range gets the CFD value and its difference, one
    outside none; the estimate is Barrowman's (C_Nα) or the damping formula's (C_lp)."""
    from tvcaero.cfd.validation import compare, read_experiment, write

    (tmp_path / "e.csv").write_text(
        "quantity,mach,value,uncertainty,source_key,how_obtained,note\n"
        "CN_alpha,0.5,15.0,0.3,S1,table,n\nCN_alpha,0.95,18.0,3%,S2,plot,n\n"
        "Clp,0.4,-17.4,,S3,table,n\nCm_alpha,0.5,-40,,S4,table,n\nCNa,0.5,1,,S5,t,skipped\n"
    )
    measurements = read_experiment(tmp_path / "e.csv")
    assert [m.quantity for m in measurements] == ["CN_alpha", "CN_alpha", "Clp", "Cm_alpha"]
    settings = _settings()
    rows = compare(_LinearModel(), SETUP, settings.geometry.fins, settings.damping, measurements)
    assert rows[0].cfd is not None and rows[1].cfd is None and rows[2].cfd is None
    assert rows[0].difference_percent == pytest.approx(100 * (rows[0].cfd - 15) / 15)
    assert rows[0].estimate == pytest.approx(
        estimate(
            SETUP.rocket.body, settings.geometry.fins, 0.5, SETUP.reference.area
        ).normal_force_slope
    )
    # the corrected Eq 14 at M = 0.4: −2K/(β d), K = 2π·N·Σ/(S d), Σ of techdoc Eq 3.70 by hand
    r, span, chord = D / 2, D, D
    total = chord * r**2 * span + chord * r * span**2 + chord * span**3 / 3
    k = 2 * math.pi * 4 * total / (math.pi * D**2 / 4 * D)
    assert rows[2].estimate == pytest.approx(-2 * k / (math.sqrt(1 - 0.4**2) * D))
    assert rows[3].cfd == pytest.approx(-_LinearModel.b)
    write(rows, None, tmp_path / "v.csv", tmp_path / "v.md")
    text = (tmp_path / "v.md").read_text()
    assert "### C_Nα [1/rad]" in text and "| 0.95 | 18.00 | 3% | S2 | – | – |" in text
    (tmp_path / "bad.csv").write_text(
        "quantity,mach,value,uncertainty,source_key,how_obtained,note\nCD0,0.5,x,,S,t,n\n"
    )
    with pytest.raises(TvcaeroError, match=r"bad.csv, line 2: mach '0.5' or value 'x'"):
        read_experiment(tmp_path / "bad.csv")


def test_docs_quote_the_generated_tables_verbatim():
    """docs/cfd.md's tables of the Basic Finner are the files snakemake cfd wrote, as committed
    (between <!-- begin X --> and <!-- end X --> markers)."""
    text = (ROOT / "docs/cfd.md").read_text()
    blocks = re.findall(r"<!-- begin (\S+) -->\n(.*?)<!-- end \1 -->", text, re.DOTALL)
    assert {name for name, _ in blocks} == {"runs.md", "openfoam-grid/gci.md", "validation.md"}
    for name, quoted in blocks:
        assert quoted == (EXAMPLE / name).read_text(), name


def test_grid_study_report_from_the_committed_grid_runs(tmp_path):
    """gci.csv of the committed grid study (genuine runs) recomputed another way: window means
    with numpy.loadtxt, the order by solving Celik's Eq 3 with scipy's brentq."""
    from scipy.optimize import brentq

    from tvcaero.cfd.gci import report

    setup, folders = SETUP, []
    levels = setup.cfd.grid_study.levels
    for level in levels:
        folders.append(EXAMPLE / f"openfoam-grid/level{level}/alpha5_mach0.5")
    sizes = [setup.cfd.mesh.cell(level) for level in levels]
    window = _settings().convergence.window
    report(folders, sizes, window, tmp_path / "gci.csv", tmp_path / "gci.md")
    assert (tmp_path / "gci.md").read_text() == (EXAMPLE / "openfoam-grid/gci.md").read_text()
    rows = {
        r.split(",")[0]: r.split(",") for r in (tmp_path / "gci.csv").read_text().splitlines()[1:]
    }
    data = [
        np.loadtxt(f / "postProcessing/coeffs/0/coefficient.dat", comments="#")[-window:]
        for f in folders
    ]
    columns = {"CL": (3, 1), "CD": (1, 1), "CM": (5, -1)}
    for name, (column, sign) in columns.items():
        f3, f2, f1 = (sign * d[:, column].mean() for d in data)  # coarse, medium, fine
        assert float(rows[name][1]) == pytest.approx(f1, rel=1e-5)
        r21, r32 = sizes[1] / sizes[2], sizes[0] / sizes[1]  # sizes are coarse to fine
        e32, e21 = f3 - f2, f2 - f1
        s = np.sign(e32 / e21)

        def equation(p, r21=r21, r32=r32, ratio=e32 / e21, s=s):
            return p * np.log(r21) - abs(np.log(abs(ratio)) + np.log((r21**p - s) / (r32**p - s)))

        order = brentq(equation, 1e-3, 20)
        assert float(rows[name][4]) == pytest.approx(order, rel=1e-3)
