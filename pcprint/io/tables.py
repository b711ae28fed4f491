"""CSV tables of responses and sweeps (plain text, deterministic, written atomically)."""

from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

from pcprint.io.atomic import atomic_write

SWEEP_COLUMNS = ("value", "corner_hz", "upper_corner_hz", "static_db", "peak_db", "peak_hz")


def _num(x: Any) -> str:
    """Shortest exact text for a float; empty for None (no crossing)."""
    if x is None:
        return ""
    if isinstance(x, str):
        return x
    if isinstance(x, (int, np.integer)) and not isinstance(x, bool):
        return str(int(x))
    x = float(x)
    if math.isnan(x):
        return ""
    return repr(x) if math.isfinite(x) else ("inf" if x > 0 else "-inf")


def _unique(names: Sequence[str]) -> list[str]:
    seen: dict[str, int] = {}
    out = []
    for n in names:
        k = seen.get(n, 0)
        seen[n] = k + 1
        out.append(n if k == 0 else f"{n}#{k + 1}")
    return out


def response_csv(responses: Sequence[Any]) -> str:
    """``freq_hz`` then ``<name>_magnitude, <name>_db, <name>_phase_deg`` per response.

    All responses must share one frequency grid (the CLI evaluates them on one)."""
    if not responses:
        raise ValueError("no responses")
    f = responses[0].freq_hz
    for r in responses[1:]:
        if r.freq_hz.shape != f.shape or not np.array_equal(r.freq_hz, f):
            raise ValueError("responses are on different frequency grids")
    names = _unique([r.name for r in responses])
    header = ["freq_hz"] + [f"{n}_{col}" for n in names for col in ("magnitude", "db", "phase_deg")]
    cols = [f] + [a for r in responses for a in (r.magnitude, r.db, r.phase_deg)]
    lines = [",".join(header)]
    for i in range(f.size):
        lines.append(",".join(_num(c[i]) for c in cols))
    return "\n".join(lines) + "\n"


def sweep_csv(sweep) -> str:
    """One row per design: value, corner_hz, upper_corner_hz, static_db, peak_db, peak_hz
    (for a grid over several paths: one value column per path, named by it)."""
    columns = sweep.columns() if hasattr(sweep, "columns") else SWEEP_COLUMNS
    lines = [",".join(columns)]
    for row in sweep.table():
        lines.append(",".join(_num(row[c]) for c in columns))
    return "\n".join(lines) + "\n"


def write_csv(path: str, text: str) -> None:
    atomic_write(path, text)
