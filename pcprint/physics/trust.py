"""The lumped model's trust region: is a design inside the domain its assumptions hold in?

Each assumption of docs/model.md is checked by one number against a threshold
(docs/model-notes.md, "The trust region", gives the thresholds and what they do to the
-3 dB point):

* ``thin_film`` - the squeeze film is thin against its radius: H / R_gap (gap width over
  the gap's mid radius) of every layer <= :data:`THRESHOLDS` ``thin_film``. Its effect:
  the corner with ``model.radius: gap_mid`` against the design's own (the model cannot
  say which radius a thick film acts at).
* ``membrane`` - each lamella is a thin shell: T / R (wall over its mid radius) of every
  layer. Effect: the corner with ``model.lamella_bending: true`` (Morley's term).
* ``long_cylinder`` - the cavity is long against the gap and the radius: the cavity span
  over the inner gap's mid radius, and over the widest gap. Effect: the corner with the
  other ``model.mechanical_length`` (part or cavity span: where the ends are).
* ``sealed_ends`` - the end caps do not change the film's resistance beyond what the
  arbiter sample covers: B sealed-ends over B open-ends of every gap (the outer gaps of a
  stack, wide against the length, have the largest), read at the radius the design's
  ``model.radius`` puts the film at, so its limit follows the convention
  (:data:`SEALED_ENDS_LIMITS`): at most 1.62 under the default ``gap_mid``, 1.932 under
  ``lamella_mid``. The verdicts promise a range of the lumped corner against the whole
  part's for the sample's groups ``1`` and ``2`` (32 designs, 28 with a whole-part corner;
  the ranges are those 28's extremes). The largest factor among the 28 is 1.6048 at the gap
  (1.9303 at the lamella; a 2-layer graded stack 1.85-2.4 mm, 15 mm long), and the next
  sampled design of those groups, 1.6411 (1.9346), has no whole-part corner: the limit is
  halfway between, so every design the promise was measured on is admitted and no factor the
  sample has not backed with a corner is. Of the 136 designs 57 are past 1.62 (28 past the
  2.0 held before, which was set on lamella-radius factors), none inside every other check
  (those 18 reach 1.28, the 2-layer preset): no sampled verdict changes; of the presets,
  4layer (1.98) now fails it, as it does under ``lamella_mid`` (2.21). The 28 admitted
  designs with a corner are -20.4 to +25.2 % from the whole part under ``gap_mid``, with no
  clear trend in the factor (correlation -0.22); the sealed-ends shift of every admitted
  design stays within -15.2 % (-25.2 % under ``lamella_mid``). The limit is the sample's
  edge, not a point past which the lumped corner is seen to depart: a design at 1.7 is
  unsampled, not known to be worse. ``bench/bench_arbiter.py`` (``sealed_limit``) derives
  both. Effect: the corner with the other ``model.squeeze_film``.
* ``whole_part_corner`` - the whole part has a -3 dB point under the oval load for the
  lumped corner to stand for: core radius over outer radius at least 0.36 (of the arbiter
  sample's 2- to 5-layer designs, 18 of 36 above it have one, 4 of 76 below it; above it
  15 of 19 two-layer designs, but only 3 of 17 with three or four layers), and at most two
  layers: a stack of three or more rises through 1/sqrt(2) only on a resonance's flank near
  10 kHz (14 of the 17 that pass the core ratio; also off the sample's ranges, e.g. 0.45 mm
  walls on a 3.77 mm core: 2 layers 1742 Hz against the lumped 1632, 3 and 4 layers a flank
  at 11 kHz). The core ratio is judged only inside the sample's ranges
  (``WHOLE_PART_RANGES``, the paper's materials, the default conventions but
  ``model.radius``); the layer count for every tied part (the printable family; a part
  without ties, as the biological one, is not judged by it). No alternative option removes it:
  ``pcprint response --model whole`` solves the part.
* ``fe_elasticity`` - the closed-form core stiffness against the finite-element one
  (``pcprint validate``): K_pc(fe) / K_pc(lumped), evaluated only when asked for (``fe=True``)
  or when the design uses ``model.elasticity: fe``, and the optional extra is installed.
  Effect: the corner with the other ``model.elasticity``.

The verdict is ``inside`` when every evaluated check passes, else ``outside`` (naming the
checks that fail). The thresholds are set from the arbiter sample (docs/model-notes.md,
"The arbiter sample"): thin_film's 0.45 is where 1-layer parts stop having a high-pass
whole-part corner (13 of 13 below, 1 of 11 above), sealed_ends and whole_part_corner as
above; membrane and long_cylinder keep their earlier values, which the sample does not
contradict. They exclude the short single-layer parts a bare corner search drifts to, where
the model's conventions alone move the corner by a factor of two or more, and the printed
stacks of three or more layers of the paper (Barrett-Snyder et al., *Micromachines* 12:574,
2021), whose whole part has no oval -3 dB point. Every verdict also says how far the whole
part's corner is expected from the lumped one (``whole_part``).
"""

from __future__ import annotations

import importlib.util
import math
from dataclasses import replace
from typing import Any

import numpy as np

from pcprint.design import Design

__lazy_modules__ = ["pcprint.physics.elements", "pcprint.physics.response"]
import pcprint.physics.elements as elements
import pcprint.physics.response as response

#: sealed_ends' limit per ``model.radius``: its number is the model's own factor, read at the
#: radius the convention puts the film at (smaller at the gap's mid radius), so the limit is
#: read there too. Each is halfway between the largest factor of the arbiter sample's designs
#: that back a verdict's promised range (groups ``1`` and ``2`` with a whole-part corner) and
#: the next sampled design of those groups (module docstring; ``bench_arbiter.sealed_limit``).
SEALED_ENDS_LIMITS: dict[str, float] = {"gap_mid": 1.62, "lamella_mid": 1.932}

#: check -> (how the number is compared, threshold)
THRESHOLDS: dict[str, tuple[str, float]] = {
    "thin_film": ("max", 0.45),          # H / R_gap, every layer
    "membrane": ("max", 0.2),            # T / R_lamella, every layer
    "long_cylinder_radius": ("min", 3.0),  # cavity span / inner gap's mid radius
    "long_cylinder_gap": ("min", 5.0),   # cavity span / widest gap
    "sealed_ends": ("max", SEALED_ENDS_LIMITS["gap_mid"]),  # B sealed / B open, every gap (the default's)
    "fe_elasticity": ("max", 1.25),      # K_pc(fe) / K_pc(lumped), and at least 1/1.25
    "whole_part_corner": ("min", 0.36),  # core radius / outer radius (within the arbiter sample's ranges)
    "whole_part_layers": ("max", 2),     # layers (everywhere: stacks of three or more have no oval corner)
}

ORDER = ("thin_film", "membrane", "long_cylinder", "sealed_ends", "whole_part_corner", "fe_elasticity")

#: The whole part's oval -3 dB point against the lumped one: the arbiter sample
#: (docs/model-notes.md, "The arbiter sample"; ``bench/bench_arbiter.py``: 120 seeded
#: designs of the printable family and 16 shallow 3- and 4-layer stacks of a targeted
#: draw, oval load, refine 0). Per group of designs
#: (:func:`whole_part_group`) and ``model.radius``: (designs sampled, designs whose whole
#: part has a high-pass -3 dB point, and over those the lumped corner over the whole
#: part's - 1 in per cent: median, lowest, highest; None where none has one).
WHOLE_PART_SAMPLE: dict[str, dict[str, tuple]] = {
    "1": {"lamella_mid": (13, 13, -27.0, -51.0, -11.0), "gap_mid": (13, 13, 13.0, -13.0, 22.0)},
    "2": {"lamella_mid": (19, 15, -30.0, -54.0, -2.0), "gap_mid": (19, 15, -4.0, -20.0, 25.0)},
    "3+": {"lamella_mid": (17, 3, -51.0, -61.0, -25.0), "gap_mid": (17, 3, -28.0, -38.0, 1.0)},
    "1 thick film": {"lamella_mid": (11, 1, -6.0, -6.0, -6.0), "gap_mid": (11, 1, 4.0, 4.0, 4.0)},
    "deep": {"lamella_mid": (76, 4, -35.0, -55.0, -20.0), "gap_mid": (76, 4, -16.0, -31.0, -2.0)},
}
#: what each group is, in a verdict's words
WHOLE_PART_GROUPS = {
    "1": "1-layer designs whose film passes thin_film",
    "2": "2-layer designs that pass whole_part_corner",
    "3+": "3- to 5-layer designs that pass whole_part_corner",
    "1 thick film": "1-layer designs whose film fails thin_film",
    "deep": "stacks of 2 to 5 layers whose core radius / outer radius fails whole_part_corner",
}
#: the ranges the sample covers (mm; the paper's Flexible resin and its fluid); outside them,
#: or with other conventions than the defaults (but model.radius), it says nothing
WHOLE_PART_RANGES = {"gap_mm": (1.2, 3.0), "wall_mm": (0.8, 1.5), "core_radius_mm": (3.0, 5.0),
                     "length_mm": (15.0, 30.0), "layers": (1, 5)}
WHOLE_PART_MATERIAL = {"modulus_pa": 5.5e6, "viscosity_pa_s": 4.5}
WHOLE_PART_REFERENCE = "docs/model-notes.md, The arbiter sample"

_WHAT = {
    "thin_film": "squeeze film thin against its radius: largest gap / gap mid radius",
    "membrane": "lamellae thin shells: largest wall / lamella mid radius",
    "long_cylinder_radius": "cavity long against its radius: cavity span / inner gap mid radius",
    "long_cylinder_gap": "cavity long against its gap: cavity span / widest gap",
    "sealed_ends": "end caps within the sampled effect on the film: B sealed-ends / B open-ends, every gap",
    "whole_part_corner": "the whole part has an oval -3 dB point: core radius / outer radius",
    "whole_part_layers": "the whole part has an oval -3 dB point: layers",
    "fe_elasticity": "closed-form core stiffness: K_pc finite elements / K_pc closed form",
}


def limit(key: str, design: Design | None = None) -> float:
    """The threshold of the check number ``key`` for ``design`` (sealed_ends' follows its
    ``model.radius``: :data:`SEALED_ENDS_LIMITS`); without a design, :data:`THRESHOLDS`'."""
    if key == "sealed_ends" and design is not None:
        return SEALED_ENDS_LIMITS[design.model.radius]
    return THRESHOLDS[key][1]


def _passes(key: str, value: float, lim: float | None = None) -> bool:
    how, default = THRESHOLDS[key]
    lim = default if lim is None else lim
    if key == "fe_elasticity":
        return 1.0 / lim <= value <= lim
    return value <= lim if how == "max" else value >= lim


def ratios(design: Design) -> dict[str, float]:
    """The numbers of the geometric checks and of the sealed-ends check (cheap: no response)."""
    layers = design.layers
    out = {
        "thin_film": max(la.gap_mm / la.gap_mid_radius_mm for la in layers),
        "membrane": max(la.wall_mm / la.lamella_mid_radius_mm for la in layers),
        "long_cylinder_radius": design.cavity_span_mm / layers[0].gap_mid_radius_mm,
        "long_cylinder_gap": design.cavity_span_mm / max(la.gap_mm for la in layers),
    }
    out["sealed_ends"] = max(sealed_factors(design))
    out["whole_part_corner"] = design.core_radius_mm / design.outer_radius_mm
    out["whole_part_layers"] = len(layers)
    return out


def sealed_factors(design: Design) -> list[float]:
    """B sealed-ends / B open-ends of every gap, inner to outer, exactly as the model
    computes it (``elements.sealed_ends_factor``) at the radius and over the length the
    design's options put it."""
    if design.model.mechanical_length == "cavity_span":
        length_mm, z0_mm = design.cavity_span_mm, 0.0
    else:
        length_mm, z0_mm = design.length_mm, design.end_cap_mm
    radii = np.array([la.gap_mid_radius_mm if design.model.radius == "gap_mid" else la.lamella_mid_radius_mm
                      for la in design.layers]) * 1e-3
    got = elements.sealed_ends_factor(radii, length_mm * 1e-3, z0_mm * 1e-3, (z0_mm + design.cavity_span_mm) * 1e-3)
    return [float(x) for x in np.atleast_1d(got)]


def _sampled(design: Design) -> str | None:
    """Why the arbiter sample does not cover ``design``, or None when it does."""
    rng = WHOLE_PART_RANGES
    checks = [("layers", len(design.layers)), ("core_radius_mm", design.core_radius_mm),
              ("length_mm", design.length_mm)]
    checks += [(k, getattr(la, k)) for la in design.layers for k in ("gap_mm", "wall_mm")]
    for key, value in checks:
        lo, hi = rng[key]
        if not lo - 1e-9 <= value <= hi + 1e-9:
            return f"{key} {value:g} is outside the sampled {lo:g}-{hi:g}"
    if not (math.isclose(design.lamella.modulus_pa, WHOLE_PART_MATERIAL["modulus_pa"], rel_tol=1e-6)
            and math.isclose(design.fluid.viscosity_pa_s, WHOLE_PART_MATERIAL["viscosity_pa_s"], rel_tol=1e-6)):
        return "the sample has the paper's materials only (E 5.5 MPa, viscosity 4.5 Pa s)"
    if design.model != type(design.model)(core=design.model.core, radius=design.model.radius):
        return "the sample has the default conventions only (but model.radius)"
    if design.ties is None:
        return "the sample has tied parts only"
    return None


def whole_part_group(design: Design) -> str:
    """The arbiter sample's group of ``design`` (a key of :data:`WHOLE_PART_SAMPLE`):
    ``deep`` (two or more layers, core radius / outer radius below the whole_part_corner
    threshold), ``1 thick film`` (one layer whose film fails thin_film), else by layer
    count ``1``, ``2``, ``3+``."""
    r = ratios(design)
    n = len(design.layers)
    if n >= 2 and not _passes("whole_part_corner", r["whole_part_corner"]):
        return "deep"
    if n == 1 and not _passes("thin_film", r["thin_film"]):
        return "1 thick film"
    return "1" if n == 1 else "2" if n == 2 else "3+"


def whole_part(design: Design) -> dict[str, Any]:
    """How far the whole part's oval -3 dB point is expected from the lumped one (the
    ``whole_part`` entry of the trust section): the arbiter sample's numbers for the
    design's group (:func:`whole_part_group`) and ``model.radius``, or why the sample does
    not cover it."""
    n = len(design.layers)
    out: dict[str, Any] = {"layers": n, "load": "oval", "reference": WHOLE_PART_REFERENCE}
    why = _sampled(design)
    if why is not None:
        out.update(sampled=False, group=None, designs=None, counterpart=None, expected_difference_pct=None,
                   statement=f"not sampled ({why}); pcprint response --model whole solves it")
        return out
    group = whole_part_group(design)
    total, with_corner, median, low, high = WHOLE_PART_SAMPLE[group][design.model.radius]
    what = WHOLE_PART_GROUPS[group]
    counterpart = with_corner * 2 > total
    out.update(sampled=True, group=group, designs=total, counterpart=counterpart,
               expected_difference_pct=None if median is None else {"median": median, "low": low, "high": high})
    if counterpart:
        out["statement"] = (f"lumped corner {low:+.0f} to {high:+.0f} % of the whole part's (median {median:+.0f} %; "
                            f"{with_corner} of {total} sampled {what} have one)")
    else:
        out["statement"] = (f"expected to have no high-pass -3 dB point: {total - with_corner} of {total} sampled "
                            f"{what} rise through 1/sqrt(2) only on a resonance's flank or not at all, so the "
                            "lumped corner has no counterpart")
    return out


def violations(design: Design) -> list[str]:
    """The checks ``design`` fails, cheap ones only (the search's filter: ``design --trust inside``)."""
    r = ratios(design)
    keys = ["thin_film", "membrane", "long_cylinder_radius", "long_cylinder_gap", "sealed_ends"]
    if _sampled(design) is None:  # the whole part's corner: the core ratio judged only where the sample says
        keys.append("whole_part_corner")
    if design.ties is not None:  # and the layer count for every tied (printable) part
        keys.append("whole_part_layers")
    return [k for k in keys if not _passes(k, r[k], limit(k, design))]


def _with(design: Design, **model) -> Design:
    return replace(design, model=replace(design.model, **model))


def _corner(design: Design, freq_hz=None) -> float | None:
    """The design's -3 dB point without its poles (``response.corners``: the same crossing
    to ``CORNER_RTOL``, the caller's grid ``freq_hz`` sampled too; docs/model-notes.md,
    Work bounds)."""
    with _quiet():
        return response.corners([design], freq_hz)[0]


class _quiet:
    def __enter__(self):
        self._old = np.seterr(all="ignore")

    def __exit__(self, *exc):
        np.seterr(**self._old)
        return False


def _shift(alt: float | None, base: float | None) -> float | None:
    if alt is None or base is None or base == 0:
        return None
    return alt / base - 1.0


def _fe_ratio(design: Design) -> tuple[float | None, str | None]:
    """K_pc(fe)/K_pc(lumped), or (None, why not)."""
    if importlib.util.find_spec("skfem") is None:
        return None, 'needs the finite-element extra (pip install "pcprint[fe]")'
    if not design.has_bore:
        return None, "a solid core keeps its closed form under elasticity: fe"
    if not elements.has_fe_stiffness():  # the room above hands the solver down (pcprint.api does)
        return None, "the finite-element solver was not handed down (import pcprint.continuum)"

    lumped = float(elements.network_elements(_with(design, elasticity="lumped")).batch.K_pc[0])
    fe = float(elements.network_elements(_with(design, elasticity="fe")).batch.K_pc[0])
    return fe / lumped, None


def assess(design: Design, *, fe: bool = False, effects: bool = True, corner_hz: float | None = None,
           freq_hz=None) -> dict[str, Any]:
    """The trust verdict of ``design`` (the ``trust`` section of every report).

    ``effects``: also the corner under each alternative convention (a few more responses);
    ``fe``: also the finite-element core check (seconds; always when the design uses
    ``model.elasticity: fe``). ``corner_hz``: the design's own corner, if known; ``freq_hz``:
    the grid it was found on (the report's), sampled by the alternatives' searches too, so
    the design and its alternatives see the same samples (default: the default grid)."""
    r = ratios(design)
    base = corner_hz if corner_hz is not None else (_corner(design, freq_hz) if effects else None)
    m = design.model

    other_len = "part" if m.mechanical_length == "cavity_span" else "cavity_span"
    other_sq = "open-ends" if m.squeeze_film == "sealed-ends" else "sealed-ends"
    other_radius = "lamella_mid" if m.radius == "gap_mid" else "gap_mid"
    shifts: dict[tuple, float | None] = {}
    if effects and base is not None:
        # the alternatives' corners in one vectorised batch (the page updates on every change)
        kws = [(("radius", other_radius),), (("lamella_bending", not m.lamella_bending),),
               (("mechanical_length", other_len),), (("squeeze_film", other_sq),)]
        with _quiet():  # only their corners: no poles (response.corners)
            got = response.corners([_with(design, **dict(kw)) for kw in kws], freq_hz)
        shifts = {kw: _shift(g, base) for kw, g in zip(kws, got)}

    def alt(**kw):
        key = tuple(kw.items())
        if key not in shifts:
            shifts[key] = _shift(_corner(_with(design, **kw), freq_hz), base) if effects and base is not None else None
        return shifts[key]

    checks: dict[str, Any] = {}

    def add(name, keys, effect, effect_option, note=None):
        items = []
        for k in keys:
            how, lim = THRESHOLDS[k][0], limit(k, design)
            items.append({"what": _WHAT[k], "value": r[k] if k in r else None,
                          "limit": lim, "kind": "at most" if how == "max" else "at least",
                          "passed": None if r.get(k) is None else _passes(k, r[k], lim)})
        passed = None if any(i["passed"] is None for i in items) else all(i["passed"] for i in items)
        checks[name] = {"passed": passed, "numbers": items, "corner_shift": effect, "alternative": effect_option}
        if note:
            checks[name]["note"] = note

    add("thin_film", ["thin_film"], alt(radius=other_radius), "model.radius=" + other_radius)
    add("membrane", ["membrane"], alt(lamella_bending=not m.lamella_bending),
        f"model.lamella_bending={'false' if m.lamella_bending else 'true'}")
    add("long_cylinder", ["long_cylinder_radius", "long_cylinder_gap"], alt(mechanical_length=other_len),
        f"model.mechanical_length={other_len}")
    add("sealed_ends", ["sealed_ends"], alt(squeeze_film=other_sq), f"model.squeeze_film={other_sq}")
    why = _sampled(design)
    if why is None:
        add("whole_part_corner", ["whole_part_corner", "whole_part_layers"], None, "pcprint response --model whole",
            note="the arbiter sample's stacks below the core ratio, and its stacks of three or more layers above "
                 "it but 3 of 17, have no high-pass -3 dB point under the oval load (docs/model-notes.md, The "
                 "arbiter sample)")
    elif design.ties is not None:
        add("whole_part_corner", ["whole_part_layers"], None, "pcprint response --model whole",
            note=f"the layer count only; core radius / outer radius not evaluated: not sampled ({why})")
    else:
        checks["whole_part_corner"] = {"passed": None, "numbers": [], "corner_shift": None,
                                       "alternative": "pcprint response --model whole",
                                       "note": f"not evaluated: not sampled ({why})"}
    if fe or m.elasticity == "fe":
        ratio, why = _fe_ratio(design)
        r["fe_elasticity"] = ratio
        other_el = "lumped" if m.elasticity == "fe" else "fe"
        eff = alt(elasticity=other_el) if ratio is not None else None
        add("fe_elasticity", ["fe_elasticity"], eff, f"model.elasticity={other_el}", note=why)
    else:
        checks["fe_elasticity"] = {"passed": None, "numbers": [], "corner_shift": None,
                                   "alternative": "model.elasticity=fe",
                                   "note": "not evaluated (model.elasticity: lumped); pcprint validate gives the "
                                           "finite-element values, design evaluates it for its winner"}
    failed = [k for k in ORDER if checks[k]["passed"] is False]
    return {
        "verdict": "outside" if failed else "inside",
        "failed": failed,
        "checks": checks,
        "reference": "docs/model-notes.md, The trust region",
        "whole_part": whole_part(design),
    }


def summary_line(trust: dict[str, Any]) -> str:
    """One line: the verdict and each check's number (the human output)."""
    parts = []
    for name in ORDER:
        c = trust["checks"][name]
        if c["passed"] is None and not c["numbers"]:
            continue
        nums = ", ".join(
            f"{'-' if n['value'] is None else format(n['value'], '.3g')}"
            f"{' <= ' if n['kind'] == 'at most' else ' >= '}{n['limit']:g}" for n in c["numbers"])
        mark = "ok" if c["passed"] else ("FAIL" if c["passed"] is not None else
                                         f"not judged: {c['note']}" if c.get("note") else "not judged")
        shift = c["corner_shift"]
        eff = f", {c['alternative']} moves the corner {shift * 100:+.0f} %" if shift is not None else ""
        parts.append(f"{name} {nums} {mark}{eff}")
    head = "inside" if trust["verdict"] == "inside" else "OUTSIDE (" + ", ".join(trust["failed"]) + ")"
    tail = f"; whole part (oval load): {trust['whole_part']['statement']}" if "whole_part" in trust else ""
    return f"model trust region: {head}; " + "; ".join(parts) + tail


def _isfinite(x) -> bool:
    return x is not None and math.isfinite(x)
