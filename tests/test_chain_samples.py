"""The first samples of the draws' corner search, placed for a whole batch at once
(``response._chain_samples``), against the same samples placed design by design from
``response._stage_samples`` (how the search placed them before, one Python call per draw):
the same values and the same samples at a lightly damped zero, for the draws of the presets,
random chains and lightly damped ones; and the corner interval's ends as that per-draw
search gave them, to ``CORNER_RTOL``."""

from __future__ import annotations

import numpy as np
import pytest
from test_stage_corners import _lightly_damped_chain, _random_chain

from pcprint import api
from pcprint.calibrate import uncertainty
from pcprint.physics import network as net_mod
from pcprint.physics import response as resp
from pcprint.physics.elements import NetworkBatch, network_elements_batch

GRID = np.array([1.0, 10.0])  # the interval's two points


def _per_design(zer: np.ndarray, rates: np.ndarray, n: int, known):
    """The first samples as the search placed them one design at a time."""
    out = []
    for d in range(zer.shape[0]):
        r = np.concatenate([zer[d], -rates[d]])
        f = resp._stage_samples(r[np.isfinite(r)], zer[d])
        f = np.concatenate([f, [max(f[0] / max(n, 1) ** 2, resp.SEARCH_FMIN_HZ)]])
        if known is not None:
            f = np.concatenate([f, known[np.isfinite(known) & (known > 0)]])
        f = np.unique(f)
        zf, zz = resp._natural(zer[d][None, :])
        light = np.isfinite(zf) & np.isfinite(zz) & (zz < net_mod.RESONANCE_ZETA_MAX) & (zz >= 0)
        out.append((f, np.isin(f, zf[light])))
    return out


def _same_samples(net: NetworkBatch, known) -> int:
    """Assert the batch's samples are the per-design ones; the count of samples at a zero."""
    zer, rates = net_mod.zeros(net), net_mod.element_rates(net)
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        f, at_zero = resp._chain_samples(zer, rates, net.n_layers, known)
        ref = _per_design(zer, rates, net.n_layers, known)
    assert f.shape == (net.n_designs, max(x.size for x, _ in ref))
    for d, (x, tag) in enumerate(ref):
        assert np.isfinite(f[d, : x.size]).all() and np.isnan(f[d, x.size:]).all()
        # np.logspace's arithmetic, row by row: equal to rounding (log10 may differ in its last bit)
        np.testing.assert_allclose(f[d, : x.size], x, rtol=1e-13, atol=0)
        np.testing.assert_array_equal(at_zero[d, : x.size], tag)
        assert not at_zero[d, x.size:].any()
    return int(at_zero.sum())


@pytest.mark.parametrize("preset", ["1layer", "3layer", "5layer", "graded", "biological"])
def test_the_draws_of_a_preset_have_the_per_draw_samples(preset):
    d = api.load(preset)
    spreads = [uncertainty.parse_uncertainty(t, d) for t in
               ("fluid.viscosity_pa_s=40%", "layers.0.gap_mm=20%", "lamella_material.modulus_pa=30%")]
    draws, _, _ = uncertainty.sample_designs(d, spreads, 60, 11)
    net = network_elements_batch(draws)
    for known in (None, GRID, resp.frequency_grid()):
        _same_samples(net, known)


def test_random_and_lightly_damped_chains_have_the_per_draw_samples():
    rng = np.random.default_rng(5)
    at_zero = 0
    for n in (1, 2, 3, 7, 15):
        for make in (_random_chain, _lightly_damped_chain):
            net = make(n, rng)
            at_zero += _same_samples(net, GRID)
    assert at_zero > 0  # some chains have a lightly damped zero: the tags are compared, not all False


def test_a_repeated_sample_keeps_its_tag_wherever_the_tagged_copy_sits():
    f = np.array([[3.0, 1.0, 2.0, 1.0, np.nan], [5.0, 5.0, 4.0, np.nan, 4.0]])
    tag = np.array([[False, False, False, True, False], [False, True, False, False, False]])
    values, tagged = resp._unique_rows(f, tag)
    np.testing.assert_array_equal(values, [[1.0, 2.0, 3.0], [4.0, 5.0, np.nan]])
    np.testing.assert_array_equal(tagged, [[True, False, False], [False, True, False]])


def test_a_batch_of_draws_has_the_corners_of_each_draw_alone():
    d = api.load("3layer")
    spreads, _ = uncertainty.robust_spreads(d)
    draws, _, _ = uncertainty.sample_designs(d, spreads, 80, 3)
    net = network_elements_batch(draws)
    batch = resp.chain_corners(net, GRID)
    assert np.isfinite(batch).all()
    np.testing.assert_array_equal(batch, [resp.chain_corners(net.take([i]), GRID)[0] for i in range(len(draws))])


#: the interval (400 draws, seed 5) as the per-draw search gave it: [total, resin, printer] ends,
#: under model.radius: lamella_mid
PER_DRAW_ENDS = {
    "3layer": [[854.337320450506, 1846.5745279967025], [856.178870551047, 1846.5745279967025],
               [1229.2005324982301, 1307.2540071756778]],
    "5layer": [[932.5852665220789, 1883.2600049394846], [932.5852665220789, 1883.2600049394846],
               [1351.7152144772786, 1420.0542746130327]],
    "graded": [[940.0101272632327, 1877.2734838251104], [940.0101272632327, 1874.5182298630746],
               [1318.156475283317, 1385.1555248987756]],
}


@pytest.mark.parametrize("preset", sorted(PER_DRAW_ENDS))
def test_the_interval_has_the_per_draw_searchs_ends(preset):
    # the ends were recorded under the paper's radius (lamella_mid)
    ci = uncertainty._corner_interval(api.load(preset, ["model.radius=lamella_mid"], mesh=False), samples=400, seed=5)
    got = [ci["corner_hz_ci95"], ci["parts"]["resin"]["corner_hz_ci95"], ci["parts"]["printer"]["corner_hz_ci95"]]
    np.testing.assert_allclose(got, PER_DRAW_ENDS[preset], rtol=4 * resp.CORNER_RTOL, atol=0)
    assert ci["used"] == 400 and ci["dropped"] == 0
