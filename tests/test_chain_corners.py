"""The -3 dB point of T without poles (``response.chain_corners``), which the report's corner
interval (every Monte Carlo draw) and the trust region's alternatives use, against the corner
of the full response (its samples placed from the poles): the same crossing to ``CORNER_RTOL``
for every preset and its alternatives, random chains, lightly damped ones and a batch of
draws; the report's extras solve no eigenvalue problem; a 1000-layer report answers in a
subprocess, and too many draws are refused before anything runs (docs/model-notes.md, Work
bounds)."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from test_stage_corners import _lightly_damped_chain, _random_chain

from pcprint import api
from pcprint.calibrate import uncertainty
from pcprint.errors import SpecError
from pcprint.physics import DRAW_SEARCH_SAMPLES, MAX_DRAW_CELLS, check_draws
from pcprint.physics import network as net_mod
from pcprint.physics import response as resp
from pcprint.physics import trust
from pcprint.physics.elements import NetworkBatch, network_elements_batch

RTOL = resp.CORNER_RTOL  # both sides bisect to it, so they agree to it
PRESETS = sorted(p.stem for p in (Path(__file__).resolve().parent.parent / "presets").glob("*.yaml"))
GRIDS = (None, np.array([1.0, 10.0]))  # the response's default grid; the interval's two points


def _with_poles(net: NetworkBatch, f) -> np.ndarray:
    """The corner of the full response (poles, zeros and resonance windows place its samples)."""
    f = resp.frequency_grid() if f is None else f
    out = resp._evaluate(net, f, ["x"] * net.n_designs)
    return np.array([np.nan if r.corner_hz is None else r.corner_hz for r in out])


def _same(got, ref) -> None:
    got, ref = np.asarray(got, float), np.asarray(ref, float)
    assert np.array_equal(np.isnan(got), np.isnan(ref)), (got, ref)
    ok = ~np.isnan(ref)
    np.testing.assert_allclose(got[ok], ref[ok], rtol=RTOL, atol=0)


def _alternatives(d):
    """The design and the trust region's four alternatives (trust.assess)."""
    m = d.model
    kws = ({"radius": "lamella_mid" if m.radius == "gap_mid" else "gap_mid"},
           {"lamella_bending": not m.lamella_bending},
           {"mechanical_length": "part" if m.mechanical_length == "cavity_span" else "cavity_span"},
           {"squeeze_film": "open-ends" if m.squeeze_film == "sealed-ends" else "sealed-ends"})
    return [d] + [replace(d, model=replace(m, **kw)) for kw in kws]


@pytest.mark.parametrize("name", PRESETS)
def test_every_preset_and_its_trust_alternatives_have_the_corner_with_poles(name):
    nets = [network_elements_batch([a]) for a in _alternatives(api.load(name))]
    for f in GRIDS:
        for net in nets:
            _same(resp.chain_corners(net, f), _with_poles(net, f))


def test_random_chains_of_1_to_60_layers_have_the_corner_with_poles():
    rng = np.random.default_rng(20261218)
    found = 0
    for n in range(1, 61):
        net = _random_chain(n, rng)
        ref = _with_poles(net, None)
        _same(resp.chain_corners(net, resp.frequency_grid()), ref)
        found += int(np.isfinite(ref).sum())
    assert found >= 20  # most have a corner: the comparison is not of NaNs


def test_lightly_damped_random_chains_have_the_corner_with_poles():
    rng = np.random.default_rng(7)
    for n in range(1, 41):
        net = _lightly_damped_chain(n, rng)
        _same(resp.chain_corners(net, resp.frequency_grid()), _with_poles(net, None))


def test_a_batch_of_draws_is_each_draw_alone_and_the_corner_with_poles():
    d = api.load("3layer", overrides=["layers.count=40"])
    spreads, _ = uncertainty.robust_spreads(d)
    draws, _, _ = uncertainty.sample_designs(d, spreads, 40, 3)
    net = network_elements_batch(draws)
    f = np.array([1.0, 10.0])
    batch = resp.chain_corners(net, f)
    assert np.isfinite(batch).sum() >= 30
    np.testing.assert_array_equal(batch, [resp.chain_corners(net.take([i]), f)[0] for i in range(len(draws))])
    _same(batch, _with_poles(net, f))


def test_the_monte_carlo_corners_are_those_of_the_full_responses():
    d = api.load("3layer")
    spreads = [uncertainty.parse_uncertainty("fluid.viscosity_pa_s=30%", d),
               uncertainty.parse_uncertainty("layers.0.gap_mm=10%", d)]
    grid = resp.frequency_grid(1.0, 1e5, 50)
    u = uncertainty.monte_carlo(d, spreads, grid, samples=60, seed=1)
    draws, _, _ = uncertainty.sample_designs(d, spreads, 60, 1)
    full = resp.respond_batch(draws, grid)
    _same(u.corners, [np.nan if r.corner_hz is None else r.corner_hz for r in full])
    np.testing.assert_allclose(u.static_db, [r.static_db for r in full], rtol=1e-12)
    ref_db = np.array([r.db for r in full])
    np.testing.assert_allclose(np.percentile(ref_db, [2.5, 97.5], axis=0), [u.db_lo, u.db_hi], rtol=1e-12)


def test_the_reports_extras_solve_no_eigenvalue_problem(monkeypatch):
    """The trust region's alternatives and the corner interval's draws: corners only."""
    d = api.load("3layer")
    base = api.respond(d).corner_hz

    def no_poles(*_a, **_k):
        raise AssertionError("an eigenvalue problem")

    monkeypatch.setattr(net_mod, "poles", no_poles)
    verdict = trust.assess(d, corner_hz=base)
    assert all(verdict["checks"][k]["corner_shift"] is not None
               for k in ("thin_film", "membrane", "long_cylinder", "sealed_ends"))
    ci = uncertainty.corner_interval(d, nominal_corner_hz=base)["corner_hz_ci95"]
    assert ci[0] < base < ci[1]


def _pcprint(args, cwd, timeout=120):
    return subprocess.run([sys.executable, "-m", "pcprint", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=timeout)


@pytest.mark.slow
def test_a_1000_layer_report_answers(tmp_path):
    """The whole ``response --json`` report of a 1000-layer spec (poles, stage corners, trust
    alternatives, the 400-draw interval): seconds, where the draws' poles took hours."""
    # too large to print, its viscosity not its resin's: no stated interval (a reason instead);
    # the 400 draws are --uncertainty's Monte Carlo run, the same batched corner search
    res = _pcprint(["response", "3layer", "--set", "layers.count=1000", "--set", "fluid.viscosity_pa_s=10",
                    "--uncertainty", "fluid.viscosity_pa_s=20%", "--samples", "400", "--json"], tmp_path, timeout=300)
    assert res.returncode == 0, res.stderr
    (rep,) = json.loads(res.stdout)
    r = rep["response"]
    assert math.isfinite(r["corner_hz"]) and r["corner_hz"] > 0
    assert len(r["stage_corner_hz"]) == 1000
    assert r["corner_interval"]["corner_hz_ci95"] is None and r["corner_interval"]["reason"]
    u = r["uncertainty"]
    assert u["used"] == 400 and u["corner_hz_ci95"][0] < r["corner_hz"] < u["corner_hz_ci95"][1]
    assert rep["trust"]["checks"]["sealed_ends"]["corner_shift"] is not None


def test_too_many_draws_are_refused_before_anything_runs(tmp_path):
    res = _pcprint(["response", "3layer", "--set", "layers.count=1000", "--uncertainty", "fluid.viscosity_pa_s=20%",
                    "--samples", "2000", "--json"], tmp_path, timeout=60)
    assert res.returncode == 2
    assert res.stdout == ""
    (line,) = res.stderr.splitlines()
    assert line == (
        "Error: preset 3layer:19:9: layers: 2000 Monte Carlo draws of 1000 layers: their curves and -3 dB searches need "
        "~1.8e+09 network cells (at most 5e+08: fewer --samples, fewer --points or fewer layers; see "
        "docs/model-notes.md, Work bounds)")


def test_the_draws_bound_counts_layers_points_and_draws():
    d = api.load("3layer", overrides=["layers.count=100"])
    assert check_draws(d, 1000, 421) == 1000 * 100 * (421 + DRAW_SEARCH_SAMPLES)
    n = MAX_DRAW_CELLS // (100 * (2 + DRAW_SEARCH_SAMPLES))
    check_draws(d, n, 2)
    with pytest.raises(SpecError, match="Monte Carlo draws of 100 layers"):
        check_draws(d, n + 1, 2)


def test_a_peak_just_above_the_level_between_grid_samples_is_found():
    """A draw of the 200-layer design whose |T| peaks at 0.7098, just above the level, over a
    band ~5 % wide (between two of 24 samples a decade): the pole-free search refines every
    local maximum above 0.8 of the level and finds the crossing; no frequency below it reaches
    the level (dense check), and it is a crossing (below, then at the level)."""
    # under the paper's radius (lamella_mid), where this draw was found
    d = api.load("3layer", overrides=["layers.count=200", "layers.gap_mm=2", "layers.wall_mm=1", "model.radius=lamella_mid"])
    spreads, _ = uncertainty.robust_spreads(d)
    draws, _, _ = uncertainty.sample_designs(d, spreads, 107, 0)
    one = network_elements_batch([draws[106]])
    (c,) = resp.chain_corners(one, np.array([1.0, 10.0]))
    assert 3000 < c < 4000
    lo, hi = np.abs(net_mod.transmittance(one, np.array([c * (1 - 2 * RTOL), c * (1 + 2 * RTOL)]))[0])
    assert lo < resp.LEVEL <= hi
    dense = np.logspace(-1, math.log10(c * (1 - 2 * RTOL)), 40001)
    m = np.abs(net_mod.transmittance(one, dense)[0])
    assert m.max() < resp.LEVEL
    assert np.abs(net_mod.transmittance(one, np.logspace(3, 5, 20001))[0]).max() < 0.711  # a shallow peak
