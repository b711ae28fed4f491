"""A whole-part solve that can be told to stop (``should_stop``): asked before each mesh,
before every chunk of a mesh's assembly (one form on one region's elements) and before every
frequency's sparse LU, it raises :class:`pcprint.continuum.study.Stopped` within one LU or
one chunk, and a study in this process passes the stop on rather than reporting it as a
failed solve."""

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


def counted_chunks(monkeypatch) -> list[int]:
    """One entry per chunk of an assembly finished (in this process)."""
    done: list[int] = []
    real = sec._asm

    def asm(should_stop, form, *bases):
        out = real(should_stop, form, *bases)
        done.append(1)
        return out

    monkeypatch.setattr(sec, "_asm", asm)
    return done


def stop_when(condition) -> tuple[list[int], object]:
    """A should_stop that answers true once ``condition()`` holds; the asks are counted."""
    asks: list[int] = []

    def should_stop() -> bool:
        asks.append(1)
        return bool(condition())

    return asks, should_stop


def test_a_solve_told_to_stop_raises_before_its_next_lu(monkeypatch):
    lus = counted_lus(monkeypatch)
    asks, should_stop = stop_when(lambda: len(lus) >= 3)
    with pytest.raises(study.Stopped):
        whole.solve_whole(api.load("1layer", [], mesh=False), refine=0, should_stop=should_stop)
    assert len(lus) == 3  # the stop came at the ask after the third LU: no LU after it


def test_the_point_load_stops_too(monkeypatch):
    lus = counted_lus(monkeypatch)
    asks, should_stop = stop_when(lambda: len(lus) >= 1)
    with pytest.raises(study.Stopped):
        whole.solve_whole(api.load("1layer", [], mesh=False), load="point", refine=0, should_stop=should_stop)
    assert len(lus) == 1


def test_a_stop_during_the_assembly_is_honoured_before_it_completes(monkeypatch):
    """The 5-layer part's mesh assembly (one level's: 1.4 s at level 1 on a loaded machine)
    is made of chunks, one form on one region's elements, and the stop is asked before each:
    a stop raised half way through is honoured at once, the chunks after it not assembled,
    no LU made. The chunks are the assembly's own sums, so asking changes no byte of it."""
    design = api.load("5layer", [], mesh=False)
    section = whole.design_section(design, 0)
    plain = sec.assemble_parts(section)
    chunks = counted_chunks(monkeypatch)
    asked = sec.assemble_parts(section, should_stop=lambda: False)
    total = len(chunks)
    assert total > 40  # 11 regions, four or five forms each, and the gaps' pressure
    for a, b in [(plain.M, asked.M), *zip(plain.K, asked.K), *zip(plain.C, asked.C), *zip(plain.D, asked.D)]:
        assert a.shape == b.shape and (a.indptr.tobytes(), a.indices.tobytes(), a.data.tobytes()) == (
            b.indptr.tobytes(), b.indices.tobytes(), b.data.tobytes())
    assert plain.Wp.tobytes() == asked.Wp.tobytes()
    lus = counted_lus(monkeypatch)
    del chunks[:]
    asks, should_stop = stop_when(lambda: len(chunks) >= total // 2)
    with pytest.raises(study.Stopped):
        whole.solve_whole(design, refine=0, should_stop=should_stop)
    assert len(chunks) == total // 2 and not lus  # stopped before the next chunk, half way through


def test_a_study_in_this_process_passes_the_stop_on():
    d = api.load("1layer", [], mesh=False)
    # not "solve 1 of 1: Stopped" (a failed solve): the stop itself, before any mesh
    with pytest.raises(study.Stopped):
        api.respond_whole([d], refine=0, workers=0, should_stop=lambda: True)
    # the hook is asked in this process: a study on worker processes cannot take it
    with pytest.raises(ValueError, match="should_stop is asked in this process"):
        api.respond_whole([d], refine=0, workers=1, should_stop=lambda: False)
