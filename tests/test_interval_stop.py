"""A Monte Carlo run that can be told to stop: asked between batches of draws, it stops
within one batch (:class:`pcprint.calibrate.uncertainty.Stopped`), remembers nothing, and
the batches never change its numbers (each draw is evaluated on its own)."""

from __future__ import annotations

import numpy as np
import pytest

from pcprint import api
from pcprint.calibrate import uncertainty as U


@pytest.fixture(scope="module")
def d5():
    return api.load("5layer", ["layers.0.gap_mm=1.55"], mesh=False)


def same(a: dict, b: dict) -> None:
    assert a.keys() == b.keys()
    for k in a:
        if isinstance(a[k], np.ndarray):
            np.testing.assert_array_equal(a[k], b[k])
        else:
            assert a[k] == b[k], k


def test_the_batches_do_not_change_the_draws_numbers(d5, monkeypatch):
    spreads, _ = U.robust_spreads(d5)
    plain = vars(U.monte_carlo(d5, spreads, samples=600, seed=4))
    asked = []
    # a hook that never stops: batches of STOP_CHUNK (not CHUNK), the same numbers exactly
    same(plain, vars(U.monte_carlo(d5, spreads, samples=600, seed=4, should_stop=lambda: asked.append(1) and False)))
    assert len(asked) == 2 * (600 // U.STOP_CHUNK + 1)  # between batches, made and evaluated
    # batches of 7 draws (the last one short), and one batch of all of them
    monkeypatch.setattr(U, "STOP_CHUNK", 7)
    same(plain, vars(U.monte_carlo(d5, spreads, samples=600, seed=4, should_stop=lambda: False)))
    monkeypatch.setattr(U, "CHUNK", 600)
    same(plain, vars(U.monte_carlo(d5, spreads, samples=600, seed=4)))


def test_the_interval_with_a_hook_is_the_one_without(d5, monkeypatch):
    monkeypatch.setattr(U, "_INTERVALS", {})
    plain = U._corner_interval(d5, samples=500, seed=2)
    monkeypatch.setattr(U, "STOP_CHUNK", 33)
    assert U._corner_interval(d5, samples=500, seed=2, should_stop=lambda: False) == plain
    assert U.corner_interval(d5, samples=500, seed=2, should_stop=lambda: False) == U.with_model_form(plain, d5)


# 4000 draws are made in 16 batches: the 18th ask comes before the second batch is evaluated
@pytest.mark.parametrize("after, made_first", [(1, []), (3, []), (18, [4000])])
def test_a_run_told_to_stop_stops_within_a_batch_and_is_not_remembered(d5, monkeypatch, after, made_first):
    monkeypatch.setattr(U, "_INTERVALS", {})
    made = []
    real = U.sample_designs

    def counting(*a, **kw):
        out = real(*a, **kw)
        made.append(len(out[0]))
        return out

    monkeypatch.setattr(U, "sample_designs", counting)
    asked = []

    def stop():
        asked.append(1)
        return len(asked) >= after

    with pytest.raises(U.Stopped):
        U.corner_interval(d5, samples=4000, seed=0, should_stop=stop)
    assert len(asked) == after  # no work after the answer that said stop
    assert made == made_first  # stopped while the draws were made, or while they were evaluated
    assert U._INTERVALS == {}
    # asked again without the hook, the interval is drawn (and then remembered)
    assert U.corner_interval(d5, samples=400, seed=0)["corner_hz_ci95"] is not None
    assert len(U._INTERVALS) == 1
