"""Monte Carlo uncertainty of a predicted response (docs/calibration.md section 5).

``PATH=20%`` (or ``PATH=±20%``, ``PATH=+-20%``) gives a spec value a spread of 20 %. Each
uncertain value is drawn independently:

* **lognormal** when the value is positive and its field cannot be negative (moduli,
  viscosities, densities, sizes): ``ln p ~ N(ln p0, s^2)``
  with ``s = x / 100``, so the median is the nominal value, the relative standard
  deviation is ``sqrt(exp(s^2) - 1)`` (20.2 % for 20 %), and no sample is ever negative;
* **normal** otherwise (a Poisson ratio, an angle): ``p ~ N(p0, (x/100 |p0|)^2)``.

Samples are clipped into the field's validity range (the count is reported), designs that
cannot exist (a bore wider than its core) are dropped (counted too), and every sample is
evaluated with the vectorised model (its curve, static level and -3 dB point:
:func:`pcprint.physics.response.corners_on_grid`, no poles), in chunks so memory stays bounded. The corner's 95 % interval is the 2.5th and 97.5th
percentile of the sampled corners; the band is the same percentiles of |T| in dB at every
grid frequency. Deterministic for a given ``seed`` (numpy's PCG64).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, Callable, Sequence

import numpy as np

from pcprint import checks
from pcprint.calibrate import params as _params
from pcprint.design import Design
from pcprint.errors import SpecError
from pcprint.spec.feasibility import problems

import copy
from pcprint import physics

__lazy_modules__ = [
    "pcprint.physics.response", "pcprint.resins", "pcprint.calibrate.lab", "pcprint.slicing",
    "pcprint.slicing.as_printed", "pcprint.physics.trust",
]
import pcprint.physics.response as response
import pcprint.resins as resins
import pcprint.calibrate.lab as lab
import pcprint.slicing as slicing
import pcprint.slicing.as_printed as slicing_as_printed
import pcprint.physics.trust as physics_trust

DEFAULT_SAMPLES = 1000
MAX_SAMPLES = 100_000
MAX_PERCENT = 100.0
#: designs evaluated per batch (fewer when designs x points x layers would pass
#: pcprint.physics.MAX_BATCH_CELLS)
CHUNK = 1000
#: draws made or evaluated between two asks of a run's ``should_stop`` (:class:`Stopped`):
#: about 20 ms of work for 5layer on one core, so a page's superseded interval ends that soon
STOP_CHUNK = 250
EXPECTED = "PATH=X% with 0 < X <= 100, e.g. fluid.viscosity_pa_s=20% (also ±20%)"


class Stopped(Exception):
    """A Monte Carlo run told to stop (its ``should_stop`` answered true), raised between
    batches of :data:`STOP_CHUNK` draws: a caller that has gone waits at most one batch.
    Nothing of the run is kept (an interval stopped is not remembered)."""


def _ask(should_stop: Callable[[], bool] | None) -> None:
    if should_stop is not None and should_stop():
        raise Stopped()


@dataclass(frozen=True)
class Spread:
    path: str
    percent: float
    nominal: float
    distribution: str  # "lognormal" | "normal"


def parse_uncertainty(text: str, design: Design, option: str = "--uncertainty") -> Spread:
    """``PATH=20%`` / ``PATH=±20%`` / ``PATH=+-20%`` -> :class:`Spread` (SpecError, exit 2)."""
    path, eq, raw = text.partition("=")
    path = path.strip()
    if not eq or not path:
        raise SpecError(f"cannot parse {text!r}", file=option, expected=EXPECTED)
    r = raw.strip()
    for prefix in ("±", "+-", "+/-"):
        if r.startswith(prefix):
            r = r[len(prefix):].strip()
            break
    if not r.endswith("%"):
        raise SpecError(f"{raw.strip()!r} is not a percentage", file=f"{option} {text}", expected=EXPECTED)
    try:
        x = float(r[:-1])
    except ValueError:
        x = math.nan
    if not (math.isfinite(x) and 0 < x <= MAX_PERCENT):
        raise SpecError(f"{raw.strip()!r} is not a spread", file=f"{option} {text}", expected=EXPECTED)
    value = _params.check_path(design, path, option)
    lo, _, _, _ = _params.bounds(path)
    dist = "lognormal" if value > 0 and lo >= 0 else "normal"
    if value == 0:
        raise SpecError("the value is 0: a relative spread of it is 0", file=f"{option} {text}",
                        expected="a field with a nonzero value")
    return Spread(path=path, percent=x, nominal=value, distribution=dist)


@dataclass
class Uncertainty:
    spreads: list[Spread]
    samples: int
    seed: int
    used: int
    clipped: int
    dropped: int
    corner_hz_nominal: float | None
    corners: np.ndarray  # (used,), NaN where a sample has no corner
    static_db: np.ndarray
    freq_hz: np.ndarray
    db_lo: np.ndarray  # 2.5th percentile of |T| in dB per frequency
    db_hi: np.ndarray  # 97.5th
    kept: np.ndarray | None = None  # the index of each used draw among the samples drawn

    @property
    def corner_hz_ci95(self) -> list[float] | None:
        c = self.corners[np.isfinite(self.corners)]
        if c.size == 0:
            return None
        lo, hi = np.percentile(c, [2.5, 97.5])
        return [float(lo), float(hi)]

    def summary(self) -> dict[str, Any]:
        c = self.corners[np.isfinite(self.corners)]
        s = self.static_db[np.isfinite(self.static_db)]
        return {
            "method": "Monte Carlo: independent draws, lognormal (median = nominal, sd of ln p = X/100) for "
                      "values that cannot be negative, normal (sd = X/100 |p|) otherwise; 95 % = 2.5th-97.5th "
                      "percentile",
            "parameters": [{"path": s_.path, "percent": s_.percent, "nominal": s_.nominal,
                            "distribution": s_.distribution} for s_ in self.spreads],
            "samples": self.samples,
            "seed": self.seed,
            "used": self.used,
            "clipped": self.clipped,
            "dropped": self.dropped,
            "corner_hz_median": float(np.median(c)) if c.size else None,
            "corner_hz_ci95": self.corner_hz_ci95,
            "corner_missing": int(self.used - c.size),
            "static_db_ci95": [float(x) for x in np.percentile(s, [2.5, 97.5])] if s.size else None,
        }


def sample_designs(design: Design, spreads: Sequence[Spread], samples: int, seed: int, z=None,
                   kept: list[int] | None = None, should_stop: Callable[[], bool] | None = None):
    """(designs, clipped count, dropped count): the Monte Carlo draws as Designs. ``z``
    (samples x spreads standard normals) replaces the seed's own draws: the parts of
    :func:`corner_interval` reuse the whole interval's (common random numbers). ``kept``,
    a list, receives the index of every draw kept. ``should_stop`` is asked before every
    :data:`STOP_CHUNK` designs are made (true raises :class:`Stopped`); the designs are the
    same whatever the batches."""
    if not 1 <= samples <= MAX_SAMPLES:
        raise SpecError(f"{samples} samples", file="--samples", expected=f"1 to {MAX_SAMPLES}")
    paths = [s.path for s in spreads]
    if len(set(paths)) != len(paths):
        dup = next(p for p in paths if paths.count(p) > 1)
        raise SpecError(f"{dup} is given twice", file="--uncertainty", expected="one --uncertainty per field")
    if z is None:
        z = np.random.default_rng(seed).standard_normal((samples, len(spreads)))
    cols = []
    clipped = 0
    for k, s in enumerate(spreads):
        sd = s.percent / 100.0
        if s.distribution == "lognormal":
            x = s.nominal * np.exp(sd * z[:, k])
        else:
            x = s.nominal + sd * abs(s.nominal) * z[:, k]
        lo, hi, lo_open, hi_open = _params.bounds(s.path)
        lo_in = np.nextafter(lo, math.inf) if lo_open else lo
        hi_in = np.nextafter(hi, -math.inf) if hi_open else hi
        out = (x < lo_in) | (x > hi_in)
        clipped += int(out.sum())
        cols.append(np.clip(x, lo_in, hi_in))
    x = np.stack(cols, axis=1)
    designs, dropped = [], 0
    step = max(x.shape[0], 1) if should_stop is None else STOP_CHUNK
    for start in range(0, x.shape[0], step):
        _ask(should_stop)
        for i, d in enumerate(_params.substitute_rows(design, paths, x[start:start + step]), start):
            if next(iter(problems(d, mesh=False)), None) is not None:
                dropped += 1
                continue
            designs.append(d)
            if kept is not None:
                kept.append(i)
    return designs, clipped, dropped


def check_size(samples: int, points: int) -> None:
    """Refuse (exit 2) more draws x grid points than the band can hold in memory."""
    if samples * points > physics.MAX_BATCH_CELLS:  # the band holds every draw's curve
        raise SpecError(f"{samples} samples x {points} points = {samples * points:,} values", file="--samples",
                        expected=f"at most {physics.MAX_BATCH_CELLS:,}: fewer --samples or fewer --points")


def monte_carlo(design: Design, spreads: Sequence[Spread], freq_hz=None, *, samples: int = DEFAULT_SAMPLES,
                seed: int = 0, nominal_corner_hz: float | None = None, z=None,
                should_stop: Callable[[], bool] | None = None) -> Uncertainty:
    """Sample the spreads, evaluate every draw, and summarise (see the module docstring);
    ``z``: the draws' standard normals, as :func:`sample_designs`. ``should_stop`` (a
    callable answering a bool) is asked between batches of at most :data:`STOP_CHUNK` draws,
    made or evaluated: true raises :class:`Stopped`. The numbers do not depend on the
    batches (each draw is evaluated on its own), so they are those of a run without it."""
    f = response._grid(freq_hz)
    check_size(samples, f.size)
    physics.check_draws(design, samples, f.size)  # the draws' corner searches: refused before any is drawn
    kept: list[int] = []
    designs, clipped, dropped = sample_designs(design, spreads, samples, seed, z=z, kept=kept, should_stop=should_stop)
    chunk = max(1, min(CHUNK if should_stop is None else STOP_CHUNK,
                       physics.MAX_BATCH_CELLS // (f.size * max(len(design.layers), 1))))
    corners = np.full(len(designs), np.nan)
    static = np.full(len(designs), np.nan)
    db = np.empty((len(designs), f.size))
    with np.errstate(all="ignore"):
        for lo in range(0, len(designs), chunk):
            _ask(should_stop)
            # a draw needs its corner, static level and curve, not its poles: the pole-free
            # corner search (response.chain_corners; docs/model-notes.md, Work bounds)
            t, st, c = response.corners_on_grid(designs[lo:lo + chunk], f)
            hi = lo + t.shape[0]
            corners[lo:hi] = c
            static[lo:hi] = np.where(np.isfinite(st) & (st > 0), 20.0 * np.log10(np.where(st > 0, st, 1.0)), np.nan)
            db[lo:hi] = 20.0 * np.log10(np.abs(t))
        if designs:
            lo_db, hi_db = np.nanpercentile(np.where(np.isfinite(db), db, np.nan), [2.5, 97.5], axis=0)
        else:
            lo_db = hi_db = np.full(f.size, np.nan)
    if nominal_corner_hz is None:
        nominal_corner_hz = response.corners([design], f)[0]
    return Uncertainty(spreads=list(spreads), samples=samples, seed=seed, used=len(designs), clipped=clipped,
                       dropped=dropped, corner_hz_nominal=nominal_corner_hz, corners=corners, static_db=static,
                       freq_hz=f, db_lo=lo_db, db_hi=hi_db, kept=np.array(kept, dtype=int))


# ---- the corner under the resin's stated uncertainty and the printer's tolerance ------------
#: relative spread (sd of ln, %) of a resin library value by its confidence tag
#: (docs/resins.md section 6: pcprint's reading of the tags, not a published figure)
CONFIDENCE_SPREAD_PCT = {"P": 5.0, "S": 10.0, "I": 20.0, "U": 50.0}
#: the resin values sampled (the Poisson ratio is not: 0.45 sits next to the 0.5 limit)
RESIN_PATHS = ("lamella_material.modulus_pa", "lamella_material.density_kg_m3", "fluid.viscosity_pa_s",
               "fluid.density_kg_m3")
#: draws of :func:`corner_interval` by default: the 95 % ends' Monte Carlo error (one sd,
#: relative) is then within 1 % (docs/resins.md section 6: 0.8 % for 3layer by the
#: order-statistic estimate, 0.7 % between seeds; the interval states its own,
#: ``ends_mc_error_pct``)
INTERVAL_SAMPLES = 4000
#: draws of :func:`printer_spread_pct`, which a search runs per candidate (``design
#: --max-spread-pct``): the ends' Monte Carlo error is about 2 % there
SEARCH_SAMPLES = 400
#: the exposure constants' spread (sd of ln, %) by confidence tag: a resin's Dp with no
#: measurement (U) is one lab's draw from the interlaboratory scatter (NIST-WC: 7x over 24
#: labs, about +-2 sd, so sd ~ ln 7 / 3.9 = 50 %); a published single-lab measurement (S)
#: half that; a standardised one (P) the standardised labs' agreement (NIST-WC: 5.5 %)
EXPOSURE_SPREAD_PCT = {"P": 5.5, "S": 25.0, "I": 35.0, "U": 50.0}


def printed_sizes(design: Design) -> list[tuple[str, float]]:
    out = [("length_mm", design.length_mm), ("end_cap_mm", design.end_cap_mm),
           ("core.radius_mm", design.core_radius_mm)]
    for i, layer in enumerate(design.layers):
        out += [(f"layers.{i}.gap_mm", layer.gap_mm), (f"layers.{i}.wall_mm", layer.wall_mm)]
    if design.ties is not None and design.ties.per_ring > 0 and design.ties.rings > 0:
        out.append(("ties.diameter_mm", design.ties.diameter_mm))
    if design.has_bore:
        out.append(("core.bore_diameter_mm", design.bore_diameter_mm))
    return out


def robust_spreads(design: Design, profile=None) -> tuple[list[Spread], dict[str, Any]]:
    """The spreads of :func:`corner_interval` and where each comes from.

    * resin: the library entry the spec names (``resin:``), else the one whose Formlabs code
      is ``print.resin``; each value's confidence tag gives its spread
      (:data:`CONFIDENCE_SPREAD_PCT`), a lab's measured value (``M``) its measured spread
      (:func:`pcprint.calibrate.lab.spread_pct`); with no library entry every value is ``U``;
    * printer: every printed size d (gaps, walls, core, length, caps, ties, bore) with a 95 %
      bound of max(``dimensional_tolerance_pct`` x d, ``dimensional_tolerance_floor``) from
      the printer profile, i.e. sd = bound / 1.96 (lognormal); none when the design fails
      the printer's spec rules (it cannot be printed: the biological design)."""
    entry = None
    name = design.spec.get("resin")
    if name is not None:
        entry = resins.get(name)
    elif design.print.resin is not None:
        entry = resins.by_code(design.print.resin)
    spreads: list[Spread] = []
    resin_rows = []
    key_of = {path: key for key, (_, path) in resins.VALUES.items()}
    prof = checks.resolve_profile(design, profile)
    # a design the printer cannot make (e.g. the biological one) has no printer tolerance,
    # and no resin uncertainty for a value that is not its library resin's
    printable = checks.run_checks(design, printer=prof.name).passed
    resin_paths = []
    made_of_resin = entry is not None and (design.spec.get("resin") is not None or all(
        math.isclose(entry.values[key_of[p]].value, _params.get_value(design, p), rel_tol=1e-9)
        for p in RESIN_PATHS if entry.values.get(key_of[p]) is not None))
    for path in RESIN_PATHS:
        nominal = _params.get_value(design, path)
        lib = entry.values[key_of[path]] if entry is not None else None
        same = lib is not None and math.isclose(lib.value, nominal, rel_tol=1e-9)
        if not printable and not (same and made_of_resin):
            # not printed: its materials are a resin's only where it names the entry (resin:)
            # or has every value of it (an oversized part of that resin); the biological
            # design's are tissue's: no resin spread
            continue
        resin_paths.append(path)
        # the library's confidence describes the library's value, not another one
        conf = lib.confidence if lib is not None and math.isclose(lib.value, nominal, rel_tol=1e-9) else "U"
        # a lab's measured value (confidence M) brings its measured spread (docs/coupons.md)
        pct = lab.spread_pct(entry, key_of[path]) if conf == "M" else CONFIDENCE_SPREAD_PCT[conf]
        spreads.append(Spread(path=path, percent=pct, nominal=nominal, distribution="lognormal"))
        resin_rows.append({"path": path, "confidence": conf, "percent": pct})
    f = design.fluid
    if resin_paths and f.operating_temperature_c != f.reference_temperature_c:
        # away from its reference temperature the viscosity carries its activation energy's
        # uncertainty too (docs/resins.md section 7)
        path = "fluid.activation_energy_j_mol"
        lib = entry.values.get("viscosity_activation_energy_j_mol") if entry is not None else None
        conf = lib.confidence if lib is not None and math.isclose(lib.value, f.activation_energy_j_mol, rel_tol=1e-9) else "U"
        pct = CONFIDENCE_SPREAD_PCT[conf]
        resin_paths.append(path)
        spreads.append(Spread(path=path, percent=pct, nominal=f.activation_energy_j_mol, distribution="lognormal"))
        resin_rows.append({"path": path, "confidence": conf, "percent": pct})
    rel = prof.value("dimensional_tolerance_pct") / 100.0
    floor = prof.value("dimensional_tolerance_floor")
    for path, size in printed_sizes(design) if printable else ():
        bound = max(rel * size, floor)
        spreads.append(Spread(path=path, percent=100.0 * bound / 1.96 / size, nominal=size,
                              distribution="lognormal"))
    about = {
        "resin": entry.name if entry is not None and any(r["confidence"] != "U" or entry.values[key_of[r["path"]]].confidence == "U"
                                                         for r in resin_rows if r["path"] in key_of
                                                         if math.isclose(entry.values[key_of[r["path"]]].value,
                                                                         _params.get_value(design, r["path"]),
                                                                         rel_tol=1e-9)) else None,
        "resin_values": resin_rows,
        "printer": prof.name,
        "dimensional_tolerance_pct": prof.value("dimensional_tolerance_pct"),
        "dimensional_tolerance_floor_mm": floor,
        "printable": printable,
        "sizes": [p for p, _ in printed_sizes(design)] if printable else [],
        "n_resin": len(resin_paths),
    }
    return spreads, about


def ends_mc_error_pct(corners) -> list[float] | None:
    """The Monte Carlo error of the 95 % interval's two ends (one standard deviation,
    % of each end), distribution-free: the 2.5th percentile of n draws is the order
    statistic of rank n p, whose rank scatters by d = sqrt(n p (1 - p)) between seeds; the
    sorted draws' slope per rank, taken over +-2 d ranks about it (a steadier estimate than
    over +-d), times d is the end's standard error."""
    c = np.sort(np.asarray(corners, float)[np.isfinite(corners)])
    n = c.size
    if n < 2:
        return None
    out = []
    for p in (0.025, 0.975):
        d = math.sqrt(n * p * (1.0 - p))
        lo, hi = max(0, math.floor(n * p - 2 * d)), min(n - 1, math.ceil(n * p + 2 * d))
        end = float(np.percentile(c, 100.0 * p))
        out.append(100.0 * (c[hi] - c[lo]) / (hi - lo) * d / end if end and hi > lo else math.inf)
    return out


def exposure_spreads(design: Design, profile=None) -> list[dict[str, Any]]:
    """The exposure constants of the printed part with their spread (sd of ln, %):
    the resin's Dp and Ec (its library entry, :data:`EXPOSURE_SPREAD_PCT` by their tag;
    none with no entry: U) and the printer's cure-depth ratio (its profile's tag,
    :data:`CONFIDENCE_SPREAD_PCT`)."""
    entry = _entry(design)
    prof = checks.resolve_profile(design, profile)
    rows = []
    for key in ("penetration_depth_mm", "critical_exposure_mj_cm2"):
        v = entry.values[key] if entry is not None else None
        conf = v.confidence if v is not None else "U"
        pct = lab.spread_pct(entry, key) if conf == "M" else EXPOSURE_SPREAD_PCT[conf]  # a lab's: its measured spread
        rows.append({"constant": key, "value": v.value if v is not None else None, "confidence": conf,
                     "percent": pct, "from": entry.name if entry is not None else None})
    lim = prof.limit("cure_depth_ratio")
    pct = lab.limit_spread_pct(prof, "cure_depth_ratio") if lim.confidence == "M" else CONFIDENCE_SPREAD_PCT[lim.confidence]
    rows.append({"constant": "cure_depth_ratio", "value": lim.value, "confidence": lim.confidence,
                 "percent": pct, "from": prof.name})
    return rows


def exposure_elasticities(design: Design, part, model, profile, corner_hz: float, freq_hz=None) -> list[dict[str, Any]]:
    """How the printed part's -3 dB point moves with each exposure constant: the rows of
    :func:`exposure_spreads` with ``elasticity`` d ln(corner) / d ln(constant), from one
    more slice of ``part`` per constant with it raised by its spread (a secant over one
    standard deviation in ln p). Ec needs no slice: the exposure is set from the
    cure-depth ratio, E0 = Ec exp(ratio h / Dp), so every dose is relative to Ec and the
    printed geometry does not move with it (elasticity 0)."""
    rows = exposure_spreads(design, profile)
    attr = {"penetration_depth_mm": "penetration_depth_mm", "cure_depth_ratio": "cure_depth_ratio"}
    for row in rows:
        row["elasticity"] = 0.0
        name = attr.get(row["constant"])
        if name is None or not corner_hz:
            continue
        step = row["percent"] / 100.0
        moved = dataclasses.replace(model, **{name: getattr(model, name) * math.exp(step)})
        sliced = slicing.slice_part(part, moved, z_overcure_allowance_mm=profile.value("z_overcure_allowance"))
        printed, _ = slicing_as_printed.as_printed_design(design, sliced)
        c = response.corners([printed], response._grid(freq_hz))[0] if printed is not None else None
        # a cavity that cures shut at +1 sd: the corner has no finite slope there; say so
        row["elasticity"] = math.log(c / corner_hz) / step if c else math.nan
        row["value"] = getattr(model, name)
    return rows


def _entry(design: Design):
    name = design.spec.get("resin")
    if name is not None:
        return resins.get(name)
    return resins.by_code(design.print.resin) if design.print.resin is not None else None


def corner_interval(design: Design, *, samples: int | None = None, seed: int = 0, profile=None,
                    nominal_corner_hz: float | None = None, as_printed: dict[str, Any] | None = None,
                    model_form: bool = True, should_stop: Callable[[], bool] | None = None) -> dict[str, Any]:
    """The 95 % interval of :func:`_corner_interval` (``samples`` None:
    :data:`INTERVAL_SAMPLES`), remembered per design, draws and printer profile name: a
    page or a test asking again for the same part pays once (a copy is returned).
    ``model_form``: the model-form part (:func:`model_form_part`) in the interval (the
    default) or left out (``parts.model_form`` then says so, the total is the resin's and
    the printer's alone). ``should_stop``: as :func:`monte_carlo` (a stopped run raises
    :class:`Stopped` and is not remembered; an interval remembered is returned at once)."""
    if samples is None:
        # the default, or as many draws as the work bound admits for a spec of many layers
        # (1000 layers: 996); the interval states its Monte Carlo error either way
        fits = physics.MAX_DRAW_CELLS // (max(len(design.layers), 1) * (2 + physics.DRAW_SEARCH_SAMPLES))
        samples = max(10, min(INTERVAL_SAMPLES, fits))
    if profile is not None and not isinstance(profile, str):
        return with_model_form(_corner_interval(design, samples=samples, seed=seed, profile=profile,
                                                nominal_corner_hz=nominal_corner_hz, as_printed=as_printed,
                                                should_stop=should_stop),
                               design, model_form)
    key_ap = None
    if as_printed:
        key_ap = (as_printed.get("corner_hz"), tuple((r["constant"], r["elasticity"], r["percent"])
                                                     for r in as_printed.get("exposure_elasticities") or ()))
    key = (design, design.spec.get("resin"), samples, seed, profile, nominal_corner_hz, key_ap)
    if key not in _INTERVALS:
        _INTERVALS[key] = _corner_interval(design, samples=samples, seed=seed, profile=profile,
                                           nominal_corner_hz=nominal_corner_hz, as_printed=as_printed,
                                           should_stop=should_stop)
        while len(_INTERVALS) > _INTERVALS_KEPT:
            _INTERVALS.pop(next(iter(_INTERVALS)))
    return with_model_form(copy.deepcopy(_INTERVALS[key]), design, model_form)


#: the intervals :func:`corner_interval` remembers (oldest first), and how many
_INTERVALS: dict = {}
_INTERVALS_KEPT = 64


def _corner_interval(design: Design, *, samples: int = INTERVAL_SAMPLES, seed: int = 0, profile=None,
                     nominal_corner_hz: float | None = None, as_printed: dict[str, Any] | None = None,
                     should_stop: Callable[[], bool] | None = None) -> dict[str, Any]:
    """The 95 % interval of the design's -3 dB point under the resin's stated uncertainty
    and the printer's (Monte Carlo, :func:`monte_carlo`).

    Returns ``corner_hz_ci95`` ([lo, hi] or None), ``spread_pct`` (the interval's width over
    the nominal corner, %), ``parts`` (the same for the resin alone and the printer alone:
    the same draws, the other part held at nominal), ``corner_hz_nominal``, ``samples``,
    ``seed``, ``used``, ``dropped``, ``ends_mc_error_pct`` (:func:`ends_mc_error_pct`) and
    ``sources`` (see :func:`robust_spreads`). A design that is not printable and names no
    resin entry has no stated uncertainty: ``corner_hz_ci95`` None with a ``reason``.

    ``as_printed`` (the part as the printer makes it: ``corner_hz`` and the exposure
    elasticities of :func:`exposure_elasticities`) centres the interval on the printed
    part: every draw's corner is scaled by the as-printed / CAD ratio, and the printer's
    part also carries the exposure constants (Dp, Ec, the cure-depth ratio), each drawn
    lognormal with its spread and propagated through its elasticity (``centre``:
    ``as-printed``; else ``cad``)."""
    spreads, about = robust_spreads(design, profile)
    n_resin = about["n_resin"]
    exposure = as_printed.get("exposure_elasticities") if as_printed else None
    centre = "as-printed" if as_printed and as_printed.get("corner_hz") else "cad"
    base = {"samples": samples, "seed": seed, "sources": about, "centre": centre,
            "method": "Monte Carlo, independent lognormal draws (the parts reuse the whole interval's draws); "
                      "95 % = 2.5th-97.5th percentile"}
    if not spreads:
        return _no_uncertainty(base, about, nominal_corner_hz)
    grid = np.array([1.0, 10.0])
    scale, drawn = 1.0, design
    if design.model.elasticity == "fe":
        # a finite-element solve per draw would take minutes: the draws use the closed-form
        # elasticity, and the interval is scaled by the nominal design's FE / closed-form corner
        drawn = dataclasses.replace(design, model=dataclasses.replace(design.model, elasticity="lumped"))
        fe_hz = nominal_corner_hz if nominal_corner_hz is not None else response.corners([design], grid)[0]
        lumped_hz = response.corners([drawn], grid)[0]
        if fe_hz is not None and lumped_hz:
            scale = fe_hz / lumped_hz
        about["elasticity_draws"] = "lumped, scaled by the nominal design's finite-element / closed-form corner"
        about["fe_scale"] = scale
        nominal_corner_hz = lumped_hz
    cad_hz = nominal_corner_hz if nominal_corner_hz is not None else response.corners([drawn], grid)[0]
    cad_shown = cad_hz * scale if cad_hz else None  # the CAD corner (FE-scaled where the spec asks for FE)
    if centre == "as-printed" and cad_hz:
        scale = as_printed["corner_hz"] / cad_hz
    z_geo = np.random.default_rng(seed).standard_normal((samples, len(spreads)))  # the CAD interval's own draws
    shift = _exposure_shift(exposure, samples, seed)
    if exposure:
        base["exposure_cures_shut"] = [r["constant"] for r in exposure if not math.isfinite(r["elasticity"])]

    def run(sub: slice, with_exposure: bool):
        u = monte_carlo(drawn, spreads[sub], grid, samples=samples, seed=seed, nominal_corner_hz=cad_hz,
                        z=z_geo[:, sub], should_stop=should_stop)
        c = u.corners * scale
        if with_exposure and exposure:
            c = c * np.exp(shift[u.kept])  # each kept draw with its own exposure draws
        return u, c

    total_u, total_c = run(slice(0, None), True)
    nominal = cad_hz * scale if cad_hz else None
    interval = _percentiles

    def width(ci):
        return None if ci is None or not nominal else 100.0 * (ci[1] - ci[0]) / nominal

    ci = interval(total_c)
    parts = {}
    for name, sub, with_exp in (("resin", slice(0, n_resin), False), ("printer", slice(n_resin, None), True)):
        if not spreads[sub] and not (with_exp and exposure):
            parts[name] = {"corner_hz_ci95": None, "spread_pct": None}
            continue
        if not spreads[sub]:  # the exposure constants alone: the nominal geometry, shifted
            c = nominal * np.exp(shift) if nominal else np.array([np.nan])
        elif spreads[sub] == spreads and not (exposure and not with_exp):
            c = total_c
        else:
            c = run(sub, with_exp)[1]
        pc = interval(c)
        parts[name] = {"corner_hz_ci95": pc, "spread_pct": width(pc)}
    if exposure:
        pc = interval(nominal * np.exp(shift)) if nominal else None
        parts["exposure"] = {"corner_hz_ci95": pc, "spread_pct": width(pc), "constants": exposure}
    widened = _widen_to_parts(ci, parts)
    out = {
        **base,
        "corner_hz_ci95": ci,
        "corner_hz_nominal": nominal,
        "spread_pct": width(ci),
        "parts": parts,
        "used": total_u.used,
        "dropped": total_u.dropped,
        "corner_missing": int(total_u.used - np.isfinite(total_u.corners).sum()),
        "ends_mc_error_pct": ends_mc_error_pct(total_c),
        "widened_to_parts": widened,
    }
    if centre == "as-printed":
        out["cad_corner_hz"] = cad_shown
    return out


#: the fewest sampled designs with a whole-part corner a group needs for a model-form factor
MODEL_FORM_MIN_DESIGNS = 5


def model_form_part(design: Design, nominal_corner_hz: float | None) -> dict[str, Any]:
    """The model-form part of the corner interval: where the whole part's -3 dB point (the
    continuum solve under the oval load) is expected, given the lumped one, from the
    arbiter sample (docs/model-notes.md, "The arbiter sample"; the numbers are the trust
    region's ``whole_part``, :func:`pcprint.physics.trust.whole_part`).

    ``factor`` is [lo, hi], the smallest and largest ratio of the whole part's corner to the
    lumped one over the sampled designs of the family (a range, not a percentile: a
    systematic difference of the model, not a random draw); ``corner_hz_ci95`` is the
    nominal corner times it, ``spread_pct`` its width over the nominal. Where the sample
    does not cover the design, or the design's family has no whole-part corner under the
    oval load, or fewer than :data:`MODEL_FORM_MIN_DESIGNS` of its group have one, there
    is no factor: ``corner_hz_ci95`` is None and ``reason`` says why (nothing is
    invented)."""
    whole = physics_trust.whole_part(design)
    out: dict[str, Any] = {"corner_hz_ci95": None, "spread_pct": None, "factor": None, "load": whole["load"],
                           "designs": whole.get("designs"), "reference": whole["reference"]}
    if not whole["sampled"]:
        return {**out, "reason": whole["statement"]}
    if not whole["counterpart"]:
        return {**out, "reason": f"no factor: the whole part is {whole['statement']}"}
    with_corner = physics_trust.WHOLE_PART_SAMPLE[whole["group"]][design.model.radius][1]
    if with_corner < MODEL_FORM_MIN_DESIGNS:
        return {**out, "reason": f"no factor: {with_corner} sampled design(s) of its group have a whole-part corner "
                                 f"(a range needs at least {MODEL_FORM_MIN_DESIGNS})"}
    d = whole["expected_difference_pct"]  # the lumped corner over the whole part's - 1, per cent
    factor = [1.0 / (1.0 + d["high"] / 100.0), 1.0 / (1.0 + d["low"] / 100.0)]
    out["factor"] = factor
    if nominal_corner_hz:
        out["corner_hz_ci95"] = [nominal_corner_hz * factor[0], nominal_corner_hz * factor[1]]
        out["spread_pct"] = 100.0 * (factor[1] - factor[0])
    return out


def with_model_form(interval: dict[str, Any], design: Design, included: bool = True) -> dict[str, Any]:
    """``interval`` (of :func:`_corner_interval`) with its model-form part (in place).

    Included (the default), ``parts.model_form`` is :func:`model_form_part`, and the total
    becomes the hull of the resin-and-printer interval and that interval times the factor
    (the part's corner can be anywhere the lumped model's spread and the whole part's
    expected difference together put it); ``without_model_form`` keeps the resin-and-printer
    total. Left out, ``parts.model_form`` says so and the total is unchanged."""
    part = model_form_part(design, interval.get("corner_hz_nominal"))
    interval["model_form"] = bool(included)
    if not included:
        interval["parts"]["model_form"] = {**part, "corner_hz_ci95": None, "spread_pct": None,
                                           "reason": "left out (--no-model-form): the interval is the resin's and "
                                                     "the printer's alone"}
        return interval
    interval["parts"]["model_form"] = part
    ci = interval["corner_hz_ci95"]
    interval["without_model_form"] = {"corner_hz_ci95": None if ci is None else list(ci),
                                      "spread_pct": interval["spread_pct"]}
    if ci is not None and part["factor"] is not None:
        lo, hi = part["factor"]
        ci = [min(ci[0], ci[0] * lo), max(ci[1], ci[1] * hi)]
        _widen_to_parts(ci, {"model_form": part})  # (the nominal is inside the draws' interval: a no-op then)
        interval["corner_hz_ci95"] = ci
        nominal = interval.get("corner_hz_nominal")
        interval["spread_pct"] = 100.0 * (ci[1] - ci[0]) / nominal if nominal else None
    return interval


def _no_uncertainty(base: dict[str, Any], about: dict[str, Any], nominal_corner_hz) -> dict[str, Any]:
    """The interval of a design with no stated uncertainty (not printable, no resin entry)."""
    return {**base, "corner_hz_ci95": None, "corner_hz_nominal": nominal_corner_hz, "spread_pct": None,
            "parts": {"resin": {"corner_hz_ci95": None, "spread_pct": None},
                      "printer": {"corner_hz_ci95": None, "spread_pct": None}},
            "used": 0, "dropped": 0, "corner_missing": 0, "ends_mc_error_pct": None,
            "reason": f"not printable on {about['printer']} and names no resin entry (resin: NAME): no stated "
                      "uncertainty (give one with --uncertainty PATH=X%)"}


def _percentiles(c) -> list[float] | None:
    """[2.5th, 97.5th] percentile of the finite values of ``c`` (None if there are none)."""
    c = c[np.isfinite(c)]
    return None if c.size == 0 else [float(x) for x in np.percentile(c, [2.5, 97.5])]


def _exposure_shift(exposure: list[dict[str, Any]] | None, samples: int, seed: int) -> np.ndarray:
    """ln of each draw's factor on the printed corner from the exposure constants,
    e s z per constant (elasticity, spread, a standard normal of their own stream of the
    same seed, so the other draws stay the CAD interval's); a constant whose elasticity is
    not finite (a cavity cures shut one sd away) is not drawn."""
    shift = np.zeros(samples)
    if exposure:
        z = np.random.default_rng([seed, 1]).standard_normal((samples, len(exposure)))
        for k, row in enumerate(exposure):
            if math.isfinite(row["elasticity"]):
                shift += row["elasticity"] * row["percent"] / 100.0 * z[:, k]
    return shift


def _widen_to_parts(ci: list[float] | None, parts: dict[str, dict]) -> bool:
    """Make the total never narrower than a part (in place; True if it moved): the parts
    are independent, so the true total is wider than each; where the draws put an end of
    the total inside a part's (Monte Carlo noise, of the size of ``ends_mc_error_pct``),
    the part's end is taken."""
    widened = False
    for part in parts.values() if ci is not None else ():
        pc = part["corner_hz_ci95"]
        if pc is not None and pc[0] < ci[0]:
            ci[0], widened = pc[0], True
        if pc is not None and pc[1] > ci[1]:
            ci[1], widened = pc[1], True
    return widened


def printer_spread_pct(design: Design, *, samples: int = SEARCH_SAMPLES, seed: int = 0, profile=None,
                       nominal_corner_hz: float | None = None) -> float | None:
    """The printer's part of :func:`corner_interval` alone (``parts.printer.spread_pct``, the
    same draws): the 95 % interval's width over the nominal corner [%] under the profile's
    dimensional tolerance. None when the design has no printer tolerance (it fails the
    printer's rules) or no draw has a corner. ``design --max-spread-pct`` holds its winner
    to it: this is the part a design's sizes change (the resin's part scales E / mu, nearly
    the same for every geometry)."""
    spreads, about = robust_spreads(design, profile)
    sub = spreads[about["n_resin"]:]
    if not sub:
        return None
    grid = np.array([1.0, 10.0])
    drawn = design
    if design.model.elasticity == "fe":  # as corner_interval: closed-form draws (the FE scale cancels in the width)
        drawn = dataclasses.replace(design, model=dataclasses.replace(design.model, elasticity="lumped"))
        nominal_corner_hz = response.corners([drawn], grid)[0]
    # the interval's own draws (its printer columns), so the two agree at the same samples and seed
    z = np.random.default_rng(seed).standard_normal((samples, len(spreads)))[:, about["n_resin"]:]
    u = monte_carlo(drawn, sub, grid, samples=samples, seed=seed, nominal_corner_hz=nominal_corner_hz, z=z)
    c, nominal = u.corner_hz_ci95, u.corner_hz_nominal
    if c is None or not nominal:
        return None
    return 100.0 * (c[1] - c[0]) / nominal  # the scale cancels: both ends and the nominal carry it


def corner_interval_hz(design: Design, **kw) -> tuple[float, float] | None:
    """``(lo, hi)`` of :func:`corner_interval` (None when no draw has a corner): for a
    search that makes the interval's width part of its objective or a constraint."""
    ci = corner_interval(design, **kw)["corner_hz_ci95"]
    return None if ci is None else (ci[0], ci[1])
