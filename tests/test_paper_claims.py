"""The paper's statements (docs/model.md section 7) as tests - checks, not tuning targets.

Every design here uses the documented defaults (docs/model.md, tests/conftest.py) unless
a test names the paper's own model (``model.radius: lamella_mid``, :func:`_paper_model`).
Each claim runs on designs built in Python (``make_design``) and on the presets ``2layer``,
``3layer`` and ``biological`` (a preset that does not load fails the test).

Where the model under the defaults does not support a statement, the test asserts what
the model does give and the paper's statement is an ``xfail(strict=True)`` with the
numbers in its reason.

Numbers under the defaults (``model.radius: gap_mid``, for the record): 1-5 layers: -3 dB
at 1384, 1556, 1631, 1675, 1705 Hz; 3-layer over mu = 1..18 Pa s: 1989 -> 716 Hz; over
E = 1..22 MPa: 459 -> 3763 Hz; biological (30 layers): 232 Hz; biological 10 -> 60 layers
(added outward): 111 -> 271 Hz. Under the paper's model (``lamella_mid``): 945, 1164,
1270, 1336, 1383 Hz; 1953 -> 419 Hz; 291 -> 3398 Hz; 205 Hz; 97 -> 242 Hz.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from conftest import make_design
from pcprint.design import Fluid, Material
from pcprint.physics.response import respond
from pcprint.physics.sweep import respond_many


def biological_design(n=30):
    """docs/model.md section 7 / paper Table 1: 30 layers, E 1 kPa, mu 3 mPa s, walls
    0.1 um + 0.01 um a layer and gaps 1 um + 0.24 um a layer, growing linearly outward
    (30 layers: 0.1 -> 0.39 um and 1 -> 7.96 um), core radius 15 um (solid, assumed:
    lamella material), length 1 mm, E_M = 1 Pa, no ties. ``n`` adds layers outward."""
    d = make_design(
        n,
        [0.001 + 0.00024 * i for i in range(n)],
        [0.0001 + 0.00001 * i for i in range(n)],
        core_radius_mm=0.015,
        bore_diameter_mm=0.0,
        length_mm=1.0,
        end_cap_mm=0.001,
        ties=None,
        matrix_modulus_pa=1.0,
        name="biological",
    )
    return dataclasses.replace(d, lamella=Material(1000.0, 1150.0, 0.45), fluid=Fluid(0.003, 1100.0))


def _preset(name):
    """The built-in preset; a preset that fails to load fails the test (no skip)."""
    from pcprint import api

    return api.load(name)


def test_a_preset_that_does_not_load_fails_the_test_instead_of_skipping_it():
    from pcprint.errors import SpecError

    try:
        _preset("no-such-preset")
    except BaseException as exc:  # pytest.skip raises a BaseException: catch it to fail on it
        assert isinstance(exc, SpecError), f"expected SpecError, got {type(exc).__name__}"
        assert "neither a file nor a preset" in str(exc)
    else:
        pytest.fail("loading a missing preset did not raise")


def _printed(source, n_layers):
    if source == "python":
        return make_design(n_layers, name=f"{n_layers}layer")
    return _preset(f"{n_layers}layer")


def _bio(source):
    return biological_design() if source == "python" else _preset("biological")


SOURCES = ["python", "preset"]


def _with(d, *, mu=None, e=None):
    if mu is not None:
        d = dataclasses.replace(d, fluid=dataclasses.replace(d.fluid, viscosity_pa_s=mu))
    if e is not None:
        d = dataclasses.replace(d, lamella=dataclasses.replace(d.lamella, modulus_pa=e))
    return d


def _paper_model(d):
    """``d`` under the paper's lumped model: ``model.radius: lamella_mid`` (the default until
    the whole-part solve supported ``gap_mid``, docs/model-notes.md, The arbiter sample)."""
    return dataclasses.replace(d, model=dataclasses.replace(d.model, radius="lamella_mid"))


# ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("source", SOURCES)
def test_two_and_three_layer_corner_near_1_3_khz_two_layer_lower_paper_model(source):
    """The paper's own model reproduces Fig. 6: 1164 Hz and 1270 Hz; "near 1.3 kHz" read as
    within 20 %."""
    c2 = respond(_paper_model(_printed(source, 2))).corner_hz
    c3 = respond(_paper_model(_printed(source, 3))).corner_hz
    assert 0.8 * 1300 <= c2 <= 1.2 * 1300
    assert 0.8 * 1300 <= c3 <= 1.2 * 1300
    assert c2 < c3


def test_two_and_three_layer_corner_default_two_layer_lower_1_3_khz_inside_the_interval():
    """Under the default (gap_mid: 1556 and 1631 Hz, +20 % and +25 % from the measured
    ~1.3 kHz) the 2-layer part stays below the 3-layer one, and 1.3 kHz lies inside each
    part's 95 % corner interval (the resin's and the printer's spread and the model form:
    889-2662 Hz and 1163-2213 Hz), but not within 20 % of the 3-layer corner."""
    from pcprint.calibrate import uncertainty

    d2, d3 = _preset("2layer"), _preset("3layer")
    assert d2.model.radius == d3.model.radius == "gap_mid"
    c2, c3 = respond(d2).corner_hz, respond(d3).corner_hz
    assert c2 < c3
    assert c3 > 1.2 * 1300
    for d, c in ((d2, c2), (d3, c3)):
        lo, hi = uncertainty.corner_interval_hz(d, samples=1000, nominal_corner_hz=c)
        assert lo < 1300 < hi, (d.name, lo, hi)


@pytest.mark.parametrize("source", SOURCES)
def test_higher_viscosity_lowers_the_corner(source):
    base = _printed(source, 3)
    corners = [r.corner_hz for r in respond_many([_with(base, mu=m) for m in (1, 2.25, 4.5, 9, 18)])]
    assert all(c is not None for c in corners)
    assert all(a > b for a, b in zip(corners, corners[1:])), corners


@pytest.mark.parametrize("source", SOURCES)
def test_higher_modulus_raises_the_corner(source):
    base = _printed(source, 3)
    corners = [r.corner_hz for r in respond_many([_with(base, e=e) for e in (1e6, 2.75e6, 5.5e6, 11e6, 22e6)])]
    assert all(c is not None for c in corners)
    assert all(a < b for a, b in zip(corners, corners[1:])), corners


@pytest.mark.parametrize("source", SOURCES)
def test_more_layers_raise_the_corner(source):
    corners = [r.corner_hz for r in respond_many([_printed(source, n) for n in range(1, 6)])]
    assert all(a < b for a, b in zip(corners, corners[1:])), corners


@pytest.mark.parametrize("source", SOURCES)
def test_more_layers_raise_the_corner_biological(source):
    """The paper's trend on the biological design: layers added outward at the preset's
    step (10 -> 60 layers: 111 -> 271 Hz under the default gap_mid; 97 -> 242 Hz under the
    paper's lamella_mid). The old {from, to} profile re-spread the same
    span over more, thinner layers, which *lowered* it (385 -> 131 Hz)."""
    counts = (10, 20, 30, 40, 60)
    if source == "python":
        ds = [biological_design(n) for n in counts]
    else:
        from pcprint import api

        ds = [api.load("biological", overrides=[f"layers.count={n}"]) for n in counts]
        # the preset's layers are the same at every count: only new ones are added outside
        assert ds[-1].layers[:10] == ds[0].layers
    corners = [r.corner_hz for r in respond_many(ds)]
    assert all(a < b for a, b in zip(corners, corners[1:])), corners
    np.testing.assert_allclose([corners[0], corners[-1]], [110.65, 271.19], rtol=1e-3)


# ---------------------------------------------------------------------------------------
# removing ties / matrix
# ---------------------------------------------------------------------------------------
def _tie_free_difference(d, removed):
    a, b = respond(d), respond(removed)
    diff = np.abs(a.db - b.db)
    return a, b, diff


@pytest.mark.parametrize("source", SOURCES)
def test_removing_the_matrix_changes_only_the_very_low_frequency_level_biological(source):
    d = _bio(source)
    a, b, diff = _tie_free_difference(d, dataclasses.replace(d, matrix_modulus_pa=None))
    assert a.static_db is not None and b.static_db is None  # T(0): -66.5 dB vs 0 (-inf dB)
    assert np.max(diff[a.freq_hz >= 5.0]) < 0.05  # model: 0.004 dB above 5 Hz
    assert b.corner_hz == pytest.approx(a.corner_hz, rel=1e-3)


@pytest.mark.parametrize("source", SOURCES)
def test_removing_ties_changes_the_low_frequency_level_printed(source):
    """What the paper's model (lamella_mid) gives for the printed designs (0.8 mm ties): the
    static level drops from -22.7 dB (2 layers) / -27.2 dB (3 layers) to nothing, the pass
    band (above the corner) moves by less than 1 dB, and the -3 dB point by 6-8 %. Under the
    default (gap_mid) the pass band moves by up to 1.04 / 0.92 dB and the -3 dB point by 9 / 8 %
    (1556 -> 1410 Hz, 1631 -> 1501 Hz): the last two assertions hold there too, the pass
    band's 1 dB does not for 2 layers, so the paper's model is named."""
    for n in (2, 3):
        d = _paper_model(_printed(source, n))
        a, b, diff = _tie_free_difference(d, dataclasses.replace(d, ties=None))
        assert a.static_db is not None and b.static_db is None
        assert np.max(diff[a.freq_hz >= a.corner_hz]) < 1.0
        assert np.max(diff[a.freq_hz <= 10.0]) > 10.0
        assert 0.9 * a.corner_hz < b.corner_hz < a.corner_hz


@pytest.mark.xfail(
    strict=True,
    reason="paper: removing the interlamellar matrix (for a printed part: its ties) has 'no "
    "significant effect' in the functional range. Not so for the printed designs with the "
    "library's 0.8 mm ties under the defaults: the level changes by 36.4/39.6 dB at 5 Hz, "
    "27.3/27.2 dB at 10 Hz, 7.4/6.4 dB at 100 Hz and 1.1/1.0 dB at 1 kHz (2/3 layers), and "
    "the -3 dB point moves 1556 -> 1410 Hz and 1631 -> 1501 Hz (the paper's model, "
    "lamella_mid: 28.6/30.5, 20.9/20.0, 3.5/3.0, 0.6/0.5 dB; 1164 -> 1069 and 1270 -> "
    "1188 Hz). (The biological design "
    "does satisfy it: 0.004 dB above 5 Hz.)",
)
def test_paper_claim_ties_no_significant_effect_in_5hz_1khz_printed():
    for n in (2, 3):
        d = make_design(n)
        a, b, diff = _tie_free_difference(d, dataclasses.replace(d, ties=None))
        band = (a.freq_hz >= 5.0) & (a.freq_hz <= 1000.0)
        assert np.max(diff[band]) < 1.0


# ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("source", SOURCES)
def test_biological_pass_band_rises_within_5hz_to_1khz(source):
    r = respond(_bio(source))
    assert 5.0 < r.corner_hz < 1000.0  # model: 232 Hz
    band = (r.freq_hz >= 5.0) & (r.freq_hz <= 1000.0)
    db = r.db[band]
    assert np.all(np.diff(db) > 0)  # rising across the whole band
    assert db[-1] - db[0] > 20.0  # model: -33 dB at 5 Hz to -0.2 dB at 1 kHz
    assert r.db[r.freq_hz <= 5.0].max() < -20.0 and db[-1] > -1.0
