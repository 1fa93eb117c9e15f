"""Closed triangulated surfaces of the rocket's shape (:mod:`.shape`) and their STL file.

Each component is an indexed mesh (shared vertices, triangles of vertex indices) so that being
closed is a property of the indices: every edge is used once in each direction. The body (its
side, patch ``nose_body``, and its base, patch ``base``) is one closed surface; every fin is a
closed solid of its own (patch ``fins``) whose root reaches into the body, so that
snappyHexMesh, which keeps the cells outside every closed surface, cuts the fin–body junction
itself. Triangles are wound so that their normals point out of the solid (positive signed
volume, tested). The file is ASCII STL, one ``solid`` per patch (snappyHexMesh makes each a
patch ``<surface>_<solid>``), numbers printed with 9 significant digits: the same shape gives
the same bytes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tvcaero.aero.shape import Body, FinSet, Rocket

#: Patches (STL solids) of the rocket surface, in file order.
PATCHES = ("nose_body", "fins", "base")
#: Points around the body's circumference.
AROUND = 96
#: Stations along a curved nose (a cone's side is straight: it needs none between).
NOSE_STATIONS = 48
#: How far a fin's root reaches into the body, as a fraction of the body radius.
FIN_EMBEDDING = 0.25


@dataclass(frozen=True)
class Mesh:
    """An indexed triangle mesh: `vertices` (n, 3) [m], `faces` (m, 3) of vertex indices, and
    `patch` (m,) the index in :data:`PATCHES` of each face."""

    vertices: np.ndarray
    faces: np.ndarray
    patch: np.ndarray

    def triangles(self) -> np.ndarray:
        """(m, 3, 3): the corners of every face."""
        return self.vertices[self.faces]

    def signed_volume(self) -> float:
        """Σ v0·(v1 × v2)/6: the enclosed volume, positive when the normals point out."""
        t = self.triangles()
        return float(np.einsum("ij,ij->i", t[:, 0], np.cross(t[:, 1], t[:, 2])).sum() / 6.0)

    def open_edges(self) -> int:
        """Directed edges without their reverse, or used more than once: 0 for a closed,
        consistently wound surface."""
        edges = np.concatenate(
            [self.faces[:, [0, 1]], self.faces[:, [1, 2]], self.faces[:, [2, 0]]]
        )
        forward = {tuple(e) for e in edges.tolist()}
        repeated = len(edges) - len(forward)
        unmatched = sum((b, a) not in forward for a, b in forward)
        return repeated + unmatched


def _oriented(vertices: np.ndarray, faces: np.ndarray, patch: np.ndarray) -> Mesh:
    mesh = Mesh(vertices, faces, patch)
    if mesh.signed_volume() < 0:
        mesh = Mesh(vertices, faces[:, ::-1].copy(), patch)
    return mesh


def body_mesh(body: Body) -> Mesh:
    """The body of revolution: apex fan, rings joined by quads, base fan (module docstring)."""
    curved = body.nose_shape != "cone"
    nose = body.nose_length * (
        np.linspace(0.0, 1.0, NOSE_STATIONS + 1)[1:] ** 1.5 if curved else np.array([1.0])
    )
    stations = [*nose.tolist()]
    if body.boattail_length:
        stations.append(body.length - body.boattail_length)
    stations.append(body.length)
    x = np.array(stations)
    r = body.radius_at(x)
    theta = 2.0 * np.pi * np.arange(AROUND) / AROUND
    rings = np.stack(
        [
            np.repeat(x, AROUND),
            np.outer(r, np.sin(theta)).ravel(),
            np.outer(r, np.cos(theta)).ravel(),
        ],
        axis=1,
    )
    apex, centre = 0, len(rings) + 1
    vertices = np.vstack([[0.0, 0.0, 0.0], rings, [body.length, 0.0, 0.0]])
    j = np.arange(AROUND)
    k = (j + 1) % AROUND
    ring = lambda i: 1 + i * AROUND  # noqa: E731 - first vertex of ring i
    faces = [np.stack([np.full(AROUND, apex), ring(0) + j, ring(0) + k], axis=1)]
    for i in range(len(x) - 1):
        a, b = ring(i), ring(i + 1)
        faces.append(np.stack([a + j, b + j, b + k], axis=1))
        faces.append(np.stack([a + j, b + k, a + k], axis=1))
    side = np.vstack(faces)
    last = ring(len(x) - 1)
    base = np.stack([np.full(AROUND, centre), last + k, last + j], axis=1)
    patch = np.concatenate([np.zeros(len(side), int), np.full(len(base), PATCHES.index("base"))])
    return _oriented(vertices, np.vstack([side, base]), patch)


def fin_mesh(fins: FinSet, body: Body, angle: float) -> Mesh:
    """One fin at `angle` [rad] about +x from +z: three sections of its outline (inside the body,
    at the body surface and at the tip) joined by quads, the two end sections closed by fans."""
    outline = fins.section_outline()
    spanwise = np.array([0.0, np.sin(angle), np.cos(angle)])
    across = np.array([0.0, np.cos(angle), -np.sin(angle)])
    radius = body.radius
    leading = fins.root_leading_edge
    sections = (
        (radius * (1.0 - FIN_EMBEDDING), leading, fins.root_chord),
        (radius, leading, fins.root_chord),
        (radius + fins.span, leading + fins.sweep_length, fins.tip_chord),
    )
    points = []
    for distance, start, chord in sections:
        for fraction, thick in outline:
            axial = np.array([start + fraction * chord, 0.0, 0.0])
            points.append(axial + distance * spanwise + thick * fins.thickness * across)
    vertices = np.array(points)
    n = len(outline)
    j = np.arange(n)
    k = (j + 1) % n
    faces = []
    for s in range(len(sections) - 1):
        a, b = s * n, (s + 1) * n
        faces.append(np.stack([a + j, a + k, b + k], axis=1))
        faces.append(np.stack([a + j, b + k, b + j], axis=1))
    fan = np.arange(1, n - 1)
    tip = (len(sections) - 1) * n
    faces.append(np.stack([np.zeros(n - 2, int), fan + 1, fan], axis=1))
    faces.append(np.stack([np.full(n - 2, tip), tip + fan, tip + fan + 1], axis=1))
    faces = np.vstack(faces)
    return _oriented(vertices, faces, np.full(len(faces), PATCHES.index("fins")))


def rocket_meshes(rocket: Rocket) -> list[Mesh]:
    """The body, then each fin (every one a closed surface)."""
    return [body_mesh(rocket.body)] + [
        fin_mesh(rocket.fins, rocket.body, angle) for angle in rocket.fins.angles()
    ]


def stl_text(meshes: list[Mesh]) -> str:
    """ASCII STL: one solid per patch of :data:`PATCHES`, with each face's unit normal."""
    lines = []
    for index, patch in enumerate(PATCHES):
        lines.append(f"solid {patch}")
        for mesh in meshes:
            triangles = mesh.triangles()[mesh.patch == index]
            normals = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
            normals /= np.linalg.norm(normals, axis=1, keepdims=True)
            for normal, corners in zip(normals, triangles, strict=True):
                lines.append("  facet normal " + _xyz(normal))
                lines.append("    outer loop")
                lines.extend("      vertex " + _xyz(c) for c in corners)
                lines.append("    endloop")
                lines.append("  endfacet")
        lines.append(f"endsolid {patch}")
    return "\n".join(lines) + "\n"


def _xyz(v: np.ndarray) -> str:
    return " ".join(f"{float(c) + 0.0:.9g}" for c in v)
