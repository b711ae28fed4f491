"""A whole-part solve that can be told to stop (``should_stop``): asked before each mesh
and before every frequency's sparse LU, it raises :class:`pcprint.continuum.study.Stopped`
within one LU, and a study in this process passes the stop on rather than reporting it
as a failed solve."""

from __future__ import annotations

import pytest

pytest.importorskip("skfem")

from pcprint import api  # noqa: E402
from pcprint.continuum import section as sec, study, whole  # noqa: E402


def counted_lus(monkeypatch) -> list[int]:
    """One entry per frequency's LU a ModeSolver finished (in this process)."""
    done: list[int] = []
    real = sec.ModeSolver.__call__

    def call(self, omega, **kw):
        out = real(self, omega, **kw)
        done.append(1)
        return out

    monkeypatch.setattr(sec.ModeSolver, "__call__", call)
    return done


def stop_after(n: int) -> tuple[list[int], object]:
    asks: list[int] = []

    def should_stop() -> bool:
        asks.append(1)
        return len(asks) > n

    return asks, should_stop


def test_a_solve_told_to_stop_raises_before_its_next_lu(monkeypatch):
    lus = counted_lus(monkeypatch)
    asks, should_stop = stop_after(5)  # the mesh, the level, then three frequencies
    with pytest.raises(study.Stopped):
        whole.solve_whole(api.load("1layer", [], mesh=False), refine=0, should_stop=should_stop)
    assert len(asks) == 6 and len(lus) == 3  # the stop came at the sixth ask: no LU after it


def test_the_point_load_stops_too(monkeypatch):
    lus = counted_lus(monkeypatch)
    asks, should_stop = stop_after(4)  # the mesh, the level, the first mode's assembly, one frequency
    with pytest.raises(study.Stopped):
        whole.solve_whole(api.load("1layer", [], mesh=False), load="point", refine=0, should_stop=should_stop)
    assert len(asks) == 5 and len(lus) == 1


def test_a_study_in_this_process_passes_the_stop_on():
    d = api.load("1layer", [], mesh=False)
    # not "solve 1 of 1: Stopped" (a failed solve): the stop itself, before any mesh
    with pytest.raises(study.Stopped):
        api.respond_whole([d], refine=0, workers=0, should_stop=lambda: True)
    # the hook is asked in this process: a study on worker processes cannot take it
    with pytest.raises(ValueError, match="should_stop is asked in this process"):
        api.respond_whole([d], refine=0, workers=1, should_stop=lambda: False)
