"""Sealed-end squeeze film: the gap's Reynolds equation with no
flux through the end caps, against an independent finite-difference solve."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import make_design
from pcprint import api
from pcprint.design import ModelOptions
from pcprint.physics.elements import network_elements, sealed_ends_factor
from pcprint.physics.response import respond

pos = dict(allow_nan=False, allow_infinity=False)


def fd_factor(R, L, z0, z1, n=4001):
    """Finite differences on the separated Reynolds equation q'' - k^2 q = -sin(m z),
    q'(z0) = q'(z1) = 0 (ghost nodes), second order; the same projection on the mode by
    Simpson's rule; over the open-ends value L / (2 (k^2 + m^2))."""
    from scipy.linalg import solve_banded

    k, m = 2.0 / R, math.pi / L
    z = np.linspace(z0, z1, n)
    h = z[1] - z[0]
    main = np.full(n, -2.0 / h**2 - k * k)
    up = np.full(n - 1, 1.0 / h**2)
    lo = np.full(n - 1, 1.0 / h**2)
    up[0] = 2.0 / h**2  # ghost node: q_{-1} = q_1
    lo[-1] = 2.0 / h**2
    ab = np.zeros((3, n))
    ab[0, 1:], ab[1], ab[2, :-1] = up, main, lo
    q = solve_banded((1, 1), ab, -np.sin(m * z))
    f = q * np.sin(m * z)
    simpson = h / 3 * (f[0] + f[-1] + 4 * f[1:-1:2].sum() + 2 * f[2:-1:2].sum())
    return simpson / (0.5 * L / (k * k + m * m))


@settings(max_examples=30, deadline=None)
@given(st.floats(1e-3, 30e-3, **pos), st.floats(5e-3, 40e-3, **pos), st.floats(0.0, 0.2, **pos),
       st.floats(0.0, 0.2, **pos))
def test_sealed_ends_factor_equals_a_finite_difference_solve(R, L, a, b):
    z0, z1 = a * L, (1 - b) * L
    assert sealed_ends_factor(R, L, z0, z1) == pytest.approx(fd_factor(R, L, z0, z1), rel=1e-5)


def test_sealed_ends_factor_limits():
    L = 20e-3
    # the whole span sealed: sealing only adds resistance; a thin, long annulus (R << L)
    # drains round the circumference, so the ends stop mattering
    for R in (1e-3, 5e-3, 20e-3, 100e-3):
        assert sealed_ends_factor(R, L, 0.0, L) > 1.0
    assert sealed_ends_factor(1e-5, L, 0.0, L) == pytest.approx(1.0, rel=1e-3)
    # a wide, short annulus (R >> L) drains only axially: sealed, nothing can leave;
    # the pressure grows as (R/L)^2 (circumferential path)
    f1, f2 = sealed_ends_factor(1.0, L, 0.0, L), sealed_ends_factor(2.0, L, 0.0, L)
    assert f2 / f1 == pytest.approx(4.0, rel=1e-2)
    # never overflows (k (z1 - z0) huge: a biological gap of 1 um radius in 1 mm)
    assert math.isfinite(sealed_ends_factor(1e-7, 1e-3, 0.0, 1e-3))


def test_open_ends_is_model_md_and_sealed_scales_only_b():
    # at the lamella mid-surface radius: the paper's convention (lamella_mid)
    d = make_design(3, model=ModelOptions(radius="lamella_mid"))
    a = network_elements(d).layers()
    b = network_elements(make_design(3, model=ModelOptions(squeeze_film="sealed-ends", radius="lamella_mid"))).layers()
    for la, lb, layer in zip(a, b, d.layers):
        assert la["B_sealed_over_open"] == 1.0
        r = layer.lamella_mid_radius_mm * 1e-3
        want = sealed_ends_factor(r, 20e-3, d.end_cap_mm * 1e-3, (d.length_mm - d.end_cap_mm) * 1e-3)
        assert lb["B"] == pytest.approx(la["B"] * want, rel=1e-12)
        assert lb["B_sealed_over_open"] == pytest.approx(want, rel=1e-12)
        for key in ("K_L", "K_M", "M"):
            assert lb[key] == la[key]


@pytest.mark.parametrize("radius, rows", [
    ("gap_mid", (("2layer", 1.090, 1.280, 0.044), ("3layer", 1.090, 1.577, 0.054), ("5layer", 1.090, 2.477, 0.070))),
    ("lamella_mid", (("2layer", 1.171, 1.415, 0.125), ("3layer", 1.171, 1.765, 0.142),
                     ("5layer", 1.171, 2.765, 0.169))),
])
def test_sealed_ends_effect_on_the_printed_presets(radius, rows):
    """Sealed resistance 9-17 % higher for the inner gap and 1.3-2.8x for the outer ones;
    the printed corners 4-7 % lower under the default gap_mid, 12-17 % under lamella_mid
    (the table in docs/model-notes.md, Sealed ends)."""
    for name, inner, outer, drop in rows:
        d = api.load(name, overrides=["model.squeeze_film=sealed-ends", f"model.radius={radius}"])
        la = network_elements(d).layers()
        assert la[0]["B_sealed_over_open"] == pytest.approx(inner, abs=2e-3)
        assert la[-1]["B_sealed_over_open"] == pytest.approx(outer, abs=2e-3)
        c_open = respond(api.load(name, overrides=[f"model.radius={radius}"])).corner_hz
        assert 1 - respond(d).corner_hz / c_open == pytest.approx(drop, abs=2e-3)
        assert respond(d).report_sections()["model"]["squeeze_film"] == "sealed-ends"
