"""The mesh of the run matrix: a background box (blockMesh) cut and refined around the
rocket's surface (snappyHexMesh, castellation and snapping with explicit feature edges, no
layers), checked by checkMesh.

The box spans ``cfd.mesh.upstream`` body lengths ahead of the nose tip, ``downstream`` behind
the base and ``radial`` from the axis, in the export's frame (f = the flow at α = 0, l = the
lift at α = 0, and l × f across). A half model (``exports.half_domain``) keeps the side
l × f ≥ 0 and makes the plane through the axis a ``symmetry`` patch; every other face of the
box is the ``freestream`` patch. Cells are cubes of ``cfd.mesh.cell(level)`` in the box,
refined to the surface levels at the rocket (its fins and feature edges at their own level)
and to ``wake_level`` in a box from half a body length ahead of the nose to one body length
behind the base, 1.5 diameters around the axis plus the fins.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from tvcaero.cfd.case import Setup
from tvcaero.cfd.foam import vector
from tvcaero.errors import TvcaeroError

#: The surface file, in the mesh case's constant/triSurface/.
SURFACE = "rocket.stl"


def _header(name: str, location: str = "system") -> str:
    return (
        "FoamFile\n{\n    version     2.0;\n    format      ascii;\n    class       dictionary;\n"
        f'    location    "{location}";\n    object      {name};\n}}\n'
        "// written by tvcaero from the config (tvcaero.cfd.mesh)\n\n"
    )


def _axes(setup: Setup) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The nose tip and the frame's unit vectors f (aft), a (across, l × f) and l (lift)."""
    f = np.asarray(setup.frame.freestream, float)
    lift = np.asarray(setup.frame.lift, float)
    return np.asarray(setup.nose_tip, float), f, np.cross(lift, f), lift


def to_case(setup: Setup, points: np.ndarray) -> np.ndarray:
    """Points of the shape's coordinates (x aft from the nose tip, y across, z toward the lift)
    in the export's coordinates."""
    tip, f, across, lift = _axes(setup)
    points = np.asarray(points, float)
    return tip + points[..., :1] * f + points[..., 1:2] * across + points[..., 2:3] * lift


@dataclass(frozen=True)
class Box:
    """The background box in the shape's coordinates [m] and its cells along x, y, z."""

    low: np.ndarray
    high: np.ndarray
    cells: tuple[int, int, int]


def box(setup: Setup, level: int) -> Box:
    mesh, length = setup.cfd.mesh, setup.rocket.body.length
    radial = mesh.radial * length
    low = np.array([-mesh.upstream * length, 0.0 if setup.half_domain else -radial, -radial])
    high = np.array([(1.0 + mesh.downstream) * length, radial, radial])
    cell = mesh.cell(level)
    cells = tuple(
        max(1, math.ceil((h - lo) / cell - 1e-9)) for lo, h in zip(low, high, strict=True)
    )
    return Box(low, high, cells)  # type: ignore[arg-type]


def block_mesh_dict(setup: Setup, level: int) -> str:
    b = box(setup, level)
    corners = np.array(
        [
            [b.low[0] if i in (0, 3) else b.high[0], b.low[1] if i in (0, 1) else b.high[1], z]
            for z in (b.low[2], b.high[2])
            for i in range(4)
        ]
    )
    points = "\n".join(f"    {vector(p)}" for p in to_case(setup, corners))
    sides = ["(0 4 7 3)", "(2 6 5 1)", "(0 3 2 1)", "(4 5 6 7)", "(3 7 6 2)"]
    symmetry = "(1 5 4 0)"
    if setup.half_domain:
        boundary = (
            "    freestream\n    {\n        type patch;\n        faces\n        (\n"
            + "".join(f"            {s}\n" for s in sides)
            + "        );\n    }\n    symmetry\n    {\n        type symmetry;\n        faces\n"
            f"        (\n            {symmetry}\n        );\n    }}\n"
        )
    else:
        boundary = (
            "    freestream\n    {\n        type patch;\n        faces\n        (\n"
            + "".join(f"            {s}\n" for s in [*sides, symmetry])
            + "        );\n    }\n"
        )
    nx, ny, nz = b.cells
    return (
        _header("blockMeshDict")
        + "scale 1;\n\nvertices\n(\n"
        + points
        + "\n);\n\n"
        + f"blocks\n(\n    hex (0 1 2 3 4 5 6 7) ({nx} {ny} {nz}) simpleGrading (1 1 1)\n);\n\n"
        + "edges\n(\n);\n\nboundary\n(\n"
        + boundary
        + ");\n"
    )


def surface_feature_dict() -> str:
    return _header("surfaceFeatureExtractDict") + (
        f"{SURFACE}\n{{\n    extractionMethod    extractFromSurface;\n"
        "    extractFromSurfaceCoeffs\n    {\n        includedAngle   150;\n    }\n"
        "    subsetFeatures\n    {\n        nonManifoldEdges yes;\n"
        "        openEdges       yes;\n    }\n"
        "    writeObj            no;\n}\n"
    )


def _location_in_mesh(setup: Setup) -> np.ndarray:
    """A point in the fluid, off every cell face: ahead of the nose, off the axis."""
    length = setup.rocket.body.length
    return to_case(
        setup, np.array([-0.5 * length * 1.0137, 0.2 * length * 1.0173, 0.1 * length * 1.0191])
    )


def snappy_dict(setup: Setup) -> str:
    mesh, rocket = setup.cfd.mesh, setup.rocket
    length, reach = rocket.body.length, rocket.body.radius + rocket.fins.span
    corners = np.array(
        [
            [x, y, z]
            for x in (-0.5 * length, 2.0 * length)
            for y in (0.0 if setup.half_domain else -1.5 * reach, 1.5 * reach)
            for z in (-1.5 * reach, 1.5 * reach)
        ]
    )
    wake = to_case(setup, corners)
    low, high = wake.min(axis=0), wake.max(axis=0)
    surface_low, surface_high = mesh.surface_level
    return (
        _header("snappyHexMeshDict")
        + f"""castellatedMesh true;
snap            true;
addLayers       false;

geometry
{{
    {SURFACE}
    {{
        type triSurfaceMesh;
        name rocket;
    }}
    wake
    {{
        type searchableBox;
        min  {vector(low)};
        max  {vector(high)};
    }}
}}

castellatedMeshControls
{{
    maxLocalCells       2000000;
    maxGlobalCells      20000000;
    minRefinementCells  0;
    maxLoadUnbalance    0.10;
    nCellsBetweenLevels 3;
    features
    (
        {{
            file "rocket.eMesh";
            level {mesh.feature_level};
        }}
    );
    refinementSurfaces
    {{
        rocket
        {{
            level ({surface_low} {surface_high});
            regions
            {{
                fins
                {{
                    level ({mesh.fin_level} {mesh.fin_level});
                }}
            }}
            patchInfo
            {{
                type wall;
                inGroups (rocket);
            }}
        }}
    }}
    resolveFeatureAngle 30;
    refinementRegions
    {{
        wake
        {{
            mode inside;
            levels ((1e15 {mesh.wake_level}));
        }}
    }}
    locationInMesh {vector(_location_in_mesh(setup))};
    allowFreeStandingZoneFaces true;
}}

snapControls
{{
    nSmoothPatch            3;
    tolerance               2.0;
    nSolveIter              50;
    nRelaxIter              5;
    nFeatureSnapIter        10;
    implicitFeatureSnap     false;
    explicitFeatureSnap     true;
    multiRegionFeatureSnap  false;
}}

addLayersControls
{{
    relativeSizes       true;
    layers              {{}}
    expansionRatio      1.0;
    finalLayerThickness 0.3;
    minThickness        0.1;
    nGrow               0;
    featureAngle        60;
    nRelaxIter          3;
    nSmoothSurfaceNormals 1;
    nSmoothNormals      3;
    nSmoothThickness    10;
    maxFaceThicknessRatio 0.5;
    maxThicknessToMedialRatio 0.3;
    minMedialAxisAngle  90;
    nBufferCellsNoExtrude 0;
    nLayerIter          50;
}}

meshQualityControls
{{
    maxNonOrtho         65;
    maxBoundarySkewness 4;
    maxInternalSkewness 4;
    maxConcave          80;
    minVol              1e-30;
    minTetQuality       1e-30;
    minArea             -1;
    minTwist            0.02;
    minDeterminant      0.001;
    minFaceWeight       0.05;
    minVolRatio         0.01;
    minTriangleTwist    -1;
    nSmoothScale        4;
    errorReduction      0.75;
    relaxed
    {{
        maxNonOrtho     75;
    }}
}}

mergeTolerance 1e-6;
"""
    )


def control_dict() -> str:
    """The mesh case's controlDict (the mesh tools read only its time setup)."""
    return _header("controlDict") + (
        "application     snappyHexMesh;\nstartFrom       startTime;\nstartTime       0;\n"
        "stopAt          endTime;\nendTime         1;\ndeltaT          1;\n"
        "writeControl    timeStep;\nwriteInterval   1;\nwriteFormat     binary;\n"
        "writePrecision  10;\nwriteCompression off;\ntimeFormat      general;\n"
        "timePrecision   6;\nrunTimeModifiable false;\n"
    )


@dataclass(frozen=True)
class MeshCheck:
    """What checkMesh reported: cells, and the failed checks (empty when the mesh is OK)."""

    cells: int
    failed: tuple[str, ...]


_CELLS = re.compile(r"^\s*cells:\s+(\d+)", re.MULTILINE)
_FAILED = re.compile(r"^\s*\*\*\*(.+)$", re.MULTILINE)


def read_check(log: str, where: str) -> MeshCheck:
    """checkMesh's log: the cell count and every ``***`` line (a failed check); an error if
    the log has neither its verdict ``Mesh OK.`` nor ``Failed N mesh checks.``."""
    cells = _CELLS.search(log)
    if cells is None or ("Mesh OK." not in log and "mesh checks." not in log):
        raise TvcaeroError(
            f"{where}: checkMesh did not finish (no verdict in its log); see the log"
        )
    failed = tuple(m.strip() for m in _FAILED.findall(log)) if "Mesh OK." not in log else ()
    return MeshCheck(int(cells.group(1)), failed)


def mesh_files(setup: Setup, level: int) -> dict[str, str]:
    """The mesh case's dictionaries, {path: text}."""
    return {
        "system/blockMeshDict": block_mesh_dict(setup, level),
        "system/snappyHexMeshDict": snappy_dict(setup),
        "system/surfaceFeatureExtractDict": surface_feature_dict(),
        "system/controlDict": control_dict(),
        # snappyHexMesh and checkMesh need these to exist, not to hold anything
        "system/fvSchemes": _header("fvSchemes")
        + "gradSchemes {}\ndivSchemes {}\nlaplacianSchemes {}\n",
        "system/fvSolution": _header("fvSolution"),
    }
