"""The built solid against closed form: cavities, volumes, genus, ties, bore, budget."""

from __future__ import annotations

import math

import numpy as np
import pytest

from conftest import make_design
from pcprint.design import MeshSettings, TieLayout
from pcprint.errors import GeometryError, SpecError
from pcprint.geometry import build_part, verify_part
from pcprint.geometry import build as B
from pcprint.geometry.analytic import polygon_factor, segments_for_radius, tie_volume_mm3


def built(design):
    part = build_part(design)
    verify_part(design, part)
    return part


def annulus_polygon_mm3(design, layer):
    """Closed form of a tie-free cavity's mesh volume: exact annulus x polygon factors."""
    tol = design.mesh.chord_tolerance_mm
    r_a, r_b = layer.gap_inner_radius_mm, layer.gap_outer_radius_mm
    n_a, n_b = segments_for_radius(r_a, tol), segments_for_radius(r_b, tol)
    return math.pi * design.cavity_span_mm * (r_b**2 * polygon_factor(n_b) - r_a**2 * polygon_factor(n_a))


@pytest.mark.parametrize("n_layers", [1, 2, 3, 4, 5])
def test_tie_free_cavities_match_closed_form_exactly(n_layers):
    d = make_design(n_layers, ties=None)
    part = built(d)
    g = part.geometry
    assert g["bodies"] == 1 and g["cavities"] == n_layers
    assert [c["layer"] for c in part.cavities] == list(range(1, n_layers + 1))
    for c, layer in zip(part.cavities, d.layers):
        assert c["volume_mm3"] == pytest.approx(annulus_polygon_mm3(d, layer), rel=1e-9)
        exact = math.pi * (layer.gap_outer_radius_mm**2 - layer.gap_inner_radius_mm**2) * 18.0
        assert c["analytic_mm3"] == pytest.approx(exact, rel=1e-15)
        # the polygons lose at most 2 pi r t per unit length: relative error < t / H * 2
        assert -2e-3 < c["relative_difference"] < 0
    # solid volume: outer cylinder minus bore minus cavities, all as polygons
    tol = d.mesh.chord_tolerance_mm
    R, rb = d.outer_radius_mm, d.bore_radius_mm
    solid = math.pi * 20.0 * (R**2 * polygon_factor(segments_for_radius(R, tol)) - rb**2 * polygon_factor(segments_for_radius(rb, tol)))
    solid -= sum(annulus_polygon_mm3(d, layer) for layer in d.layers)
    assert g["volume_mm3"] == pytest.approx(solid, rel=1e-9)
    assert g["resin_ml"] == pytest.approx(g["volume_mm3"] / 1000, rel=1e-15)


@pytest.mark.parametrize("n_layers", [1, 3, 5])
def test_tied_cavities_match_closed_form(n_layers):
    d = make_design(n_layers)  # paper design: 8 ties x 3 rings, 0.8 mm
    part = built(d)
    assert part.geometry["cavities"] == n_layers
    for c, layer in zip(part.cavities, d.layers):
        tie = tie_volume_mm3(0.8, layer.gap_inner_radius_mm, layer.gap_outer_radius_mm)
        expected = annulus_polygon_mm3(d, layer) - 24 * tie
        assert c["ties"] == 24
        assert abs(c["volume_mm3"] - expected) <= c["bound_mm3"]
        # the bound is tight: far below one tie's volume, so a missing tie cannot hide in it
        assert c["bound_mm3"] < 0.05 * 24 * tie / 2
        assert abs(c["relative_difference"]) < 1e-3


def test_graded_stack():
    gaps, walls = [1.5, 2.0, 2.5, 3.0], [1.0, 0.8, 1.2, 1.0]
    d = make_design(4, gaps, walls, ties=TieLayout(per_ring=6, rings=2, diameter_mm=0.6, stagger_deg=15))
    part = built(d)
    radii = [(c["inner_radius_mm"], c["outer_radius_mm"]) for c in part.cavities]
    assert np.allclose(radii, [(4.0, 5.5), (6.5, 8.5), (9.3, 11.8), (13.0, 16.0)], rtol=1e-12)
    for c in part.cavities:
        assert abs(c["volume_mm3"] - c["polygon_mm3"]) <= c["bound_mm3"]
    assert part.geometry["genus"] == 1 + 4 * 12


@pytest.mark.parametrize(
    "bore, ties, genus",
    [(3.0, TieLayout(8, 3, 0.8), 1 + 3 * 24), (0.0, TieLayout(8, 3, 0.8), 3 * 24), (3.0, None, 1), (0.0, None, 0),
     (3.0, TieLayout(3, 1, 0.8, stagger_deg=20), 1 + 9)],
)
def test_genus_is_bore_plus_ties(bore, ties, genus):
    d = make_design(3, bore_diameter_mm=bore, ties=ties)
    part = built(d)
    assert part.manifold.genus() == genus == part.geometry["genus"] == part.geometry["expected_genus"]
    per_layer = len(d.tie_positions()) // 3
    assert [c["genus"] for c in part.cavities] == [1 + per_layer] * 3  # every tie bridges its gap


def test_ties_sit_where_the_design_says():
    """Each tie of layer 1 is solid at its (angle, z) mid-gap; between ties is fluid."""
    d = make_design(1)
    part = built(d)
    r_mid = 5.0
    for t in d.tie_positions():
        a = math.radians(t.angle_deg)
        x, y = r_mid * math.cos(a), r_mid * math.sin(a)
        hits = part.manifold.ray_cast((x, y, t.z_mm - 0.6), (x, y, t.z_mm + 0.6))
        assert len(hits) == 2  # into the tie and out of it
        # a vertical ray at the tie's centre line crosses its surface at z +- rho (polygon: within sagitta)
        assert sorted(abs(h.position[2] - t.z_mm) for h in hits) == pytest.approx([0.4, 0.4], abs=0.005)
    # half-way between two ties: nothing but fluid from cap to cap
    a = math.radians(22.5)
    hits = part.manifold.ray_cast((r_mid * math.cos(a), r_mid * math.sin(a), 1.5), (r_mid * math.cos(a), r_mid * math.sin(a), 18.5))
    assert hits == []


def test_broken_tie_is_caught_by_the_genus_check(monkeypatch):
    real = B.tie_sinks_mm

    def short_of_the_outer_wall(design, g):
        s_in, s_out = real(design, g)
        return (s_in, -0.1) if g == 1 else (s_in, s_out)  # layer 2's ties stop 0.1 mm short

    monkeypatch.setattr(B, "tie_sinks_mm", short_of_the_outer_wall)
    d = make_design(3)
    part = build_part(d)
    with pytest.raises(GeometryError) as exc:
        verify_part(d, part)
    assert exc.value.stage == "genus"
    assert exc.value.exit_code == 3
    assert "layer 2's cavity has genus 1, expected 25 (1 + 24 ties)" in str(exc.value)
    assert "genus 49, expected 73" in str(exc.value)


def test_a_closed_bore_is_caught(monkeypatch):
    d = make_design(2, ties=None)
    part = build_part(d)
    import manifold3d as m3d

    plug = m3d.Manifold.cylinder(1.0, 2.0, quality=64).translate((0, 0, 10))
    part.manifold = part.manifold + plug  # seals the bore in the middle (genus drops to 0)
    with pytest.raises(GeometryError) as exc:
        verify_part(d, part)
    assert exc.value.stage == "genus"
    # with the genus left intact but the axis blocked: a thin disc across the bore
    part = build_part(d)
    part.manifold = part.manifold + m3d.Manifold.cylinder(0.5, 1.0, quality=32).translate((0, 0, 10))
    with pytest.raises(GeometryError) as exc:
        verify_part(d, part)
    assert exc.value.stage == "bodies"  # a floating disc is a second body


def test_bore_open_end_to_end_and_solid_core_closed():
    d = make_design(2)
    part = built(d)
    assert part.manifold.ray_cast((0, 0, -1), (0, 0, 21)) == []
    assert part.geometry["bore_open"] is True
    # just inside the bore's polygon, parallel to the axis: still open
    inner = d.bore_radius_mm * math.cos(math.pi / part.segments[d.bore_radius_mm]) * 0.999
    assert part.manifold.ray_cast((inner, 0, -1), (inner, 0, 21)) == []
    solid = built(make_design(2, bore_diameter_mm=0.0))
    hits = solid.manifold.ray_cast((0, 0, -1), (0, 0, 21))
    assert [round(h.position[2], 9) for h in hits] == [0.0, 20.0]
    assert solid.geometry["bore_open"] is False and solid.geometry["genus"] == 48


def test_cavities_are_sealed_and_inside():
    d = make_design(3)
    part = built(d)
    _, holes = part.components()
    assert len(holes) == 3
    for h in holes:
        assert h.volume_mm3 < 0
        assert h.z_min_mm == pytest.approx(1.0) and h.z_max_mm == pytest.approx(19.0)
    bb = part.geometry["bounding_box_mm"]
    assert bb["min"] == pytest.approx([-13, -13, 0]) and bb["max"] == pytest.approx([13, 13, 20])


def test_triangle_estimate_bounds_the_mesh():
    for d in (make_design(1), make_design(5), make_design(3, ties=None, bore_diameter_mm=0),
              make_design(4, [1.5, 2, 2.5, 3], 1.0, chord_tolerance_mm=0.02)):
        part = built(d)
        assert part.geometry["triangles"] <= part.estimated_triangles <= 1.5 * part.geometry["triangles"]


def test_triangle_budget_refusal():
    from dataclasses import replace

    d = replace(make_design(5), mesh=MeshSettings(chord_tolerance_mm=0.005, max_triangles=10_000))
    est = B.estimate_triangles(d)
    with pytest.raises(SpecError) as exc:
        build_part(d)
    e = exc.value
    assert e.exit_code == 2 and e.path == "mesh.chord_tolerance_mm"
    assert f"about {est:,} triangles" in e.message and "budget of 10,000" in e.message
    assert f"--set mesh.max_triangles={est}" in e.expected
    # raising the budget to the estimate lets it through
    built(replace(d, mesh=MeshSettings(chord_tolerance_mm=0.005, max_triangles=est)))


def test_segments_per_radius_meet_the_tolerance():
    d = make_design(5)
    part = built(d)
    tol = d.mesh.chord_tolerance_mm
    assert set(part.segments) == {1.5, 0.4} | {r for layer in d.layers for r in (layer.gap_inner_radius_mm, layer.gap_outer_radius_mm)} | {19.0}
    for r, n in part.segments.items():
        assert r * (1 - math.cos(math.pi / n)) <= tol
    assert part.segments[19.0] > part.segments[4.0] > part.segments[0.4]
    assert part.geometry["max_sagitta_mm"] <= tol


def test_coarse_tolerance_that_would_cross_walls_is_refused():
    from dataclasses import replace

    d = replace(make_design(2, wall_mm=0.1, ties=None), mesh=MeshSettings(chord_tolerance_mm=0.5))
    with pytest.raises(SpecError) as exc:
        build_part(d)
    assert exc.value.exit_code == 2 and "chord_tolerance_mm" in str(exc.value)
    # the mesh-level check on its own (behind the spec-level feasibility rules)
    with pytest.raises(SpecError) as exc:
        B.check_buildable(d, B.segment_table(d))
    assert exc.value.path == "mesh.chord_tolerance_mm"
    assert "their polygons would cross" in exc.value.message


@pytest.mark.parametrize(
    "kw, path, words",
    [
        (dict(ties=TieLayout(40, 1, 0.8)), "ties.per_ring", "do not fit around layer 1"),
        (dict(wall_mm=0.3, ties=TieLayout(4, 1, 3.0)), "ties.diameter_mm", "would poke through it"),
    ],
)
def test_ties_that_cannot_be_built_are_refused(kw, path, words):
    # (rings too close along the span: a spec-level rule, tests/test_spec_feasibility.py)
    d = make_design(2, **kw)
    with pytest.raises(SpecError) as exc:
        B.check_buildable(d, B.segment_table(d))
    assert exc.value.path == path and words in exc.value.message
    with pytest.raises(SpecError):  # and so is build_part, whichever check speaks first
        build_part(d)


def test_mesh_arrays_canonical_and_cached():
    d = make_design(2)
    p1, p2 = built(d), built(d)
    v1, f1 = p1.mesh_arrays()
    v2, f2 = p2.mesh_arrays()
    assert v1.dtype == np.float64 and f1.dtype == np.int32 and v1.shape[1] == 3 and f1.shape[1] == 3
    assert np.array_equal(v1, v2) and np.array_equal(f1, f2)
    assert p1.mesh_arrays()[0] is v1  # cached
    assert len(f1) == p1.geometry["triangles"]
    # canonical order survives any permutation of the kernel's output
    rng = np.random.default_rng(1)
    perm_v = rng.permutation(len(v1))
    inv = np.empty_like(perm_v)
    inv[perm_v] = np.arange(len(perm_v))
    shuffled_f = inv[f1][rng.permutation(len(f1))]
    shuffled_f = np.roll(shuffled_f, 1, axis=1)  # rotate every triangle (orientation kept)
    v3, f3 = B.canonical_mesh(v1[perm_v], shuffled_f)
    assert np.array_equal(v3, v1) and np.array_equal(f3, f1)
    # signed volume of the arrays equals the manifold's
    t = v1[f1]
    vol = np.einsum("ij,ij->i", t[:, 0], np.cross(t[:, 1], t[:, 2])).sum() / 6
    assert vol == pytest.approx(p1.geometry["volume_mm3"], rel=1e-12)


def test_fluid_manifold_is_the_cavities():
    d = make_design(3)
    part = built(d)
    fluid = part.fluid_manifold()
    total = sum(c["volume_mm3"] for c in part.cavities)
    assert fluid.volume() == pytest.approx(total, rel=1e-12)
    assert len(fluid.decompose()) == 3
    assert all(c.volume() > 0 for c in fluid.decompose())


def test_report_sections_keys():
    d = make_design(2)
    part = build_part(d)  # not verified yet: report_sections verifies
    sec = part.report_sections()
    assert set(sec) == {"geometry", "cavities"}
    for key in ("volume_mm3", "resin_ml", "bounding_box_mm", "triangles", "genus", "bodies", "expected_genus", "segments"):
        assert key in sec["geometry"]
    for key in ("layer", "volume_mm3", "analytic_mm3", "relative_difference", "inner_radius_mm", "outer_radius_mm", "ties"):
        assert key in sec["cavities"][0]


def test_report_fluid_block_is_exact_with_the_mesh_beside_it():
    from pcprint import api

    d = make_design(2)
    part = api.build(d)
    rep = api.report(d, part=part)
    f = rep["fluid"]
    # the same total as every other command reports (exact), the mesh's measurement beside it
    assert f["basis"] == "analytic" and f["total_mm3"] == f["analytic_mm3"] == api.report(d)["fluid"]["total_mm3"]
    assert f["measured_mm3"] == pytest.approx(sum(c["volume_mm3"] for c in rep["cavities"]), rel=1e-15)
    assert f["measured_relative_difference"] == pytest.approx((f["measured_mm3"] - f["analytic_mm3"]) / f["analytic_mm3"])
    assert abs(f["measured_relative_difference"]) < 1e-3


def test_blocked_axis_with_intact_topology_is_caught_by_the_bore_stage():
    import manifold3d as m3d

    d = make_design(2, ties=None)
    part = build_part(d)
    # a plate welded across the bore, pierced off-axis: the bore stays a through hole
    # (genus unchanged) but is no longer open along the axis
    plate = m3d.Manifold.cylinder(0.5, 1.6, quality=64) - m3d.Manifold.cylinder(
        2.0, 0.3, quality=16
    ).translate((1.0, 0.0, -0.5))
    part.manifold = part.manifold + plate.translate((0, 0, 10))
    with pytest.raises(GeometryError) as exc:
        verify_part(d, part)
    assert exc.value.stage == "bore"
    assert "the bore is not open end to end" in exc.value.message


def test_ties_of_the_wrong_size_are_caught_by_the_volume_stage():
    from dataclasses import replace

    d = make_design(2)
    part = build_part(d)  # 0.8 mm ties
    claimed = replace(d, ties=TieLayout(per_ring=8, rings=3, diameter_mm=0.7))
    with pytest.raises(GeometryError) as exc:
        verify_part(claimed, part)
    assert exc.value.stage == "volume"
    assert exc.value.message.startswith("layer 1's cavity is ")


@pytest.mark.parametrize("k, refused", [(0.0, False), (0.99, False), (-0.99, False), (1.5, True), (-1.5, True)])
def test_a_cavity_past_its_tessellation_bound_is_refused(k, refused):
    """Each cavity's measured volume against expected +- bound (the tessellation's exact
    annulus less the ties, the ties' polygon deficits and the kernel's rounding): inside
    the bound it is a report row, half a bound past it the stage 'volume' error."""
    from types import SimpleNamespace

    from pcprint.geometry import verify
    from pcprint.tessellation import segment_table

    d = make_design(2)
    segs, kernel_tol, area = segment_table(d), 1e-6, 900.0
    shell_of, ties = {}, {}
    for g, layer in enumerate(d.layers):
        expected, bound = verify.cavity_volume_bound(d, g, segs, area, kernel_tol)
        assert bound > kernel_tol * area  # the ties' part too
        shell_of[layer.number] = SimpleNamespace(volume_mm3=-(expected + k * bound), area_mm2=area, genus=25)
        ties[layer.number] = 24
    if refused:
        with pytest.raises(GeometryError) as e:
            verify._cavity_rows(d, shell_of, ties, segs, kernel_tol, fluid=False, where="")
        assert e.value.stage == "volume" and e.value.message.startswith("layer 1's cavity is ")
    else:
        rows = verify._cavity_rows(d, shell_of, ties, segs, kernel_tol, fluid=False, where="")
        assert [r["layer"] for r in rows] == [1, 2]
        assert all(abs(r["volume_mm3"] - r["polygon_mm3"]) <= r["bound_mm3"] for r in rows)
