"""The -3 dB search: the corner is a property of the design, not of
the grid - found below or above the grid, on narrow resonances, and None only when |T|
never reaches the level."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import make_design
from pcprint import api
from pcprint.design import Fluid, Material
from pcprint.physics import network as net_mod
from pcprint.physics.elements import network_elements
from pcprint.physics.response import LEVEL, frequency_grid, respond
from test_physics import designs

pos = dict(allow_nan=False, allow_infinity=False)


def test_corner_below_the_grid_is_found():
    """Issue 10: static level -11.5 dB, so the curve must cross; it does at 0.028917 Hz,
    below the default grid (from 0.1 Hz), where pcprint used to report null. Under the paper's
    radius (lamella_mid), where it was found."""
    d = make_design(3, 0.3)
    d = dataclasses.replace(d, lamella=Material(1e5, 1150.0, 0.45), fluid=Fluid(50.0, 1100.0),
                            model=dataclasses.replace(d.model, radius="lamella_mid"))
    r = respond(d)
    assert r.static_db == pytest.approx(-11.49, abs=0.01)
    assert r.corner_hz == pytest.approx(0.028917, rel=1e-4)
    assert r.corner_hz < r.freq_hz[0]
    assert abs(r.at([r.corner_hz])[0]) == pytest.approx(LEVEL, rel=1e-8)


@pytest.mark.parametrize("override", ["lamella_material.modulus_pa=1", "fluid.viscosity_pa_s=1e6"])
def test_corner_below_the_grid_from_the_cli(override):
    import json

    from click.testing import CliRunner

    from pcprint.cli import main

    res = CliRunner().invoke(main, ["response", "3layer", "--set", override, "--json"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    rep = out[0] if isinstance(out, list) else out
    corner = rep["response"]["corner_hz"]
    assert corner is not None and corner < 0.1  # below the default grid
    d = api.load("3layer", overrides=[override])
    assert abs(respond(d).at([corner])[0]) == pytest.approx(LEVEL, rel=1e-8)


def test_narrow_resonance_is_not_stepped_over():
    """3layer with 1 mPa s: the first crossing is 1072 Hz, on a pole with zeta = 0.0012,
    narrower than the 60-per-decade grid (it used to report 2027 Hz). Under the paper's radius
    (lamella_mid), where it was found."""
    r = respond(api.load("3layer", overrides=["fluid.viscosity_pa_s=1e-3", "model.radius=lamella_mid"]))
    assert r.corner_hz == pytest.approx(1072, abs=1.0)
    near = [x for x in r.resonances if abs(x["f_n_hz"] / r.corner_hz - 1) < 0.01]
    assert near and near[0]["zeta"] == pytest.approx(0.0012, abs=0.0002)
    assert abs(r.at([r.corner_hz])[0]) == pytest.approx(LEVEL, rel=1e-5)  # steep: d ln|T| / d ln f ~ 1/zeta
    f = _dense_below(r, r.corner_hz)
    assert np.all(np.abs(r.at(f)) < LEVEL)


def test_peak_is_never_below_the_corner_at_vanishing_viscosity():
    """At 1e-9 Pa s the report gave a +44.6 dB peak at 912 Hz, below its own corner."""
    r = respond(api.load("3layer", overrides=["fluid.viscosity_pa_s=1e-9"]))
    assert r.peak_db > 40
    assert r.corner_hz <= r.peak_hz


def _dense_below(r, corner):
    """A dense grid below ``corner``: 400 per decade over 8 decades, plus +-10 zeta
    around every resonance, all strictly below it."""
    f = np.logspace(math.log10(corner) - 8, math.log10(corner), 3201)[:-1]
    extra = [fr["f_n_hz"] * (1 + fr["zeta"] * np.linspace(-10, 10, 401)) for fr in r.resonances]
    f = np.concatenate([f, *extra]) if extra else f
    return np.sort(f[(f > 0) & (f < corner * (1 - 1e-8))])


@st.composite
def any_designs(draw):
    d = draw(designs())
    mu = 10.0 ** draw(st.floats(-9.0, 3.0, **pos))  # down to vanishing viscosity: sharp modes
    return dataclasses.replace(d, fluid=Fluid(mu, 1100.0))


@settings(max_examples=40, deadline=None)
@given(any_designs())
def test_no_frequency_below_the_corner_reaches_the_level(d):
    """Property: nothing below the reported corner has |T| >= 1/sqrt(2) on a
    dense grid; no corner only when |T| stays below everywhere (or passes at f = 0); the
    peak is never below the corner unless it is itself below -3 dB."""
    r = respond(d)
    if r.corner_hz is not None:
        assert r.static_magnitude < LEVEL
        f = _dense_below(r, r.corner_hz)
        assert np.all(np.abs(r.at(f)) < LEVEL), f[np.abs(r.at(f)) >= LEVEL][:3]
        # reached at the corner, to the search's tolerance in frequency (CORNER_RTOL)
        assert abs(r.at([r.corner_hz * (1 + 2e-9)])[0]) >= LEVEL * (1 - 1e-9)
        if r.peak_db is not None and r.peak_magnitude >= LEVEL:
            assert r.peak_hz >= r.corner_hz * (1 - 1e-9)
    elif r.static_magnitude < LEVEL:
        roots = np.concatenate([r.poles_rad_s, net_mod.zeros(r.network.batch)[0]])
        wn = np.abs(roots[np.isfinite(roots)]) / (2 * math.pi)
        wn = wn[wn > 0]
        lo, hi = (wn.min() / 1e3, wn.max() * 1e3) if wn.size else (1e-3, 1e9)
        f = np.logspace(math.log10(lo), math.log10(hi), 4001)
        assert np.all(np.abs(r.at(f)) < LEVEL)
        assert r.peak_magnitude < LEVEL


@settings(max_examples=15, deadline=None)
@given(designs(), st.floats(-3.0, 3.0, **pos), st.integers(2, 400))
def test_corner_does_not_depend_on_the_grid(d, shift, points):
    a = respond(d)
    b = respond(d, frequency_grid(10.0**shift, 10.0 ** (shift + 2), points))
    if a.corner_hz is None:
        assert b.corner_hz is None
    else:
        assert b.corner_hz == pytest.approx(a.corner_hz, rel=1e-8)


@settings(max_examples=25, deadline=None)
@given(designs())
def test_poles_and_zeros_give_the_magnitude(d):
    """T = C prod(s - z) / prod(s - p): the zeros (roots of the series branches, by the
    chain's structure) and the poles (held network) account for all of |T|."""
    r = respond(d)
    z = net_mod.zeros(r.network.batch)[0]
    z = z[np.isfinite(z)]
    p = r.poles_rad_s
    f = frequency_grid(1e-2, 1e7, 60)
    s = 2j * math.pi * f
    with np.errstate(divide="ignore"):
        ratio = r.at(f) * np.prod(s[:, None] - p[None, :], axis=1) / np.prod(s[:, None] - z[None, :], axis=1)
    ok = np.isfinite(ratio) & (np.abs(r.at(f)) > 1e-250)
    c = ratio[ok]
    np.testing.assert_allclose(c, c[len(c) // 2], rtol=1e-5)


def test_stage_corners_are_each_stages_own_first_crossing():
    """Issue 10: stage_corner_hz gave 983, 6.2, 7.0 Hz for 3layer (a K/(2 pi B) scale);
    each stage's own first crossing is 1384, 185, 53 Hz under the default gap_mid (945, 162,
    43 Hz under lamella_mid). Stage 1 is the 1-layer part."""
    r = respond(api.load("3layer"))
    sc = r.report_sections()["response"]["stage_corner_hz"]
    np.testing.assert_allclose(sc, [1384.00, 184.54, 52.89], rtol=1e-3)
    assert sc[0] == pytest.approx(respond(api.load("1layer")).corner_hz, rel=1e-8)
    net = network_elements(api.load("3layer")).batch
    for i, c in enumerate(sc):
        f = np.concatenate([np.logspace(math.log10(c) - 6, math.log10(c), 2001)[:-1], [c]])
        _, stages = net_mod.transmittance(net, f, stages=True)
        m = np.abs(stages[0, i])
        assert np.all(m[:-1] < LEVEL) and m[-1] == pytest.approx(LEVEL, rel=1e-8)
