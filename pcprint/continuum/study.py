"""Many continuum solves at once, on Dask (docs/model-notes.md, "Studies on Dask").

A study is one picklable function (a module-level function: Dask ships it to the workers by
reference) and a list of argument tuples; :func:`run` returns ``[fn(*a, **kwargs) for a in
args]``, the same list a serial loop gives, in the same order, whatever order the workers
finish in. Each solve is a separate task with no shared state, so the numbers are the
serial run's exactly (each worker runs the same code on the same inputs; no reduction
across tasks is reordered).

Where the solves run:

* ``workers=0``: in this process, one after the other (the serial reference; no Dask);
* ``workers=N`` (default: the machine's cores, at most one per solve): a local Dask cluster
  of N worker processes, one thread each (``distributed.LocalCluster(processes=True)``;
  every solve holds the GIL in scipy's sparse solvers, so threads would not help), started
  for the study and closed after it;
* ``scheduler="tcp://host:8786"``: an existing Dask cluster; its workers must have the same
  pcprint (and scikit-fem) installed. The cluster is not closed.

Progress: ``on_progress(done, total)`` after every finished solve (the CLI prints a counter
on stderr, silent under ``-q``). A solve that fails stops the study: a pcprint error keeps
its message and exit code, prefixed with the solve's number; any other error is an
internal error of that solve (exit 4 from the CLI). Dask (``pip install "pcprint[fe]"``) is
imported only when a study runs on it.
"""

from __future__ import annotations

import importlib
import importlib.util
import logging
import os
import pickle
import uuid
from dataclasses import dataclass
from typing import Any, Callable, Sequence

from pcprint.errors import PcprintError, SpecError, require

#: seconds to wait for an existing scheduler to answer (``--scheduler``)
CONNECT_TIMEOUT_S = 10.0
#: the most local worker processes a study starts
MAX_WORKERS = 64
SCHEDULER_EXPECTED = "the address of a running Dask scheduler, e.g. tcp://127.0.0.1:8786"
#: the whole-part solver's module and function (``solve_whole(design, *, load, refine, freqs_hz)``)
WHOLE_MODULE = "pcprint.continuum.whole"
WHOLE_MISSING = "the whole-part model is not available in this build"


def whole_solver() -> Callable:
    """``pcprint.continuum.whole.solve_whole``, or SpecError (exit 2, naming ``--model``) when
    this build has no whole-part model."""
    if importlib.util.find_spec(WHOLE_MODULE) is None:
        raise SpecError(WHOLE_MISSING, file="--model whole", expected="--model lumped")
    return importlib.import_module(WHOLE_MODULE).solve_whole


class Stopped(Exception):
    """A solve told to stop (its ``should_stop`` answered true), raised between two of its
    sparse LU solves: nothing of it is kept. A study in this process (``workers=0``) passes
    it on at once, the solves after it not started."""


class SolveFailed(PcprintError):
    """A solve of a study failed: its message, with the solve's number, and its exit code."""

    def __init__(self, message: str, exit_code: int):
        super().__init__(message)
        self.exit_code = exit_code


@dataclass(frozen=True)
class _Outcome:
    ok: bool
    value: Any = None
    message: str = ""
    exit_code: int = 0
    internal: bool = False


def _call(fn: Callable, args: tuple, kwargs: dict) -> _Outcome:
    """One solve, its error (if any) turned into plain data: an exception's own pickling is
    not always faithful (keyword-only constructors), a message and a code are."""
    try:
        return _Outcome(True, fn(*args, **kwargs))
    except Stopped:
        raise
    except PcprintError as exc:
        return _Outcome(False, message=exc.one_line(), exit_code=int(exc.exit_code))
    except Exception as exc:  # noqa: BLE001  (reported as that solve's internal error)
        return _Outcome(False, message=" ".join(f"{type(exc).__name__}: {exc}".split()), internal=True)


def _result(i: int, total: int, out: _Outcome) -> Any:
    if out.ok:
        return out.value
    if out.internal:
        raise RuntimeError(f"solve {i + 1} of {total}: {out.message}")
    raise SolveFailed(f"solve {i + 1} of {total}: {out.message}", out.exit_code)


def default_workers(n_solves: int) -> int:
    """The machine's cores, at most one per solve, at least one."""
    return max(1, min(os.cpu_count() or 1, n_solves, MAX_WORKERS))


def check_workers(workers: int | None) -> None:
    if workers is not None and not 0 <= workers <= MAX_WORKERS:
        raise SpecError(f"{workers} worker processes", file="--workers",
                        expected=f"0 (in this process) to {MAX_WORKERS}")


def _check_picklable(fn: Callable) -> None:
    try:
        pickle.dumps(fn)
    except Exception as exc:  # noqa: BLE001
        raise TypeError(f"a study's function must be picklable (a module-level function): {fn!r}: {exc}") from None


def run(fn: Callable, args: Sequence[tuple], *, kwargs: dict | None = None, workers: int | None = None,
        scheduler: str | None = None, on_progress: Callable[[int, int], None] | None = None) -> list:
    """``[fn(*a, **kwargs) for a in args]``, on Dask (see the module text)."""
    args = [tuple(a) for a in args]
    kwargs = dict(kwargs or {})
    total = len(args)
    check_workers(workers)
    if scheduler is not None and workers is not None:
        raise SpecError("not with --scheduler", file="--workers",
                        expected="one of them: the cluster at --scheduler has its own workers")
    _check_picklable(fn)
    if total == 0:
        return []
    if scheduler is None and workers == 0:
        out = []
        for i, a in enumerate(args):
            out.append(_result(i, total, _call(fn, a, kwargs)))
            if on_progress is not None:
                on_progress(i + 1, total)
        return out
    distributed = require("distributed", "dask[distributed]", "fe", "a study on Dask (--workers, --scheduler)")
    client, cluster = _connect(distributed, scheduler, workers if workers is not None else default_workers(total))
    try:
        token = uuid.uuid4().hex[:12]
        futures = client.map(_call, [fn] * total, args, [kwargs] * total, pure=False,
                             key=[f"pcprint-solve-{token}-{i}" for i in range(total)])
        index = {f.key: i for i, f in enumerate(futures)}
        results: list[Any] = [None] * total
        done = 0
        for fut in distributed.as_completed(futures):
            i = index[fut.key]
            out = fut.result()
            results[i] = _result(i, total, out)  # the first failure stops the study
            done += 1
            if on_progress is not None:
                on_progress(done, total)
        return results
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _connect(distributed, scheduler: str | None, workers: int):
    """(client, cluster or None): a local cluster of ``workers`` processes, or the scheduler's."""
    if scheduler is not None:
        try:
            return distributed.Client(scheduler, timeout=CONNECT_TIMEOUT_S), None
        except (OSError, TimeoutError, ValueError) as exc:
            why = " ".join(str(exc).split()) or type(exc).__name__
            raise SpecError(f"no Dask scheduler answered at {scheduler} within {CONNECT_TIMEOUT_S:g} s ({why})",
                            file="--scheduler", expected=SCHEDULER_EXPECTED) from None
    cluster = distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                       dashboard_address=None, silence_logs=logging.ERROR)
    try:
        client = distributed.Client(cluster)
    except BaseException:
        cluster.close()
        raise
    return client, cluster


def describe(workers: int | None, scheduler: str | None, n_solves: int) -> dict[str, Any]:
    """Where a study's solves ran, for a report: ``engine``, ``workers``, ``scheduler``."""
    if scheduler is not None:
        return {"engine": "dask", "workers": None, "scheduler": scheduler}
    if workers == 0:
        return {"engine": "serial", "workers": 0, "scheduler": None}
    return {"engine": "dask", "workers": workers if workers is not None else default_workers(n_solves),
            "scheduler": "local"}
