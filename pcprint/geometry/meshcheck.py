"""Facts about a triangle mesh from its arrays alone: is it a closed, oriented 2-manifold,
are any facets degenerate or vertices coincident, and which closed shells it is made of.

This is what verification runs on the *written* file as a client reads it (vertices as
the file holds them, welded by exact position: :func:`weld`), and on the kernel's mesh
before that. manifold3d 4's ``decompose()`` keeps an enclosed void with the body around
it, so the sealed cavities are found here, as the mesh's connected shells with negative
signed volume.

Written with numpy rather than scipy.sparse.csgraph: importing scipy.sparse costs more
than a whole build (about 0.6 s here), and these are a few vectorised passes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Shell:
    """One closed connected shell of a mesh."""

    faces: np.ndarray  # (k, 3) indices into the mesh's vertices
    volume_mm3: float  # signed: > 0 a body, < 0 an enclosed void (a cavity)
    area_mm2: float
    genus: int  # from the Euler characteristic: V - E + F = 2 - 2g
    bbox_min: tuple[float, float, float]
    bbox_max: tuple[float, float, float]
    r_min_mm: float  # radial extent about the z axis, over the shell's vertices
    r_max_mm: float

    @property
    def z_min_mm(self) -> float:
        return self.bbox_min[2]

    @property
    def z_max_mm(self) -> float:
        return self.bbox_max[2]


@dataclass(frozen=True)
class MeshFacts:
    vertices: int
    triangles: int
    open_edges: int  # edges used by one facet only
    overused_edges: int  # edges used by more than two facets
    misoriented_edges: int  # edges whose two facets run them the same way
    degenerate_facets: int  # a repeated vertex, or zero area
    coincident_vertices: int  # distinct vertex indices at the same position
    shells: tuple[Shell, ...]

    @property
    def closed_manifold(self) -> bool:
        return not (self.open_edges or self.overused_edges or self.misoriented_edges)

    def problems(self) -> list[str]:
        """What is wrong, one phrase per property (empty: a clean closed 2-manifold)."""
        out = []
        for count, what in (
            (self.open_edges, "open edge(s) used by one facet"),
            (self.overused_edges, "edge(s) shared by more than two facets"),
            (self.misoriented_edges, "edge(s) whose facets disagree on orientation"),
            (self.degenerate_facets, "degenerate (zero-area) facet(s)"),
            (self.coincident_vertices, "coincident vertex pair(s)"),
        ):
            if count:
                out.append(f"{count} {what}")
        return out


def _unique_rows(v: np.ndarray) -> tuple[np.ndarray, np.ndarray, int]:
    """(unique positions, index of each row's position, number of duplicate rows).

    Rows are compared by their float64 bit patterns (-0.0 made 0.0 first), sorted with one
    lexsort: ~8x faster than ``np.unique(axis=0)``."""
    v = np.ascontiguousarray(v, dtype=np.float64) + 0.0
    if not len(v):
        return v, np.zeros(0, np.int64), 0
    k = v.view(np.uint64)
    order = np.lexsort((k[:, 2], k[:, 1], k[:, 0]))
    ks = k[order]
    first = np.r_[True, (ks[1:] != ks[:-1]).any(axis=1)]
    inverse = np.empty(len(v), np.int64)
    inverse[order] = np.cumsum(first) - 1
    return v[order[first]], inverse, int(len(v) - first.sum())


def weld(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Merge vertices at exactly the same position (what a reader of an STL does)."""
    unique, inverse, _ = _unique_rows(vertices)
    return unique, inverse[np.asarray(faces, dtype=np.int64)]


def _components(n_vertices: int, faces: np.ndarray) -> np.ndarray:
    """A component label per facet: facets sharing a vertex are connected.

    Hook-and-shortcut union-find over the facets' edges: each round points every root at
    the smallest root it touches, then jumps pointers until each label is a root. The
    labels only ever decrease, so it terminates; a mesh of 10^5 facets takes a few rounds."""
    label = np.arange(n_vertices, dtype=np.int64)
    u = np.concatenate([faces[:, 0], faces[:, 1]])
    w = np.concatenate([faces[:, 1], faces[:, 2]])
    while True:
        lu, lw = label[u], label[w]
        differ = lu != lw
        if not differ.any():
            break
        lo, hi = np.minimum(lu[differ], lw[differ]), np.maximum(lu[differ], lw[differ])
        np.minimum.at(label, hi, lo)
        while True:
            nxt = label[label]
            if np.array_equal(nxt, label):
                break
            label = nxt
    return label[faces[:, 0]]


def analyse(vertices: np.ndarray, faces: np.ndarray) -> MeshFacts:
    """Every fact above for a mesh with shared vertices (indices into ``vertices``)."""
    v = np.ascontiguousarray(vertices, dtype=np.float64)
    f = np.ascontiguousarray(faces, dtype=np.int64).reshape(-1, 3)
    nv, nf = len(v), len(f)

    # coincident vertices: distinct indices, same coordinates
    coincident = _unique_rows(v)[2]

    tri = v[f]
    cross = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    area2 = np.linalg.norm(cross, axis=1)
    repeated = (f[:, 0] == f[:, 1]) | (f[:, 1] == f[:, 2]) | (f[:, 0] == f[:, 2])
    degenerate = int((repeated | (area2 == 0.0)).sum())

    # directed edges (a -> b); an oriented closed 2-manifold has each undirected edge once
    # in each direction
    a = f.reshape(-1)
    b = np.roll(f, -1, axis=1).reshape(-1)
    proper = a != b  # an edge from a vertex to itself is a degenerate facet's, counted above
    a, b = a[proper], b[proper]
    key_lo, key_hi = np.minimum(a, b), np.maximum(a, b)
    forward = a < b
    key = key_lo * max(nv, 1) + key_hi
    order = np.argsort(key, kind="stable")
    key_s, fwd_s = key[order], forward[order]
    starts = np.flatnonzero(np.r_[True, key_s[1:] != key_s[:-1]])
    uses = np.diff(np.r_[starts, len(key_s)])
    n_fwd = np.add.reduceat(fwd_s.astype(np.int64), starts) if len(starts) else np.zeros(0, np.int64)
    open_edges = int((uses == 1).sum())
    overused = int((uses > 2).sum())
    misoriented = int(((uses == 2) & (n_fwd != 1)).sum())

    shells = []
    if nf:
        label = _components(nv, f)
        signed = np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])) / 6.0
        for lab in np.unique(label):
            sel = label == lab
            sf = f[sel]
            idx = np.unique(sf)
            sv = v[idx]
            # edges of this shell: every facet has 3 half-edges, each edge two of them
            n_edges = (3 * len(sf)) // 2
            euler = len(idx) - n_edges + len(sf)
            r = np.hypot(sv[:, 0], sv[:, 1])
            shells.append(
                Shell(
                    faces=sf,
                    volume_mm3=float(signed[sel].sum()),
                    area_mm2=float(0.5 * area2[sel].sum()),
                    genus=int((2 - euler) // 2),
                    bbox_min=tuple(float(x) for x in sv.min(axis=0)),
                    bbox_max=tuple(float(x) for x in sv.max(axis=0)),
                    r_min_mm=float(r.min()),
                    r_max_mm=float(r.max()),
                )
            )
    return MeshFacts(
        vertices=nv,
        triangles=nf,
        open_edges=open_edges,
        overused_edges=overused,
        misoriented_edges=misoriented,
        degenerate_facets=degenerate,
        coincident_vertices=coincident,
        shells=tuple(shells),
    )


def split_shells(facts: MeshFacts) -> tuple[list[Shell], list[Shell]]:
    """(bodies, enclosed voids): the shells with positive and negative volume."""
    bodies = [s for s in facts.shells if s.volume_mm3 > 0]
    voids = [s for s in facts.shells if not s.volume_mm3 > 0]
    return bodies, voids
