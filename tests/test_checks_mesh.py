"""Mesh rules: break each with a hand-made manifold that has exactly one defect, and
pass each with the real geometry of a design sitting at the rule's limit.

The hand-made solids come from :func:`concentric` - concentric cylinders, bore and
radial ties built here with manifold3d directly (fine tessellation), independent of
``pcprint.geometry`` - plus one local modification each. Defects are placed so that
they change only what their rule measures (e.g. a groove cut into the *outside* of the
outer lamella thins that wall without changing any cavity volume).

``MESH_FIXTURES[rule_id] = (break, pass)``; each returns ``(design, part)``.
"""

from __future__ import annotations


import pytest

manifold3d = pytest.importorskip("manifold3d")
from manifold3d import CrossSection, Manifold, OpType  # noqa: E402

from conftest import make_design  # noqa: E402
from pcprint.checks import RULES, run_checks  # noqa: E402
from pcprint.checks.mesh_rules import N_HEIGHTS, _ray_heights  # noqa: E402
from pcprint.design import TieLayout  # noqa: E402

N = 256  # segments of every wall circle: sagitta < 0.6 um at r = 10 mm
TIES3 = TieLayout(per_ring=3, rings=1, diameter_mm=0.8)  # one ring at z = 10, not 1/2/4 per ring


def design2(**kw):
    kw.setdefault("ties", TIES3)
    return make_design(2, **kw)  # gaps 4-6 and 7-9 mm, lamellae 6-7 and 9-10 mm, bore 3 mm


def ring(r_in, r_out, z0, z1, n=N):
    cs = CrossSection.square((r_out - r_in, z1 - z0)).translate((r_in, z0))
    return Manifold.revolve(cs, n)


def concentric(design, *, skip_tie=None, fill_layer=None):
    """The design's solid: outer cylinder minus bore minus cavities, plus ties."""
    L, cap = design.length_mm, design.end_cap_mm
    solid = Manifold.cylinder(L, design.outer_radius_mm, design.outer_radius_mm, N)
    if design.has_bore:
        a = design.bore_radius_mm
        solid = solid - Manifold.cylinder(L + 2, a, a, N).translate((0, 0, -1))
    for layer in design.layers:
        if layer.number != fill_layer:
            solid = solid - ring(layer.gap_inner_radius_mm, layer.gap_outer_radius_mm, cap, L - cap)
    ties = []
    for k, t in enumerate(design.tie_positions()):
        if k == skip_tie or t.layer == fill_layer:
            continue
        rho, sink = 0.5 * t.diameter_mm, 0.3
        c = Manifold.cylinder(t.length_mm + 2 * sink, rho, rho, 32).rotate((0, 90, 0))
        ties.append(c.translate((t.inner_radius_mm - sink, 0, t.z_mm)).rotate((0, 0, t.angle_deg)))
    if ties:
        solid = Manifold.batch_boolean([solid, *ties], OpType.Add)
    return solid


def real(design):
    from pcprint import api

    return api.build(design)


# heights the radial rays sample (12 across the 18 mm span: 1.75, 3.25, ..., 18.25)
HEIGHTS = _ray_heights(design2())
assert len(HEIGHTS) == N_HEIGHTS and abs(HEIGHTS[5] - 9.25) < 1e-12


def _spliced(offset_mm: float):
    """The real part with one extra facet spliced in: a facet (a, b, c) with a vertical edge
    (a, b) is split at m, the midpoint of (a, b) moved ``offset_mm`` along the facet's
    normal, and the facet (a, b, m) closes the surface again. On the vertical edge m shares
    a's and b's x and y exactly, so with no offset (a, b, m) has exactly zero area however
    the cross product is rounded."""
    import numpy as np
    from manifold3d import Mesh64

    d = design2()
    mesh = real(d).manifold.to_mesh64()
    v = np.asarray(mesh.vert_properties)[:, :3]
    f = np.asarray(mesh.tri_verts).astype(np.int64)
    k = next(i for i, (p, q, _) in enumerate(f) if v[p][0] == v[q][0] and v[p][1] == v[q][1] and v[p][2] != v[q][2])
    f = np.vstack([f[k:k + 1], np.delete(f, k, axis=0)])
    a, b, c = f[0]
    normal = np.cross(v[b] - v[a], v[c] - v[a])
    m = len(v)
    v = np.vstack([v, 0.5 * (v[a] + v[b]) + offset_mm * normal / np.linalg.norm(normal)])
    f = np.vstack([f[1:], [[a, m, c], [m, b, c], [a, b, m]]])
    return d, Manifold(Mesh64(np.ascontiguousarray(v), np.ascontiguousarray(f, dtype=np.uint64)))


def _bad_status():
    # one zero-area facet: still manifold (the kernel keeps such facets), same volume and
    # topology; a slicer reports the degenerate facet
    return _spliced(0.0)


def _needle_facet():
    # one needle: m moved 10 nm out of the facet's plane (so no flip can take it away), and
    # (a, b, m) is a facet 10 nm high whose normal a client recomputes from float32 corners
    # differently from the one written
    return _spliced(1e-5)


def _coarse_mesh():
    # a 0.3 mm chord tolerance: every circle a 16-gon, the cavities 1-2 % short of exact
    from dataclasses import replace

    from pcprint.design import MeshSettings

    d = replace(design2(), mesh=MeshSettings(chord_tolerance_mm=0.3))
    return d, real(d)


def _fluid_off_report():
    # every spec rule passes, but five ties per ring round both walls of the 1.5 mm gap up to
    # multiples of 20 segments at a 0.3 mm chord tolerance: the inner wall (r 24.2, 20-gon,
    # sagitta 0.296 mm) loses far more area than the outer (r 25.7, 40-gon, 0.079 mm), so the
    # cavity holds 9.2 % more than the fluid the report states (segments checked in
    # test_fluid_report_names_the_excess)
    d = fluid_off_design()
    return d, real(d)


def fluid_off_design():
    return make_design(1, gap_mm=1.5, wall_mm=1.0, core_radius_mm=24.2, chord_tolerance_mm=0.3,
                       ties=TieLayout(per_ring=5, rings=1, diameter_mm=0.8))


def _two_bodies():
    d = design2()
    return d, concentric(d) + Manifold.cube((2, 2, 2)).translate((30, 0, 0))


def _extra_void():
    # a 0.4 mm cubic bubble inside the bottom cap, under lamella 1 (r 6.5): no ray goes there
    d = design2()
    return d, concentric(d) - Manifold.cube((0.4, 0.4, 0.4), center=True).translate((6.5, 0, 0.5))


def _volume_off():
    # a groove into the core (r 4 -> 2.5) between two sampled heights: cavity 1 grows by
    # pi (16 - 6.25) * 0.5 = 15.3 mm3, twice the tessellation allowance; nothing thin
    d = design2()
    assert not any(2.25 <= z <= 2.75 for z in HEIGHTS)
    return d, concentric(d) - ring(2.5, 4.0 + 1e-3, 2.25, 2.75)


def _missing_tie():
    d = design2()
    return d, concentric(d, skip_tie=4)  # layer 2's second tie


def _thin_wall():
    # a groove cut into the outside of lamella 2 (r 10 -> 9.3) around z 9.25: 0.3 mm left
    d = design2()
    return d, concentric(d) - ring(9.3, 11.0, 9.0, 9.5)


def _thin_gap():
    # the core bulges to r 5.2 over z 9.0-9.5 (gap 1 is 0.8 mm there); a groove into the
    # core at 12.5-13.18 (r 4 -> 2.8, between sampled heights) gives the volume back exactly
    d = design2()
    w1 = 0.5
    w2 = w1 * (5.2**2 - 16.0) / (16.0 - 2.8**2)
    assert not any(12.5 <= z <= 12.5 + w2 for z in HEIGHTS)
    return d, (concentric(d) + ring(4.0 - 1e-3, 5.2, 9.0, 9.5)) - ring(2.8, 4.0 + 1e-3, 12.5, 12.5 + w2)


def _narrow_bore():
    # a collar narrows the bore to 0.7 mm (r 0.35) over z 9.0-9.5: still a through hole
    d = design2()
    return d, concentric(d) + ring(0.35, 1.6, 9.0, 9.5)


MESH_FIXTURES = {
    "mesh.manifold": (_bad_status, lambda: (design2(), real(design2()))),
    "mesh.one_body": (_two_bodies, lambda: (design2(), real(design2()))),
    "mesh.cavities": (_extra_void, lambda: (design2(), real(design2()))),
    "mesh.cavity_volume": (_volume_off, lambda: (design2(), concentric(design2()))),
    "mesh.genus": (_missing_tie, lambda: (design2(), concentric(design2()))),
    "mesh.fluid_volume_drift": (_coarse_mesh, lambda: (design2(), real(design2()))),
    "mesh.fluid_report": (_fluid_off_report, lambda: (design2(), real(design2()))),
    "mesh.wall_thickness": (
        _thin_wall,
        lambda: (design2(wall_mm=0.4, end_cap_mm=0.4), real(design2(wall_mm=0.4, end_cap_mm=0.4))),
    ),
    "mesh.gap_thickness": (
        _thin_gap,
        # 1.0 mm gaps sit at the limit (the spec rule's warning band fires, not the mesh rule)
        lambda: (design2(gap_mm=1.0), real(design2(gap_mm=1.0))),
    ),
    "mesh.bore_open": (_narrow_bore, lambda: (design2(bore_diameter_mm=0.8), real(design2(bore_diameter_mm=0.8)))),
    "mesh.needles": (_needle_facet, lambda: (design2(), real(design2()))),
}

SPEC_NOISE = {"gap.sealed_warn"}  # at-limit gap fixtures sit in the spec warning band


def test_hand_made_solid_is_clean():
    d = design2()
    r = run_checks(d, concentric(d))
    assert r.fired() == set() and r.mesh_checked
    assert set(r.rules_run) >= {k for k, v in RULES.items() if v.kind == "mesh"}


@pytest.mark.parametrize("rule_id", sorted(MESH_FIXTURES))
def test_break_fixture_breaks_only_its_rule(rule_id):
    design, part = MESH_FIXTURES[rule_id][0]()
    r = run_checks(design, part)
    assert r.fired() == {rule_id}
    # an error is exit 1; a warning is exit 0, and exit 1 under --warnings-as-errors
    assert r.exit_code == (1 if RULES[rule_id].severity == "error" else 0)
    assert r.as_strict().exit_code == 1


@pytest.mark.parametrize("rule_id", sorted(MESH_FIXTURES))
def test_pass_fixture_at_limit_passes(rule_id):
    design, part = MESH_FIXTURES[rule_id][1]()
    r = run_checks(design, part)
    assert r.fired() - SPEC_NOISE == set()


def test_thin_wall_reports_the_worst_place():
    d, part = _thin_wall()
    (f,) = run_checks(d, part).errors
    assert f.path == "layers.1.wall_mm" and f.unit == "mm" and f.limit == 0.4
    assert f.measured == pytest.approx(0.3, abs=2e-3)
    assert f.z_mm == pytest.approx(9.25) and f.radius_mm == pytest.approx(9.0)
    assert 0.0 <= f.angle_deg < 360.0
    assert f.message == f"lamella 2 measures {f.measured:.6g} mm on the mesh, thinner than the minimum supported wall 0.4 mm"


def test_thin_gap_reports_layer_and_height():
    d, part = _thin_gap()
    (f,) = run_checks(d, part).errors
    assert (f.path, f.z_mm) == ("layers.0.gap_mm", pytest.approx(9.25))
    assert f.measured == pytest.approx(0.8, abs=2e-3)


def test_extra_void_is_located():
    d, part = _extra_void()
    (f,) = run_checks(d, part).errors
    assert f.measured == pytest.approx(0.064, rel=1e-3)  # 0.4^3 mm3
    assert f.radius_mm == pytest.approx(6.5, abs=1e-6) and f.z_mm == pytest.approx(0.5, abs=1e-6)


def test_missing_cavity_is_reported():
    d = design2()
    r = run_checks(d, concentric(d, fill_layer=2))
    msgs = [f for f in r.findings if f.rule_id == "mesh.cavities"]
    assert [f.path for f in msgs] == ["layers.1.gap_mm"]
    assert "no sealed cavity found for layer 2" in msgs[0].message
    # the closed gap also measures 0 mm across on every ray
    assert r.fired() == {"mesh.cavities", "mesh.gap_thickness"}


def test_plugged_bore_is_blocked_and_changes_genus():
    d = design2()
    plug = ring(0.0, 1.6, 15.5, 16.0)  # between sampled heights
    r = run_checks(d, concentric(d) + plug)
    assert r.fired() == {"mesh.bore_open", "mesh.genus"}
    (f,) = [f for f in r.findings if f.rule_id == "mesh.bore_open"]
    assert f.z_mm == pytest.approx(15.5, abs=1e-6) and "blocked" in f.message


def test_missing_tie_genus_numbers():
    d, part = _missing_tie()
    (f,) = run_checks(d, part).errors
    assert (f.measured, f.limit, f.unit) == (3, 4, "genus")  # annulus + 3 ties, one gone
    assert f.message == "cavity 2 has genus 3, expected 4 (annulus + 3 ties): 1 tie(s) missing or not bridging"
    assert f.path == "ties"


@pytest.mark.parametrize("printed_mm3, drift, report", [
    (100.5, False, False), (101.0, False, False),  # within 1 %: nothing to say
    (101.5, True, False), (105.0, True, False),    # 1 % < |off| <= 5 %: the warning
    (105.5, False, True), (94.5, False, True),     # beyond 5 %: the error alone
    (95.0, True, False), (97.0, True, False),
])
def test_the_fluid_warning_and_error_split_the_deviations_at_their_limits(monkeypatch, printed_mm3, drift, report):
    """Against an exact 100 mm3 (a deviation the tessellation bound allows): the warning
    mesh.fluid_volume_drift covers 1 % < |off| <= 5 % and the error mesh.fluid_report
    |off| > 5 %, so a deviation past 1 % is reported by exactly one of them, at 5 % too."""
    from types import SimpleNamespace

    from pcprint.checks import mesh_rules

    d = make_design(1)
    monkeypatch.setattr(mesh_rules, "_cavity_volumes", lambda ctx: [(0, d.layers[0], printed_mm3, 100.0, 1e9)])
    ctx = SimpleNamespace(design=d)
    assert (bool(list(mesh_rules.fluid_volume_drift(ctx))), bool(list(mesh_rules.fluid_report(ctx)))) == (drift, report)


def test_mesh_rules_on_real_presets_geometry_pass():
    for n in (1, 3, 5):
        d = make_design(n)
        r = run_checks(d, real(d))
        assert r.fired() == set(), n


def test_dense_ties_still_measured():
    # 14 rings of 24 ties, 1 mm thick: every one of the 12 x 12 standard rays would hit
    # a tie, so the check samples 4x more heights and measures between the rings
    d = make_design(1, ties=TieLayout(per_ring=24, rings=14, diameter_mm=1.0))
    from pcprint.checks.registry import Context
    from pcprint.checks.mesh_rules import _analysis
    from pcprint.printers import load_profile

    part = real(d)
    a = _analysis(Context(d, load_profile("form2"), part))
    assert len(a.radial) >= 12
    assert run_checks(d, part).fired() == set()
