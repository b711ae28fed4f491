"""Exact fluid volumes and tessellation arithmetic (pcprint.geometry.analytic)."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pcprint.geometry import analytic
from pcprint.geometry.analytic import (
    cavity_analytic,
    fluid_summary,
    polygon_factor,
    sagitta_mm,
    segments_for_radius,
    tie_volume_mm3,
)
from conftest import make_design


def _quad_tie_volume(d, r_a, r_b):
    """Independent reference: scipy quad in the original variable y, with the
    sqrt(rho^2 - y^2) endpoint behaviour as an algebraic weight."""
    from scipy.integrate import quad

    rho = d / 2
    val, err = quad(
        lambda y: 2.0 * (math.sqrt(r_b**2 - y**2) - math.sqrt(r_a**2 - y**2)),
        -rho,
        rho,
        weight="alg",
        wvar=(0.5, 0.5),
        epsabs=0.0,
        epsrel=1e-13,
        limit=200,
    )
    return val


@pytest.mark.parametrize(
    "d, r_a, r_b",
    [(0.8, 4.0, 6.0), (0.8, 16.0, 18.0), (0.4, 4.0, 5.0), (3.0, 2.0, 2.5), (1.98, 1.0, 9.0), (0.002, 0.015, 0.016)],
)
def test_tie_volume_matches_quad(d, r_a, r_b):
    assert tie_volume_mm3(d, r_a, r_b) == pytest.approx(_quad_tie_volume(d, r_a, r_b), rel=1e-12, abs=0)


@settings(max_examples=40, deadline=None)
@given(
    r_a=st.floats(0.01, 100.0),
    h_frac=st.floats(0.001, 3.0),
    d_frac=st.floats(0.001, 0.99),
)
def test_tie_volume_matches_quad_property(r_a, h_frac, d_frac):
    r_b = r_a * (1.0 + h_frac)
    d = 2.0 * r_a * d_frac
    assert tie_volume_mm3(d, r_a, r_b) == pytest.approx(_quad_tie_volume(d, r_a, r_b), rel=1e-12, abs=0)


def test_thin_tie_limit_is_a_straight_cylinder():
    # rho -> 0: pi rho^2 (r_b - r_a) with a relative correction O(rho^2 / r^2)
    for rho in (1e-2, 1e-3, 1e-4):
        v = tie_volume_mm3(2 * rho, 4.0, 6.0)
        cyl = math.pi * rho**2 * 2.0
        assert v > cyl  # chords off the axis are longer than r_b - r_a
        assert (v - cyl) / cyl < rho**2  # and only by O(rho^2)
    # first-order correction: the chord length is (r_b - r_a) + y^2/2 (1/r_a - 1/r_b) + ...
    rho = 1e-3
    v = tie_volume_mm3(2 * rho, 4.0, 6.0)
    corr = math.pi * rho**4 / 8 * (1 / 4.0 - 1 / 6.0)
    assert v == pytest.approx(math.pi * rho**2 * 2.0 + corr, rel=1e-12)


def test_tie_volume_rejects_impossible_ties():
    with pytest.raises(ValueError):
        tie_volume_mm3(10.0, 4.0, 6.0)  # wider than the inner cylinder
    with pytest.raises(ValueError):
        tie_volume_mm3(0.8, 6.0, 4.0)


def test_polygon_factor_exact_values():
    assert polygon_factor(4) == pytest.approx(2 / math.pi, rel=1e-15)
    assert polygon_factor(6) == pytest.approx(3 * math.sqrt(3) / (2 * math.pi), rel=1e-15)
    assert polygon_factor(12) == pytest.approx(3 / math.pi, rel=1e-15)
    assert 1 - polygon_factor(10**6) < 1e-10


@pytest.mark.parametrize("r", [0.05, 0.4, 1.5, 4.0, 19.0, 94.0])
@pytest.mark.parametrize("tol", [0.001, 0.005, 0.05])
def test_segments_meet_tolerance_and_are_minimal(r, tol):
    n = segments_for_radius(r, tol)
    assert n % analytic.SEGMENT_MULTIPLE == 0 and n >= analytic.MIN_SEGMENTS
    assert sagitta_mm(r, n) <= tol
    if n > analytic.MIN_SEGMENTS:  # one step fewer would break the tolerance
        assert sagitta_mm(r, n - analytic.SEGMENT_MULTIPLE) > tol


def test_cavity_without_ties_is_the_annulus():
    d = make_design(3, ties=None)
    for c, layer in zip(cavity_analytic(d), d.layers):
        exact = math.pi * (layer.gap_outer_radius_mm**2 - layer.gap_inner_radius_mm**2) * 18.0
        assert c["analytic_mm3"] == exact == c["without_ties_mm3"]
        assert c["ties"] == 0


def test_cavity_with_ties_subtracts_every_tie():
    d = make_design(2)  # 8 per ring x 3 rings, 0.8 mm
    c = cavity_analytic(d)
    assert [x["ties"] for x in c] == [24, 24]
    v1 = tie_volume_mm3(0.8, 4.0, 6.0)
    assert c[0]["analytic_mm3"] == pytest.approx(math.pi * (36 - 16) * 18 - 24 * v1, rel=1e-15)


def test_fluid_summary_analytic_basis_and_mass():
    d = make_design(3)
    f = fluid_summary(d)
    assert f["basis"] == "analytic"
    assert "measured_mm3" not in f
    assert f["total_mm3"] == pytest.approx(sum(c["analytic_mm3"] for c in cavity_analytic(d)), rel=1e-15)
    assert f["total_ml"] == pytest.approx(f["total_mm3"] / 1000, rel=1e-15)
    # 1100 kg/m3 = 1.1 mg/mm3
    assert f["mass_g"] == pytest.approx(f["total_mm3"] * 1.1e-3, rel=1e-12)
    assert f["without_ties_mm3"] > f["analytic_mm3"]
    # the annuli alone: pi (r_b^2 - r_a^2) x the cavity span of each layer, in mm3 and in mL
    annuli = sum(math.pi * (layer.gap_outer_radius_mm ** 2 - layer.gap_inner_radius_mm ** 2) * d.cavity_span_mm
                 for layer in d.layers)
    assert f["without_ties_mm3"] == pytest.approx(annuli, rel=1e-12)
    assert f["without_ties_ml"] == pytest.approx(annuli / 1000, rel=1e-12)
    assert [row["layer"] for row in f["per_layer"]] == [1, 2, 3]


def test_analytic_module_does_not_import_manifold():
    import subprocess
    import sys

    code = "import sys, pcprint.geometry.analytic; print('manifold3d' in sys.modules, 'trimesh' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split() == ["False", "False"]
