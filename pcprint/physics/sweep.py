"""Sweeps: many designs evaluated at once (vectorised over designs).

:func:`respond_many` is the vectorised batch (one network evaluation per group of
designs with the same layer count). :func:`vary_designs` builds the varied designs
through the spec loader (:func:`pcprint.api.load` with one extra ``path=value``
override per value, so every value is validated exactly like a value in the file and
always wins over it, like ``--set``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Sequence

from pcprint.design import Design
from pcprint.errors import SpecError
from pcprint.physics.response import Response, respond_batch


def respond_many(designs: Sequence[Design], freq_hz=None) -> list[Response]:
    """Responses of many designs on one grid, vectorised over designs."""
    return respond_batch(designs, freq_hz)


def parse_vary(text: str) -> tuple[str, list[str]]:
    """``path=v1,v2,...`` -> (path, [v1, v2, ...]) (values still text: the spec loader
    parses and validates them)."""
    path, eq, values = text.partition("=")
    path = path.strip()
    items = [v.strip() for v in values.split(",")] if eq else []
    if not eq or not path or not items or any(not v for v in items):
        raise SpecError(
            f"cannot parse {text!r}", file="--vary", expected="PATH=V1,V2,... e.g. fluid.viscosity_pa_s=1,2.25,4.5"
        )
    if len(set(items)) != len(items):
        raise SpecError(f"repeated value in {text!r}", file="--vary", expected="distinct values")
    return path, items


def _value(text: str) -> Any:
    """The varied value as a number when it reads as one (for tables and plots)."""
    try:
        x = float(text)
    except ValueError:
        return text
    if math.isfinite(x) and x.is_integer() and "." not in text and "e" not in text.lower():
        return int(x)
    return x


def vary_designs(
    spec_ref: str, path: str, values: Sequence[str], overrides: Sequence[str] = (), preset_dirs: Sequence[str] = ()
) -> list[Design]:
    """One design per value: the spec plus ``overrides`` plus ``path=value`` (last wins)."""
    from pcprint import api

    out = []
    for v in values:
        item = f"{path}={v}"
        try:
            out.append(api.load(spec_ref, overrides=[*overrides, item], preset_dirs=preset_dirs))
        except SpecError as exc:
            if exc.file != f"--set {item}":
                raise
            # the loader names the override it was given; name the option the user typed
            raise SpecError(exc.message, file=f"--vary {item}", line=exc.line, col=exc.col, path=exc.path,
                            expected=exc.expected) from None
    return out


@dataclass
class Sweep:
    """A one-parameter sweep: the varied path, its values, the designs and responses."""

    path: str
    values: list[Any]
    designs: list[Design]
    responses: list[Response]

    def table(self) -> list[dict[str, Any]]:
        """One row per value: value, corner_hz, upper_corner_hz, static_db, peak_db, peak_hz."""
        rows = []
        for v, r in zip(self.values, self.responses):
            rows.append(
                {
                    "value": v,
                    "corner_hz": r.corner_hz,
                    "upper_corner_hz": r.upper_corner_hz,
                    "static_db": r.static_db,
                    "peak_db": r.peak_db,
                    "peak_hz": r.peak_hz,
                }
            )
        return rows

    def to_dict(self) -> dict[str, Any]:
        name = self.designs[0].name if self.designs else None
        return {"name": name, "path": self.path, "reference": self.responses[0].reference if self.responses else None,
                "rows": self.table()}


def sweep(
    spec_ref: str,
    vary: str,
    freq_hz=None,
    overrides: Sequence[str] = (),
    preset_dirs: Sequence[str] = (),
) -> Sweep:
    """``vary`` is ``path=v1,v2,...``; returns the designs and their responses."""
    path, items = parse_vary(vary)
    designs = vary_designs(spec_ref, path, items, overrides, preset_dirs)
    return Sweep(path=path, values=[_value(v) for v in items], designs=designs, responses=respond_many(designs, freq_hz))
