"""THE field table of spec format version 1, and the small value types it is made of.

Everything about a field lives in one :class:`Field` row: name, type (with its
constraints), unit, default and description. Validation, defaults, the normalised
spec and the JSON Schema (:mod:`pcprint.spec.schema`) are all generated from
:data:`SPEC`; nothing else lists the fields.

Required vs defaulted: geometry (``length_mm``, ``end_cap_mm``, ``core``, ``layers``,
``ties``) and the materials (``lamella_material``, ``fluid``) are required. The
materials are required on purpose: no resin data sheet gives the paper's E = 5.5 MPa or
mu = 4.5 Pa s, and the densities and Poisson ratio are assumptions (docs/model.md section 7),
so a spec must state them rather than inherit invisible numbers - or name a resin library
entry (``resin: NAME``, :mod:`pcprint.resins`), whose values carry their sources and are
recorded in the report; the loader fills in every material field the spec does not give
(``BY_RESIN`` fields), so explicit fields win one by one. ``ties`` is required so
that a design without ties says ``ties: none`` explicitly. Print, mesh and model
settings default to the values in :mod:`pcprint.design` (taken from its dataclasses, so
the two cannot drift apart).
"""

from __future__ import annotations

import dataclasses
import math
import re
from typing import Any, Sequence

from pcprint.design import CoreModel, MeshSettings, ModelOptions, PrintSettings
from pcprint.errors import SpecError
from pcprint.spec.yamltree import Tree, error, join

import difflib

__lazy_modules__ = ["pcprint.resins"]
import pcprint.resins as resins

FORMAT_VERSION = 1
MAX_LAYERS = 1000  # a guard against `count: 1e9`; the biological corpuscle has 20-60
#: the hard ceiling of mesh.max_triangles: a mesh this size takes ~2 GB to build and verify
#: (manifold3d's half-edge structure, the numpy arrays, the read-back), so no spec may ask
#: for more, whatever its own budget says
MAX_TRIANGLES = 10_000_000
MAX_TIES = 100_000  # per_ring, rings, and their product over every layer (spec.feasibility)


class _Marker:
    def __init__(self, name: str):
        self.name = name

    def __repr__(self) -> str:
        return self.name


REQUIRED = _Marker("REQUIRED")  # must be given
BY_RESIN = _Marker("BY_RESIN")  # must be given unless the spec names a library resin (`resin:`)
OMIT = _Marker("OMIT")  # optional, left out of the normalised spec when absent
FILL = _Marker("FILL")  # a block whose fields all have defaults: absent = all defaults
STEM = _Marker("STEM")  # the spec file's stem (the `name` field)


class Invalid(Exception):
    """Raised by a block (or list of blocks) after it has recorded every problem found in
    it in ``Ctx.problems``: the caller goes on with its other fields, and the loader
    reports them all at the end (one line each, as a compiler does)."""


class Ctx:
    """Validation context: where values came from, generated-path aliases, and the
    problems found so far."""

    def __init__(self, tree: Tree, stem: str):
        self.tree = tree
        self.stem = stem
        self.alias: dict[str, str] = {}  # generated path (shorthand layers) -> source path
        self.problems: list[SpecError] = []
        self.bad_resin = False  # `resin:` names no library resin (so its fields are not "missing")

    def resolve(self, path: str) -> str:
        return self.alias.get(path, path)

    def where(self, path: str, *, key: bool = False):
        p = path
        while p:  # an alias anywhere up the path (layers.3.gap_mm -> layers.gap_mm)
            if p in self.alias:
                return self.tree.where(self.alias[p] + path[len(p):], key=key)
            p = p.rpartition(".")[0]
        return self.tree.where(path, key=key)

    def fail(self, path: str, message: str, expected: str | None = None, *, key: bool = False) -> SpecError:
        return error(self.where(path, key=key), path, message, expected)


# ---- formatting helpers -------------------------------------------------------------------


def fmt(v: Any) -> str:
    """A number as a person would write it (20, 0.8, 5500000, nan)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        if not math.isfinite(v):
            return str(v)
        if v.is_integer() and abs(v) < 1e9:
            return str(int(v))
        short, exact = f"{v:g}", repr(v)
        return short if float(short) == v and len(short) <= len(exact) else exact
    return repr(v) if isinstance(v, str) else str(v)


def got(v: Any) -> str:
    """'got <value>, a <type>' for a wrong-type message."""
    if isinstance(v, bool):
        return f"got {fmt(v)}, a boolean"
    if v is None:
        return "got an empty value (null)"
    if isinstance(v, str):
        s = v if len(v) <= 40 else v[:37] + "..."
        return f"got a string {s!r}"
    if isinstance(v, (int, float)):
        return f"got {fmt(v)}"
    if isinstance(v, list):
        return "got a list"
    if isinstance(v, dict):
        return "got a mapping"
    return f"got {type(v).__name__}"  # pragma: no cover


def _with_unit(text: str, unit: str | None) -> str:
    return f"{text} in {unit}" if unit else text


# ---- value types ----------------------------------------------------------------------------


class _Record:
    """A tiny immutable record. Not a dataclass on purpose: defining ~15 dataclasses costs
    ~10 ms of import time, and the spec layer is on the path of every ``pcprint build``."""

    __slots__: tuple[str, ...] = ()
    _defaults: dict[str, Any] = {}

    def __init__(self, *args: Any, **kw: Any):
        names = self.__slots__
        vals = dict(self._defaults)
        vals.update(zip(names, args))
        vals.update(kw)
        for n in names:
            object.__setattr__(self, n, vals[n])

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"{type(self).__name__} is immutable")

    def __eq__(self, other: object) -> bool:
        return type(self) is type(other) and all(getattr(self, n) == getattr(other, n) for n in self.__slots__)

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return f"{type(self).__name__}(" + ", ".join(f"{n}={getattr(self, n)!r}" for n in self.__slots__) + ")"


class Type(_Record):
    """A value type with constraints: validates, describes itself, and emits JSON Schema."""

    def check(self, v: Any, path: str, ctx: Ctx, unit: str | None) -> Any:  # pragma: no cover
        raise NotImplementedError

    def expected(self, unit: str | None) -> str:  # pragma: no cover
        raise NotImplementedError

    def schema(self, unit: str | None) -> dict:  # pragma: no cover
        raise NotImplementedError

    def children(self) -> Sequence["Field"]:
        return ()


class Number(Type):
    __slots__ = ("gt", "ge", "lt", "le")
    _defaults = {"gt": None, "ge": None, "lt": None, "le": None}

    def _bounds(self) -> list[str]:
        out = []
        for op, lim in ((">", self.gt), (">=", self.ge), ("<", self.lt), ("<=", self.le)):
            if lim is not None:
                out.append(f"{op} {fmt(float(lim))}")
        return out

    def expected(self, unit):
        b = self._bounds()
        return _with_unit("a number", unit) + (", " + " and ".join(b) if b else "")

    def check(self, v, path, ctx, unit):
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise ctx.fail(path, got(v), self.expected(unit))
        try:
            x = float(v)
        except OverflowError:
            raise ctx.fail(path, "the number is too large", self.expected(unit)) from None
        if not math.isfinite(x):
            raise ctx.fail(path, f"{fmt(x)} is not a finite number", self.expected(unit))
        for op, lim, ok in (
            (">", self.gt, lambda a, b: a > b),
            (">=", self.ge, lambda a, b: a >= b),
            ("<", self.lt, lambda a, b: a < b),
            ("<=", self.le, lambda a, b: a <= b),
        ):
            if lim is not None and not ok(x, lim):
                raise ctx.fail(path, f"{fmt(x)} is not {op} {fmt(float(lim))}", self.expected(unit))
        return x

    def schema(self, unit):
        s: dict[str, Any] = {"type": "number"}
        for key, lim in (("exclusiveMinimum", self.gt), ("minimum", self.ge), ("exclusiveMaximum", self.lt), ("maximum", self.le)):
            if lim is not None:
                s[key] = lim
        return s


class Integer(Type):
    __slots__ = ("ge", "le")
    _defaults = {"ge": None, "le": None}

    def expected(self, unit):
        b = [f"{op} {lim}" for op, lim in ((">=", self.ge), ("<=", self.le)) if lim is not None]
        return _with_unit("an integer", unit) + (" " + " and ".join(b) if b else "")

    def check(self, v, path, ctx, unit):
        if isinstance(v, bool) or not isinstance(v, int):
            if isinstance(v, float) and math.isfinite(v):
                raise ctx.fail(path, f"got {fmt(v) if not v.is_integer() else repr(v)}, not an integer", self.expected(unit))
            raise ctx.fail(path, got(v), self.expected(unit))
        if self.ge is not None and v < self.ge:
            raise ctx.fail(path, f"{v} is not >= {self.ge}", self.expected(unit))
        if self.le is not None and v > self.le:
            shown = str(v) if v < 10**15 else f"an integer of {_digits(v)} digits"
            raise ctx.fail(path, f"{shown} is not <= {self.le}", self.expected(unit))
        return v

    def schema(self, unit):
        s: dict[str, Any] = {"type": "integer"}
        if self.ge is not None:
            s["minimum"] = self.ge
        if self.le is not None:
            s["maximum"] = self.le
        return s


class String(Type):
    __slots__ = ("pattern", "what", "nonempty")
    _defaults = {"pattern": None, "what": "a string", "nonempty": False}

    def expected(self, unit):
        return self.what

    def check(self, v, path, ctx, unit):
        if not isinstance(v, str):
            raise ctx.fail(path, got(v), self.expected(unit))
        if self.nonempty and not v.strip():
            raise ctx.fail(path, "is empty", self.expected(unit))
        if self.pattern is not None and not re.fullmatch(self.pattern, v):
            raise ctx.fail(path, f"{v!r} is not allowed", self.expected(unit))
        return v

    def schema(self, unit):
        s: dict[str, Any] = {"type": "string"}
        if self.pattern is not None:
            s["pattern"] = f"^(?:{self.pattern})$"
        elif self.nonempty:
            s["minLength"] = 1
        return s


class Enum(Type):
    __slots__ = ("choices",)

    def expected(self, unit):
        return "one of: " + ", ".join(self.choices)

    def check(self, v, path, ctx, unit):
        if not isinstance(v, str):
            raise ctx.fail(path, got(v), self.expected(unit))
        if v not in self.choices:
            raise ctx.fail(path, f"{v!r} is not an allowed value", self.expected(unit))
        return v

    def schema(self, unit):
        return {"type": "string", "enum": list(self.choices)}


class ResinName(Type):
    """The name of a resin library entry (:mod:`pcprint.resins`); the names are read from
    the library folder when first needed, so adding a resin file needs no code."""

    __slots__ = ()

    def expected(self, unit):
        return "one of: " + ", ".join(resins.names())

    def check(self, v, path, ctx, unit):
        if not isinstance(v, str):
            raise ctx.fail(path, got(v), self.expected(unit))
        if v not in resins.names():
            raise ctx.fail(path, f"unknown resin {v!r}", resins.unknown_hint(v))
        return v

    def schema(self, unit):
        return {"type": "string", "enum": resins.names()}


class Boolean(Type):
    __slots__ = ()

    def expected(self, unit):
        return "true or false"

    def check(self, v, path, ctx, unit):
        if not isinstance(v, bool):
            raise ctx.fail(path, got(v), self.expected(unit))
        return v

    def schema(self, unit):
        return {"type": "boolean"}


class Version(Type):
    __slots__ = ()

    def expected(self, unit):
        return f"pcprint: {FORMAT_VERSION}"

    def check(self, v, path, ctx, unit):
        if isinstance(v, bool) or not isinstance(v, int) or v != FORMAT_VERSION:
            integer = f"the integer {FORMAT_VERSION}, as in 'pcprint: {FORMAT_VERSION}'"
            if isinstance(v, float) and v == FORMAT_VERSION:  # `pcprint: 1.0`
                raise ctx.fail(path, f"format version {v!r} is a float", integer)
            if isinstance(v, str) and v.strip() == str(FORMAT_VERSION):  # `pcprint: '1'`
                raise ctx.fail(path, f"format version {v!r} is a string", integer)
            if isinstance(v, float):
                shown = repr(v)  # 2.0, not 2: say what the file holds
            else:
                shown = fmt(v) if isinstance(v, (bool, int, str)) else got(v)[4:]
            raise ctx.fail(path, f"unsupported format version {shown}", self.expected(unit))
        return v

    def schema(self, unit):
        return {"const": FORMAT_VERSION}


class ListOf(Type):
    __slots__ = ("item",)

    def expected(self, unit):
        return f"a list of {self.item.expected(unit).removeprefix('a ').removeprefix('an ')}s"

    def check(self, v, path, ctx, unit):
        if not isinstance(v, list):
            raise ctx.fail(path, got(v), self.expected(unit))
        return [self.item.check(x, join(path, i), ctx, unit) for i, x in enumerate(v)]

    def schema(self, unit):
        return {"type": "array", "items": self.item.schema(unit)}


class _IntendedPaths(ListOf):
    """``intended:``, a list of the material fields the plausibility check reads."""

    __slots__ = ("item",)

    def expected(self, unit):
        return "a list of material field paths, each " + self.item.expected(unit)


class Range(Type):
    """``[lo, hi]`` with lo <= hi (an expected interval)."""

    __slots__ = ("item",)

    def expected(self, unit):
        return f"[lo, hi], two numbers{' in ' + unit if unit else ''} with lo <= hi"

    def check(self, v, path, ctx, unit):
        if not isinstance(v, list) or len(v) != 2:
            what = f"got a list of {len(v)}" if isinstance(v, list) else got(v)
            raise ctx.fail(path, what, self.expected(unit))
        lo = self.item.check(v[0], join(path, 0), ctx, unit)
        hi = self.item.check(v[1], join(path, 1), ctx, unit)
        if lo > hi:
            raise ctx.fail(path, f"lo {fmt(lo)} is above hi {fmt(hi)}", self.expected(unit))
        return [lo, hi]

    def schema(self, unit):
        return {"type": "array", "items": self.item.schema(unit), "minItems": 2, "maxItems": 2}


class Field(_Record):
    """One row of the field table."""

    __slots__ = ("name", "type", "description", "unit", "default")
    _defaults = {"unit": None, "default": REQUIRED}

    @property
    def nullable(self) -> bool:
        return self.default is None

    @property
    def required(self) -> bool:
        return self.default is REQUIRED

    def expected(self) -> str:
        e = self.type.expected(self.unit)
        return e + " or null" if self.nullable else e

    def schema(self) -> dict:
        s = self.type.schema(self.unit)
        if self.nullable:
            s = {"anyOf": [s, {"type": "null"}]}
        s["description"] = self.description
        if self.unit:
            s["x-unit"] = self.unit
        if not isinstance(self.default, _Marker):
            s["default"] = self.default
        return s


class Block(Type):
    """A mapping with a fixed set of fields; unknown keys are errors (with did-you-mean)."""

    __slots__ = ("fields",)

    def children(self):
        return self.fields

    def names(self) -> list[str]:
        return [f.name for f in self.fields]

    def field(self, name: str) -> "Field":
        return next(f for f in self.fields if f.name == name)

    def expected(self, unit):
        return "a mapping with fields " + ", ".join(self.names())

    def check(self, v, path, ctx, unit):
        if not isinstance(v, dict):
            raise ctx.fail(path, got(v), self.expected(unit))
        names = self.names()
        found = len(ctx.problems)
        meant = set()  # fields an unknown key is taken for: their absence is the same typo
        for key in v:
            if key not in names:
                hint = suggest(key, names, path)
                ctx.problems.append(ctx.fail(join(path, key), "unknown field", hint, key=True))
                meant.update(n for n in names if hint == f"did you mean {n!r}?")
        out: dict[str, Any] = {}
        for f in self.fields:
            p = join(path, f.name)
            try:
                if f.name in v:
                    val = v[f.name]
                    if val is None and f.nullable:
                        out[f.name] = None
                    else:
                        out[f.name] = f.type.check(val, p, ctx, f.unit)
                elif f.default is REQUIRED:
                    if f.name not in meant:
                        ctx.problems.append(ctx.fail(p, "missing required field", f"{f.name}: {f.expected()}"))
                elif f.default is BY_RESIN:
                    # a named resin has filled every such field in already (loader._apply_resin)
                    if f.name not in meant and not ctx.bad_resin:
                        ctx.problems.append(ctx.fail(
                            p, "missing required field", f"{f.name}: {f.expected()}; or name a library resin: "
                            f"resin: {ResinName().expected(None).removeprefix('one of: ')}"))
                elif f.default is OMIT:
                    continue
                elif f.default is FILL:
                    out[f.name] = f.type.check({}, p, ctx, f.unit)
                elif f.default is STEM:
                    out[f.name] = ctx.stem
                else:
                    out[f.name] = f.default
            except SpecError as exc:  # one problem per field; the other fields are still checked
                ctx.problems.append(exc)
            except Invalid:  # a nested block recorded its own problems
                pass
        if len(ctx.problems) > found:
            raise Invalid
        return out

    def schema(self, unit):
        return {
            "type": "object",
            "properties": {f.name: f.schema() for f in self.fields},
            "required": [f.name for f in self.fields if f.required],
            "additionalProperties": False,
        }


def suggest(key: str, names: Sequence[str], path: str) -> str:
    close = difflib.get_close_matches(key, list(names), n=1, cutoff=0.6)
    if close:
        return f"did you mean {close[0]!r}?"
    elsewhere = [p for p in all_paths() if p.rsplit(".", 1)[-1] == key and p.rpartition(".")[0] != path]
    if elsewhere:
        return f"{key!r} belongs in {elsewhere[0].rpartition('.')[0]}; fields here: " + ", ".join(names)
    return "expected one of: " + ", ".join(names)


class Profile(Type):
    """A number, or a linear profile across the layers of a shorthand: ``{from: a, to: b}``
    (spread over ``count``: adding layers re-spreads the same span) or ``{from: a, step: s}``
    (layer i gets ``a + s * i``: adding layers adds them outward at the same step)."""

    __slots__ = ("number", "unit")
    _defaults = {"unit": None}

    def _fields(self):
        return (
            Field("from", self.number, "Value for layer 1 (innermost).", self.unit),
            Field("to", self.number, "Value for the last layer (outermost); the layers between are spread evenly.", self.unit),
            Field("step", Number(ge=-LENGTH_MM.le, le=LENGTH_MM.le), "Change from one layer to the next, outward (layer i, 0-based, gets from + step*i); adding layers keeps it.", self.unit),
        )

    def _block(self, ends: str) -> Block:
        f = self._fields()
        return Block((f[0], f[1] if ends == "to" else f[2]))

    def children(self):
        return self._fields()

    def expected(self, unit):
        return f"{self.number.expected(unit)}, or a linear profile {{from: a, to: b}} or {{from: a, step: s}}"

    def check(self, v, path, ctx, unit):
        if isinstance(v, dict):
            ends = "step" if "step" in v and "to" not in v else "to"
            if "step" in v and "to" in v:
                raise ctx.fail(join(path, "step"), "a profile has either 'to' or 'step', not both",
                               "{from: a, to: b} or {from: a, step: s}", key=True)
            return self._block(ends).check(v, path, ctx, unit)
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise ctx.fail(path, got(v), self.expected(unit))
        return self.number.check(v, path, ctx, unit)

    def schema(self, unit):
        return {"oneOf": [self.number.schema(unit), self._block("to").schema(unit), self._block("step").schema(unit)]}


def profile_value(prof: Any, i: int, n: int) -> Any:
    """Layer ``i`` (0-based) of ``n``: a plain value, or a linear profile ``{from, to}``
    (spread over the n layers) or ``{from, step}`` (``from + step * i``)."""
    if isinstance(prof, dict):
        a = prof["from"]
        if "step" in prof:
            return a + prof["step"] * i
        b = prof["to"]
        return a if n == 1 else a + (b - a) * i / (n - 1)
    return prof


class Layers(Type):
    """Explicit list of layers, innermost first, or the shorthand ``{count, gap_mm, wall_mm}``.

    Normalised to the explicit list (so a normalised spec re-loads to the same Design).
    Layer i (0-based) of n in a shorthand gets ``a + (b - a) * i / (n - 1)`` from a profile
    ``{from: a, to: b}``; a single layer takes ``from``."""

    __slots__ = ("layer", "shorthand")

    def children(self):
        return self.layer.fields + tuple(f for f in self.shorthand.fields if f.name == "count")

    def expected(self, unit):
        return "a list of {gap_mm, wall_mm} (innermost first), or {count, gap_mm, wall_mm}"

    def check(self, v, path, ctx, unit):
        if isinstance(v, list):
            if not v:
                raise ctx.fail(path, "the list of layers is empty", "at least 1 layer")
            if len(v) > MAX_LAYERS:
                raise ctx.fail(path, f"{len(v)} layers", f"at most {MAX_LAYERS} layers")
            out, bad = [], False
            for i, item in enumerate(v):
                try:
                    out.append(self.layer.check(item, join(path, i), ctx, None))
                except SpecError as exc:  # an item that is not a mapping
                    ctx.problems.append(exc)
                    bad = True
                except Invalid:
                    bad = True
            if bad:
                raise Invalid
            return out
        if isinstance(v, dict):
            s = self.shorthand.check(v, path, ctx, None)
            n = s["count"]
            out = []
            for i in range(n):
                lp = join(path, i)
                ctx.alias.setdefault(lp, path)
                item = {}
                for name in ("gap_mm", "wall_mm"):
                    item[name] = profile_value(s[name], i, n)
                    # a negative step can run out of room, a huge one out of range
                    if not (item[name] > 0 and item[name] <= LENGTH_MM.le):
                        raise ctx.fail(join(path, name), f"layer {i + 1} of {n} gets {fmt(item[name])}",
                                       f"every layer's {name} > 0 and <= {fmt(LENGTH_MM.le)}: a smaller |step| "
                                       "or fewer layers")
                out.append(item)
            return out
        raise ctx.fail(path, got(v), self.expected(unit))

    def schema(self, unit):
        return {
            "oneOf": [
                {"type": "array", "items": self.layer.schema(None), "minItems": 1, "maxItems": MAX_LAYERS},
                self.shorthand.schema(None),
            ]
        }


class Ties(Type):
    """The tie block, or the string ``none``."""

    __slots__ = ("block",)

    def children(self):
        return self.block.fields

    def expected(self, unit):
        return "a mapping {per_ring, rings, diameter_mm, stagger_deg}, or none"

    def check(self, v, path, ctx, unit):
        if v == "none":
            return "none"
        if isinstance(v, dict):
            return self.block.check(v, path, ctx, unit)
        if isinstance(v, str):
            raise ctx.fail(path, f"{v!r} is not allowed", self.expected(unit))
        raise ctx.fail(path, got(v), self.expected(unit))

    def schema(self, unit):
        return {"oneOf": [{"const": "none"}, self.block.schema(unit)]}


# ---- the table ----------------------------------------------------------------------------------


def _default(cls, name: str) -> Any:
    for f in dataclasses.fields(cls):
        if f.name == name:
            if f.default is not dataclasses.MISSING:
                return f.default
            return FILL  # a nested dataclass (default_factory)
    raise KeyError(f"{cls.__name__} has no field {name}")  # pragma: no cover


POS = Number(gt=0)
NONNEG = Number(ge=0)
FINITE = Number()
# Validity ranges: far wider than any corpuscle, printed or biological, and narrow enough
# that no intermediate (volumes, grids, stiffness matrices) overflows or underflows.
LENGTH_MM = Number(gt=0, le=1e6)  # up to 1 km
LENGTH0_MM = Number(ge=0, le=1e6)
MODULUS_PA = Number(ge=1e-6, le=1e13)  # 1e13 Pa: ten times diamond
VISCOSITY_PA_S = Number(ge=1e-12, le=1e15)
DENSITY_KG_M3 = Number(ge=1e-3, le=1e5)
#: a liquid resin's temperature: the range in which an Arrhenius law of its viscosity is a fair model
TEMPERATURE_C = Number(ge=0, le=100)
STIFFNESS_N_PER_M = Number(ge=1e-12, le=1e15)
DAMPING_N_S_PER_M = Number(ge=0, le=1e15)
MASS_KG = Number(ge=0, le=1e6)
NAME_PATTERN = r"[A-Za-z0-9][A-Za-z0-9._-]*"

_LAYER_FIELDS = (
    Field("gap_mm", LENGTH_MM, "Radial width of the fluid gap inside this layer's lamella.", "mm"),
    Field("wall_mm", LENGTH_MM, "Radial thickness of this layer's lamella (wall).", "mm"),
)

_LAYER_SHORTHAND = Block(
    (
        Field("count", Integer(ge=1, le=MAX_LAYERS), "Number of identical or graded layers."),
        Field("gap_mm", Profile(LENGTH_MM, "mm"), "Fluid gap width: one value for every layer, {from, to} graded linearly from layer 1 to the last, or {from, step} growing by step per layer outward.", "mm"),
        Field("wall_mm", Profile(LENGTH_MM, "mm"), "Lamella thickness: one value for every layer, {from, to} graded linearly from layer 1 to the last, or {from, step} growing by step per layer outward.", "mm"),
    )
)

_TIES = Block(
    (
        Field("per_ring", Integer(ge=1, le=MAX_TIES), "Ties in each ring, evenly spaced in angle (tie j at 360*j/per_ring degrees from +X)."),
        Field("rings", Integer(ge=1, le=MAX_TIES), "Rings along the cavity span, evenly spaced: ring k of n at end_cap_mm + span*(k+1)/(n+1)."),
        Field("diameter_mm", LENGTH_MM, "Diameter of each radial tie cylinder.", "mm"),
        Field("stagger_deg", FINITE, "Extra rotation of the rings in gap g (0-based): stagger_deg*g degrees.", "deg", 0.0),
    )
)

_CORE_MODEL = Block(
    (
        Field("damping_ratio", NONNEG, "Core damping ratio zeta; B_sc = 2*zeta*sqrt(K_pc*M_c) (an assumed value, docs/model.md section 4).", None, _default(CoreModel, "damping_ratio")),
        Field("parallel_stiffness_n_per_m", STIFFNESS_N_PER_M, "K_pc override; null = derived from the elastic tube (docs/model.md section 4).", "N/m", _default(CoreModel, "parallel_stiffness_n_per_m")),
        Field("damping_n_s_per_m", DAMPING_N_S_PER_M, "B_sc override; null = from damping_ratio.", "N*s/m", _default(CoreModel, "damping_n_s_per_m")),
        Field("mass_kg", MASS_KG, "M_c override; null = core density * volume.", "kg", _default(CoreModel, "mass_kg")),
        Field("series_stiffness_n_per_m", STIFFNESS_N_PER_M, "K_sc, a series core spring; null = infinite (no series spring).", "N/m", _default(CoreModel, "series_stiffness_n_per_m")),
    )
)

_MODEL = Block(
    (
        Field("formulas", Enum(("corrected", "paper")), "Element formulas: the corrected, dimensionally consistent forms of docs/model.md, or the paper's printed forms (comparison only).", None, _default(ModelOptions, "formulas")),
        Field("radius", Enum(("lamella_mid", "gap_mid")), "Radius R of a layer's fluid elements: the gap mid-radius for B, K_M and M_f (the default, which the whole-part solve supports), or the lamella mid-surface for every element (the paper's model; its presets' corners 12-32 % lower).", None, _default(ModelOptions, "radius")),
        Field("area", Enum(("per_layer", "common")), "Area A: per layer (2*pi*R_i*L) or one common area for all elements.", None, _default(ModelOptions, "area")),
        Field("lamella_mass", Enum(("series", "node", "none")), "Where the lamella mass sits: in the series branch (paper), on the lamella node to ground, or nowhere.", None, _default(ModelOptions, "lamella_mass")),
        Field("fluid_inertance", Boolean(), "Add the fluid inertance M_f to the series branch.", None, _default(ModelOptions, "fluid_inertance")),
        Field("lamella_bending", Boolean(), "Add the Morley bending term to K_L.", None, _default(ModelOptions, "lamella_bending")),
        Field("mechanical_length", Enum(("part", "cavity_span")), "Mechanical length L: the part length, or the cavity span (length minus both end caps).", None, _default(ModelOptions, "mechanical_length")),
        Field("squeeze_film", Enum(("open-ends", "sealed-ends")), "Squeeze-film resistance B: docs/model.md's closed form, whose pressure sin(pi z/L) vanishes at the ends (fluid free to leave), or the Reynolds equation solved with no flow through the end caps that seal every printed cavity.", None, _default(ModelOptions, "squeeze_film")),
        Field("elasticity", Enum(("lumped", "fe")), "Core and lamella stiffness: docs/model.md's closed forms (the core a plane-strain Michell tube plus an axial membrane term, each lamella Donnell's membrane, plus Morley bending with lamella_bending), or the finite-element values of pcprint validate (the core a 3D tube and each thick lamella clamped to the end caps, as printed; needs pip install \".[fe]\"; seconds per design).", None, _default(ModelOptions, "elasticity")),
        Field("load_angle_deg", FINITE, "Direction alpha of the squeeze, for the tie stiffness sum.", "deg", _default(ModelOptions, "load_angle_deg")),
        Field("core", _CORE_MODEL, "How the core's lumped terms are obtained; any explicit value overrides the derived one.", None, FILL),
    )
)

SPEC = Block(
    (
        Field("pcprint", Version(), f"Spec format version; must be {FORMAT_VERSION}."),
        Field("name", String(pattern=NAME_PATTERN, what="letters, digits, '.', '_' or '-', starting with a letter or digit"), "Design name, used for output files (out/<name>.stl). Default: the spec file's stem.", None, STEM),
        Field("description", String(), "Free text describing the design.", None, ""),
        Field("printer", String(nonempty=True, what="a printer profile id, e.g. form2"), "Printer profile id; the design-rule check validates it.", None, "form2"),
        Field("resin", ResinName(), "A resin library entry (pcprint resins): sets every lamella_material and fluid field, and print.resin, that the spec does not give itself (explicit fields win).", None, OMIT),
        Field("intended", _IntendedPaths(Enum(("lamella_material.modulus_pa", "lamella_material.density_kg_m3", "fluid.viscosity_pa_s", "fluid.density_kg_m3"))), "Material fields whose value is meant although it is far from every plausible one (no unit-slip warning, and pcprint check does not fail on it; docs/resins.md section 5).", None, OMIT),
        Field("length_mm", LENGTH_MM, "Overall length of the part along its axis (Z), end caps included.", "mm"),
        Field("end_cap_mm", LENGTH_MM, "Thickness of each of the two end caps that seal every cavity.", "mm"),
        Field(
            "core",
            Block(
                (
                    Field("radius_mm", LENGTH_MM, "Outer radius of the elastic core (the inner wall of layer 1's gap).", "mm"),
                    Field("bore_diameter_mm", LENGTH0_MM, "Diameter of the axial bore through the whole part (e.g. for a piezo cable); 0 = solid core.", "mm"),
                )
            ),
            "The elastic core inside layer 1.",
        ),
        Field("layers", Layers(Block(_LAYER_FIELDS), _LAYER_SHORTHAND), "The layers, innermost first; each is a fluid gap followed by the lamella around it. A list of {gap_mm, wall_mm}, or the shorthand {count, gap_mm, wall_mm}."),
        Field("ties", Ties(_TIES), "Radial spacer ties bridging every gap (printed designs), or none."),
        Field("matrix", Block((Field("modulus_pa", MODULUS_PA, "Young's modulus E_M of the continuous interlamellar matrix (K_M = E_M*A/H).", "Pa"),)), "Continuous interlamellar matrix (biological designs); only allowed with ties: none.", None, OMIT),
        Field(
            "lamella_material",
            Block(
                (
                    Field("modulus_pa", MODULUS_PA, "Young's modulus E_L of the cured lamella resin.", "Pa", BY_RESIN),
                    Field("density_kg_m3", DENSITY_KG_M3, "Density of the cured resin (lamellae and core).", "kg/m^3", BY_RESIN),
                    Field("poisson_ratio", Number(gt=-1, lt=0.5), "Poisson ratio of the cured resin (0.45 is an assumed value for flexible resin).", None, BY_RESIN),
                    Field("state", Enum(("post-cured", "green")), "Which cure state the modulus means when resin names a library entry: post-cured (the data sheets' values), or green, as printed and not post-cured (a sealed part keeps its fluid only if it is not post-cured normally; the entry's green-state modulus). Absent: the entry's modulus_pa (docs/resins.md section 3).", None, OMIT),
                )
            ),
            "Cured resin of the lamellae and core (required unless resin names a library entry, which fills in every field not given here).",
            None,
            BY_RESIN,
        ),
        Field(
            "fluid",
            Block(
                (
                    Field("viscosity_pa_s", VISCOSITY_PA_S, "Dynamic viscosity mu of the trapped liquid resin.", "Pa*s", BY_RESIN),
                    Field("density_kg_m3", DENSITY_KG_M3, "Density of the trapped liquid resin.", "kg/m^3", BY_RESIN),
                    Field("temperature_c", TEMPERATURE_C, "Operating temperature of the part (e.g. 33 on skin): the viscosity follows an Arrhenius law from its value at reference_temperature_c. Absent: the reference temperature (viscosity_pa_s as given; docs/resins.md section 7).", "degC", OMIT),
                    Field("reference_temperature_c", TEMPERATURE_C, "Temperature at which viscosity_pa_s holds. Absent: the resin entry's, else 22.", "degC", OMIT),
                    Field("activation_energy_j_mol", Number(gt=0, le=1e6), "Activation energy Ea of the viscosity's Arrhenius law mu(T) = mu_ref exp(Ea/R (1/T - 1/T_ref)). Absent: the resin entry's, else 51600 (a generic acrylate, confidence U).", "J/mol", OMIT),
                )
            ),
            "Uncured resin trapped in the gaps (required unless resin names a library entry: the same resin, uncured).",
            None,
            BY_RESIN,
        ),
        Field(
            "print",
            Block(
                (
                    Field("orientation", Enum(("axis-vertical", "axis-horizontal")), "Build orientation of the part's axis.", None, _default(PrintSettings, "orientation")),
                    Field("layer_height_mm", Number(gt=0, le=10), "Printer layer height.", "mm", _default(PrintSettings, "layer_height_mm")),
                    Field("resin", String(nonempty=True, what="a Formlabs material code, e.g. FLFL8001"), "Formlabs material code; null = unknown.", None, _default(PrintSettings, "resin")),
                )
            ),
            "Print settings.",
            None,
            FILL,
        ),
        Field(
            "mesh",
            Block(
                (
                    Field("chord_tolerance_mm", Number(ge=1e-6, le=1e3), "Maximum distance between a true circle and its tessellation; sets the segment count at each radius.", "mm", _default(MeshSettings, "chord_tolerance_mm")),
                    Field("max_triangles", Integer(ge=1, le=MAX_TRIANGLES), "Mesh size budget: specs whose triangle estimate exceeds it are refused (at most 10,000,000).", None, _default(MeshSettings, "max_triangles")),
                )
            ),
            "Tessellation settings.",
            None,
            FILL,
        ),
        Field("model", _MODEL, "Conventions of the frequency model (docs/model.md section 3); defaults are docs/model.md's.", None, FILL),
        Field(
            "meta",
            Block(
                (
                    Field("title", String(), "Human title.", None, OMIT),
                    Field("description", String(), "Longer description.", None, OMIT),
                    Field("source", String(), "Where the design comes from (e.g. the paper's section).", None, OMIT),
                    Field("tags", ListOf(String(nonempty=True, what="a tag")), "Tags for browsing presets.", None, OMIT),
                )
            ),
            "Descriptive metadata (presets).",
            None,
            OMIT,
        ),
        Field(
            "expect",
            Block(
                (
                    Field("cavities", Integer(ge=0), "Expected number of sealed cavities.", None, OMIT),
                    Field("fluid_ml", Range(NONNEG), "Expected total trapped fluid volume range.", "mL", OMIT),
                    Field("corner_hz", Range(POS), "Expected -3 dB point range.", "Hz", OMIT),
                    Field("rules", Enum(("pass", "fail")), "Expected design-rule check outcome.", None, OMIT),
                )
            ),
            "Expected results, checked by the preset test.",
            None,
            OMIT,
        ),
    )
)


def iter_fields(block: Block = SPEC, prefix: str = ""):
    """Every (path, Field) of the table; list items as ``layers.N``."""
    for f in block.fields:
        p = join(prefix, f.name)
        yield p, f
        t = f.type
        if isinstance(t, Layers):
            for sub in t.layer.fields:
                yield f"{p}.N.{sub.name}", sub
            for sub in t.shorthand.fields:
                yield f"{p}.{sub.name}", sub
                if isinstance(sub.type, Profile):
                    for pf in sub.type.children():
                        yield f"{p}.{sub.name}.{pf.name}", pf
        elif isinstance(t, Ties):
            yield from iter_fields(t.block, p)
        elif isinstance(t, Block):
            yield from iter_fields(t, p)


_ALL_PATHS: list[str] = []


def all_paths() -> list[str]:
    if not _ALL_PATHS:
        _ALL_PATHS.extend(p for p, _ in iter_fields())
    return _ALL_PATHS


def _digits(v: int) -> int:
    """Decimal digits of a non-negative integer, without str() (which refuses more than
    4300 digits: sys.get_int_max_str_digits)."""
    v = abs(int(v))
    if v < 10:
        return 1
    n = int(v.bit_length() * 0.30102999566398120) + 1  # upper estimate, then corrected
    while n > 1 and 10 ** (n - 1) > v:
        n -= 1
    return n
