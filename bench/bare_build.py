"""Baseline for bench_build.py: a bare manifold3d script building the 5-layer paper design.

What someone would write without pcprint: revolve the half-section (core with bore, five
2 mm gaps, 1 mm lamellae, 1 mm end caps, length 20 mm) with ONE segment count for every
circle - the count the outermost circle needs at a 0.005 mm chord tolerance - add the
8 x 3 ties per gap (0.8 mm, sunk 0.4 mm into both walls) with one batch union, and write a
binary STL with numpy. No verification, no report.

    python bench/bare_build.py OUT.stl [--layers N --gap-mm G --wall-mm W]
"""

import argparse
import math
import sys

import manifold3d as m3d
import numpy as np


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--layers", type=int, default=5)
    ap.add_argument("--gap-mm", type=float, default=2.0)
    ap.add_argument("--wall-mm", type=float, default=1.0)
    ap.add_argument("--tie-mm", type=float, default=0.8)
    a = ap.parse_args(argv)

    core, bore_r, length, cap, tol = 4.0, 1.5, 20.0, 1.0, 0.005
    gaps = []
    r = core
    for _ in range(a.layers):
        gaps.append((r, r + a.gap_mm))
        r += a.gap_mm + a.wall_mm
    outer = r
    n = math.ceil(math.pi / math.acos(1 - tol / outer))  # one count for every circle

    # half-section in (r, z): the solid outline minus the gap rectangles
    section = m3d.CrossSection.square((outer - bore_r, length)).translate((bore_r, 0))
    holes = [m3d.CrossSection.square((rb - ra, length - 2 * cap)).translate((ra, cap)) for ra, rb in gaps]
    section = section - m3d.CrossSection.batch_boolean(holes, m3d.OpType.Add)
    body = m3d.Manifold.revolve(section, quality=n)

    rho = a.tie_mm / 2
    span = length - 2 * cap
    ties = []
    walls = [core - bore_r] + [a.wall_mm] * a.layers
    for g, (ra, rb) in enumerate(gaps):
        s_in, s_out = min(rho, walls[g] / 2), min(rho, walls[g + 1] / 2)
        proto = m3d.Manifold.cylinder(rb + s_out - (ra - s_in), rho, quality=n)
        proto = proto.rotate((0, 90, 0)).translate((ra - s_in, 0, 0))
        for k in range(3):
            z = cap + span * (k + 1) / 4
            for j in range(8):
                ties.append(proto.translate((0, 0, z)).rotate((0, 0, 45.0 * j)))
    solid = m3d.Manifold.batch_boolean([body] + ties, m3d.OpType.Add)

    mesh = solid.to_mesh()
    v = np.asarray(mesh.vert_properties, dtype=np.float32)[:, :3]
    f = np.asarray(mesh.tri_verts)
    tri = v[f]
    nrm = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    rec = np.zeros(len(f), dtype=[("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
    rec["n"], rec["v"] = nrm, tri
    with open(a.out, "wb") as fh:
        fh.write(b"bare".ljust(80, b" ") + np.uint32(len(f)).tobytes() + rec.tobytes())
    print(f"{len(f)} triangles, {n} segments per circle", file=sys.stderr)


if __name__ == "__main__":
    main()
