"""Sweeps: many designs evaluated at once (vectorised over designs).

:func:`respond_many` is the vectorised batch (one network evaluation per group of
designs with the same layer count). :func:`vary_designs` builds the varied designs
through the spec loader (:func:`pcprint.api.load` with one extra ``path=value``
override per value, so every value is validated exactly like a value in the file and
always wins over it, like ``--set``). The spec file is read and parsed once: the first
design is loaded as usual, the others are validated from copies of its parsed tree
(YAML parsing is ~85 % of loading a spec; 100 values: 0.55 s -> 0.09 s for 3layer).

:func:`sweep` takes one ``path=v1,v2,...`` or several (distinct paths): several are a
full grid, every combination of their values (the last path varying fastest), at most
``MAX_DESIGNS`` designs.
"""

from __future__ import annotations

import dataclasses
import difflib
import itertools
import math
from dataclasses import dataclass, field
from typing import Any, Sequence

from pcprint.design import Design
from pcprint.errors import SpecError
from pcprint.physics import check_batch
from pcprint.physics.response import Response, respond_batch
from pcprint.physics import trust as physics_trust

__lazy_modules__ = ["pcprint.spec.fields", "pcprint.spec"]
import pcprint.spec.fields as spec_fields
import pcprint.spec as pcprint_spec


#: the most designs one sweep builds (a grid multiplies the value counts)
MAX_DESIGNS = 10_000
METRICS = ("corner_hz", "upper_corner_hz", "static_db", "peak_db", "peak_hz")


def respond_many(designs: Sequence[Design], freq_hz=None) -> list[Response]:
    """Responses of many designs on one grid, vectorised over designs."""
    check_batch(designs, freq_hz)
    return respond_batch(designs, freq_hz)


#: short names ``--vary`` takes for a spec path: ``temperature_c`` is the part's operating
#: temperature, as the commands' ``--temperature`` option
VARY_ALIASES = {"temperature_c": "fluid.temperature_c"}


def parse_vary(text: str) -> tuple[str, list[str]]:
    """``path=v1,v2,...`` -> (path, [v1, v2, ...]) (values still text: the spec loader
    parses and validates them). A short name of :data:`VARY_ALIASES` stands for its path."""
    path, eq, values = text.partition("=")
    path = VARY_ALIASES.get(path.strip(), path.strip())
    items = [v.strip() for v in values.split(",")] if eq else []
    if not eq or not path or not items or any(not v for v in items):
        raise SpecError(
            f"cannot parse {text!r}", file="--vary", expected="PATH=V1,V2,... e.g. fluid.viscosity_pa_s=1,2.25,4.5"
        )
    if len(items) == 1 and _is_range(items[0]):
        lo, _, hi = items[0].partition("..")
        raise SpecError("a range, not a list of values", file=f"--vary {text}",
                        expected=f"PATH=V1,V2,..., e.g. {path}={lo},{hi}: each value is one design; "
                        "LO..HI ranges are for design --free and sensitivity --global")
    if len(set(items)) != len(items):
        raise SpecError(f"repeated value in {text!r}", file="--vary", expected="distinct values")
    return path, items


def _is_range(text: str) -> bool:
    lo, dots, hi = text.partition("..")
    try:
        float(lo), float(hi)
    except ValueError:
        return False
    return bool(dots)


def _field_hint(path: str) -> str | None:
    """A did-you-mean for an unknown ``--vary`` path among every spec field path (the
    loader's own hint names only the fields at the level where the path went wrong)."""
    paths = [p.replace(".N.", ".0.") for p, _ in spec_fields.iter_fields()]
    close = difflib.get_close_matches(path, paths, n=1, cutoff=0.6)
    if not close:  # a bare or misplaced field name: match it against the last part of each path
        leaves = {}
        for p in paths:
            leaves.setdefault(p.rsplit(".", 1)[-1], p)
        near = difflib.get_close_matches(path.rsplit(".", 1)[-1], list(leaves), n=1, cutoff=0.6)
        close = [leaves[near[0]]] if near else []
    return f"did you mean {close[0]}?" if close else None


def _value(text: str) -> Any:
    """The varied value as a number when it reads as one (for tables and plots)."""
    try:
        x = float(text)
    except ValueError:
        return text
    if math.isfinite(x) and x.is_integer() and "." not in text and "e" not in text.lower():
        return int(x)
    return x


def parse_varies(texts: Sequence[str]) -> list[tuple[str, list[str]]]:
    """Several ``--vary`` options -> [(path, values)], refusing a path given twice and a
    grid of more than ``MAX_DESIGNS`` combinations."""
    if not texts:
        raise SpecError("nothing to vary", file="--vary", expected="PATH=V1,V2,... e.g. fluid.viscosity_pa_s=1,2.25,4.5")
    axes = [parse_vary(t) for t in texts]
    seen: set[str] = set()
    for path, _ in axes:
        if path in seen:
            raise SpecError(f"{path} is varied twice", file="--vary",
                            expected="one --vary per field, with all its values: PATH=V1,V2,...")
        seen.add(path)
    n = math.prod(len(items) for _, items in axes)
    if n > MAX_DESIGNS:
        counts = " x ".join(str(len(items)) for _, items in axes)
        raise SpecError(f"{counts} = {n} combinations", file="--vary", expected=f"at most {MAX_DESIGNS} designs per sweep")
    return axes


def vary_designs(
    spec_ref: str,
    path: str | Sequence[str],
    values: Sequence[Any],
    overrides: Sequence[str] = (),
    preset_dirs: Sequence[str] = (),
) -> list[Design]:
    """One design per value: the spec plus ``overrides`` plus ``path=value`` (last wins).

    With several paths (a sequence), each value is a tuple with one value per path."""
    paths = [path] if isinstance(path, str) else list(path)
    sets = []
    for v in values:
        combo = [v] if isinstance(path, str) else list(v)
        sets.append([f"{p}={x}" for p, x in zip(paths, combo)])
    try:
        # parsed once, validated per value: the same designs as one `api.load` per value
        out = pcprint_spec.load_designs(spec_ref, [[*overrides, *items] for items in sets], preset_dirs=preset_dirs, mesh=False)
    except SpecError as exc:
        named = [it for items in sets for it in items if exc.file == f"--set {it}"]
        if not named:
            raise
        # the loader names the override it was given; name the option the user typed
        expected = exc.expected
        if exc.message == "unknown field":
            expected = _field_hint(named[0].partition("=")[0]) or expected
        raise SpecError(exc.message, file=f"--vary {named[0]}", line=exc.line, col=exc.col, path=exc.path,
                        expected=expected) from None
    return out


@dataclass
class Sweep:
    """A sweep: the varied path(s), the values, the designs and responses.

    One path: ``path`` is it and ``values`` holds one value per design. A grid over
    several paths: ``paths`` lists them, ``path`` is them joined by `` x ``, and every
    entry of ``values`` is a tuple with one value per path."""

    path: str
    values: list[Any]
    designs: list[Design]
    responses: list[Response]
    paths: tuple[str, ...] = field(default=())

    def __post_init__(self) -> None:
        self.paths = tuple(self.paths) or (self.path,)

    @property
    def is_grid(self) -> bool:
        return len(self.paths) > 1

    def value_columns(self) -> tuple[str, ...]:
        """``("value",)`` for one path; the paths themselves for a grid."""
        return self.paths if self.is_grid else ("value",)

    def columns(self) -> tuple[str, ...]:
        return (*self.value_columns(), *METRICS)

    def combos(self) -> list[tuple[Any, ...]]:
        """Every design's values as a tuple (one per path)."""
        return [tuple(v) if self.is_grid else (v,) for v in self.values]

    def label(self, i: int) -> str:
        """``path = value`` (``, ``-joined for a grid) of design ``i``."""
        return ", ".join(f"{p} = {x}" for p, x in zip(self.paths, self.combos()[i]))

    def table(self, trust: bool = False) -> list[dict[str, Any]]:
        """One row per design: the value (``value``, or one column per path for a grid),
        corner_hz, upper_corner_hz, static_db, peak_db, peak_hz; with ``trust``, also the
        design's trust verdict (:meth:`trust`)."""
        rows = []
        verdicts = self.trust() if trust else [None] * len(self.responses)
        for combo, r, v in zip(self.combos(), self.responses, verdicts):
            row = dict(zip(self.value_columns(), combo))
            row.update({k: getattr(r, k) for k in METRICS})
            if v is not None:
                row["trust"] = v
            rows.append(row)
        return rows

    def trust(self) -> list[dict[str, Any]]:
        """Each design's place in the lumped model's trust region (docs/model-notes.md, The
        trust region): ``{"verdict": "inside" | "outside", "failed": [check, ...]}``, the
        verdict of ``pcprint response`` without the corner shifts (0.2 ms a design)."""
        if not hasattr(self, "_trust"):
            out, self._trust_reference = [], None
            for d in self.designs:
                a = physics_trust.assess(d, effects=False)
                out.append({"verdict": a["verdict"], "failed": list(a["failed"])})
                self._trust_reference = a["reference"]
            self._trust = out
        return self._trust

    @property
    def trust_reference(self) -> str | None:
        """Where the trust region is documented (the verdicts' ``reference``)."""
        self.trust()
        return self._trust_reference

    def to_dict(self) -> dict[str, Any]:
        name = self.designs[0].name if self.designs else None
        return {"name": name, "path": self.path, "paths": list(self.paths),
                "reference": self.responses[0].reference if self.responses else None, "rows": self.table(trust=True),
                "trust_reference": self.trust_reference}


def sweep(
    spec_ref: str,
    vary: str | Sequence[str],
    freq_hz=None,
    overrides: Sequence[str] = (),
    preset_dirs: Sequence[str] = (),
) -> Sweep:
    """``vary`` is ``path=v1,v2,...``, or several of them (distinct paths) for a grid over
    every combination (the last varying fastest); returns the designs and their responses."""
    texts = [vary] if isinstance(vary, str) else list(vary)
    axes = parse_varies(texts)
    _precheck(spec_ref, axes, freq_hz, overrides, preset_dirs)
    if len(axes) == 1:
        path, items = axes[0]
        designs = vary_designs(spec_ref, path, items, overrides, preset_dirs)
        values: list[Any] = [_value(v) for v in items]
        return Sweep(path=path, values=values, designs=designs, responses=respond_many(designs, freq_hz))
    paths = tuple(p for p, _ in axes)
    combos = list(itertools.product(*(items for _, items in axes)))
    designs = vary_designs(spec_ref, paths, combos, overrides, preset_dirs)
    values = [tuple(_value(x) for x in c) for c in combos]
    return Sweep(path=" x ".join(paths), values=values, designs=designs, responses=respond_many(designs, freq_hz),
                 paths=paths)


def _precheck(spec_ref, axes, freq_hz, overrides, preset_dirs) -> None:
    """Refuse a sweep too large to evaluate (cells, eigenvalue work: :func:`pcprint.physics.check_batch`)
    from the counts alone, before its designs are loaded: the base design stands for
    every one, with the largest varied ``layers.count`` when that is varied."""
    base = pcprint_spec.load_designs(spec_ref, [list(overrides)], preset_dirs=preset_dirs, mesh=False)[0]
    n = math.prod(len(items) for _, items in axes)
    layers = base.layers
    for path, items in axes:
        if path == "layers.count":
            counts = [int(v) for v in items if v.isdigit()]
            if counts and base.layers and max(counts) > len(base.layers):
                layers = tuple(base.layers) + (base.layers[-1],) * (max(counts) - len(base.layers))
    stand_in = dataclasses.replace(base, layers=layers) if layers is not base.layers else base
    check_batch(_Repeated(stand_in, n), freq_hz)


class _Repeated(Sequence):
    """``design`` ``n`` times, without a list of n entries (the checks count and look)."""

    def __init__(self, design, n: int):
        self.design, self.n = design, n

    def __len__(self) -> int:
        return self.n

    def __getitem__(self, i):
        if isinstance(i, slice):
            return [self.design] * len(range(*i.indices(self.n)))
        if not -self.n <= i < self.n:
            raise IndexError(i)
        return self.design
