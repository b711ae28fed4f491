"""Slice a built part into the printer's layers and follow the dose of every pixel.

The part is cut at the middle of each layer with manifold3d's own ``Manifold.slice``
(exact polygons, a ``CrossSection``), rasterised at pixel centres
(:mod:`pcprint.slicing.raster`), and exposed by the model of
:mod:`pcprint.slicing.exposure`. Layers are walked from the top down: the dose at the top
of layer j from its own light and every later layer's is

    D_j = E_j + t D_{j+1},   t = exp(-h / Dp),

so one running dose image is all that is kept (never a voxel array of the part). Identical
layers (the cavity span between ties) are rasterised and blurred once, and a layer the
mesh shows to be the one above it (no vertex, no slanted facet between them) is not
sliced again.

What is measured, per layer, on the concentric bands of the design (a cavity is its gap's
annulus, a wall its lamella's; every pcprint part is concentric about the z axis):

* cavities: the open (liquid at mid-layer) radial width in angular sectors (sectors a
  tie crosses are left out), the liquid that stays liquid (as-printed volume: each
  pixel's column minus its cured depth Dp ln(D/Ec)), and the dose at the gap's mid-surface;
* walls: the dose at the bottom of the layer (a wall pixel below Ec there does not bond to
  the layer under it);
* the bore: its open area as an equivalent diameter;
* islands: a region of a layer (``CrossSection.decompose``) that does not overlap the
  layer below it (built before it) prints onto nothing.
"""

from __future__ import annotations

import contextlib
import contextvars
import hashlib
import math
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from pcprint.slicing.exposure import ExposureModel
from pcprint.slicing import pixel_grid
from pcprint.slicing.raster import Grid, rasterise

__lazy_modules__ = ["scipy.ndimage"]
import scipy.ndimage as ndimage

#: a sector is left out of the open-width minimum when its designed width is below this
#: fraction of the gap (a tie crosses it)
TIE_SECTOR_FRACTION = 0.9
#: angular sectors are about this many pixels long at the gap's mid radius
SECTOR_PIXELS = 4
#: distinct layers kept rasterised and exposed: up to 16 (a tie ring's levels come back in
#: mirror order), fewer when their images (mask, exposure and the mask's measured parts)
#: would take more than CACHE_BYTES
CACHED_LAYERS = 16
CACHE_BYTES = 300_000_000
#: inside :func:`shared_layers`: the light images (mask and blurred light of each distinct
#: layer) kept for the part's next slice, at most this many bytes (a layer past it is
#: rasterised again, as without sharing)
SHARED_BYTES = 300_000_000
#: a run of identical layers is steady once the dose changes by less than this x Ec a layer
STEADY_TOL = 1e-4
#: the window dose (mJ/cm2) from which the walk keeps its dose in double precision: float32
#: ends at 3.4e38, and the dose, its exposure and their products need headroom
FLOAT32_DOSE_MAX = 1e30


@dataclass
class CavityResult:
    layer: int  # 1-based design layer whose gap this is
    path: str  # spec path of the gap
    gap_mm: float
    inner_radius_mm: float
    outer_radius_mm: float
    designed_volume_mm3: float = 0.0  # on the raster: unexposed pixels x layer height
    as_printed_volume_mm3: float = 0.0  # the liquid that stays liquid
    min_open_width_mm: float = math.inf
    min_open_z_mm: float | None = None
    closed_z_mm: list[float] = field(default_factory=list)  # closed below the ceiling zone
    ceiling_cured_mm: float = 0.0  # top of the span cured from the cap above
    max_dose_ec: float = 0.0  # highest dose / Ec at the mid-surface below the allowance
    max_dose_z_mm: float | None = None
    span_z_mm: tuple[float, float] = (0.0, 0.0)
    _layers: list[tuple[float, float]] = field(default_factory=list, repr=False)  # (z, open width) top-down

    @property
    def cured_shut(self) -> bool:
        return bool(self._layers) and all(w < _CLOSED_MM for _, w in self._layers)

    def to_dict(self) -> dict[str, Any]:
        return {
            "layer": self.layer,
            "path": self.path,
            "gap_mm": self.gap_mm,
            "designed_volume_mm3": self.designed_volume_mm3,
            "as_printed_volume_mm3": self.as_printed_volume_mm3,
            "as_printed_fraction": (self.as_printed_volume_mm3 / self.designed_volume_mm3
                                    if self.designed_volume_mm3 else None),
            "min_open_width_mm": None if math.isinf(self.min_open_width_mm) else self.min_open_width_mm,
            "min_open_z_mm": self.min_open_z_mm,
            "closes_at_z_mm": list(self.closed_z_mm),
            "cured_shut": self.cured_shut,
            "ceiling_cured_mm": self.ceiling_cured_mm,
            "max_dose_over_ec": self.max_dose_ec,
            "max_dose_z_mm": self.max_dose_z_mm,
        }


@dataclass
class WallResult:
    name: str  # "lamella 2", "core"
    path: str
    inner_radius_mm: float
    outer_radius_mm: float
    min_dose_ec: float = math.inf  # lowest dose / Ec at the bottom of a layer, over the wall's pixels
    min_dose_z_mm: float | None = None
    uncured_z_mm: list[float] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        return {"wall": self.name, "path": self.path,
                "min_bottom_dose_over_ec": None if math.isinf(self.min_dose_ec) else self.min_dose_ec,
                "min_dose_z_mm": self.min_dose_z_mm, "uncured_at_z_mm": list(self.uncured_z_mm)}


@dataclass
class BoreResult:
    designed_diameter_mm: float
    min_open_diameter_mm: float = math.inf
    min_open_z_mm: float | None = None

    def to_dict(self) -> dict[str, Any]:
        return {"designed_diameter_mm": self.designed_diameter_mm,
                "min_open_diameter_mm": None if math.isinf(self.min_open_diameter_mm) else self.min_open_diameter_mm,
                "min_open_z_mm": self.min_open_z_mm}


@dataclass
class SliceResult:
    model: ExposureModel
    grid: Grid
    z_mm: list[float]  # mid-height of every layer, bottom up
    cavities: list[CavityResult]
    walls: list[WallResult]
    bore: BoreResult | None
    islands: list[dict[str, Any]]
    images: dict[int, np.ndarray] | None = None  # layer index -> exposure mask (rows from low y)
    distinct_layers: int = 0

    def to_dict(self) -> dict[str, Any]:
        return {
            "model": self.model.to_dict(),
            "layers": len(self.z_mm),
            "distinct_layers": self.distinct_layers,
            "grid": {"pixel_mm": self.grid.pixel_mm, "width_px": self.grid.nx, "height_px": self.grid.ny,
                     "x0_mm": self.grid.x0, "y0_mm": self.grid.y0},
            "cavities": [c.to_dict() for c in self.cavities],
            "walls": [w.to_dict() for w in self.walls],
            "bore": None if self.bore is None else self.bore.to_dict(),
            "islands": list(self.islands),
        }


_CLOSED_MM = 1e-9  # an open width of no pixel at all


#: vertices closer than this to the line of their neighbours are dropped before a layer is
#: rasterised (a slice through a vertical facet crosses its diagonal at a height-dependent
#: point: the same polygon, with an extra collinear vertex that moves from layer to layer)
SIMPLIFY_MM = 1e-6


def _key(polygons) -> str:
    """The same key for the same polygons, whatever vertex each starts at and in whatever
    order they come (coordinates rounded to 1e-7 mm)."""
    canon = []
    for poly in polygons:
        a = np.round(np.asarray(poly, dtype=np.float64), 7)
        if len(a) == 0:
            continue
        k = int(np.lexsort((a[:, 1], a[:, 0]))[0])
        canon.append(np.ascontiguousarray(np.roll(a, -k, axis=0)))
    canon.sort(key=lambda a: (a[0, 0], a[0, 1], len(a)))
    h = hashlib.sha1()
    for a in canon:
        h.update(a.shape[0].to_bytes(8, "little"))
        h.update(a.tobytes())
    return h.hexdigest()


class _Band:
    """The pixels of one annulus r_in - slack <= r < r_out + slack, with their sector."""

    def __init__(self, r: np.ndarray, theta: np.ndarray, r_in: float, r_out: float, pixel_mm: float,
                 slack: float):
        sel = (r >= r_in - slack) & (r < r_out + slack)
        self.idx = np.flatnonzero(sel)
        radius = r.ravel()[self.idx]
        r_mid = 0.5 * (r_in + r_out)
        self.r_mid = max(r_mid, pixel_mm)
        self.n_sectors = max(8, int(2.0 * math.pi * max(r_mid, pixel_mm) / (SECTOR_PIXELS * pixel_mm)))
        self.sector = np.minimum((theta.ravel()[self.idx] / (2.0 * math.pi) * self.n_sectors).astype(np.intp),
                                 self.n_sectors - 1)
        # radial width (mm) of one pixel in its sector: pixel area / sector arc at mid radius
        self.width_per_px = pixel_mm ** 2 / (2.0 * math.pi * max(r_mid, pixel_mm) / self.n_sectors)
        self.mid = np.abs(radius - r_mid) < 0.75 * pixel_mm

    def away_from(self, angles_deg, half_width_mm: float) -> np.ndarray:
        """Sectors (bool per sector) whose arc at the mid radius lies farther than
        ``half_width_mm`` from every angle in ``angles_deg`` (the ties of this gap)."""
        ok = np.ones(self.n_sectors, dtype=bool)
        if not len(angles_deg):
            return ok
        centres = (np.arange(self.n_sectors) + 0.5) * (2.0 * math.pi / self.n_sectors)
        half = half_width_mm / self.r_mid + 0.5 * (2.0 * math.pi / self.n_sectors)
        for a in np.radians(np.asarray(angles_deg, dtype=float)):
            d = np.abs(np.mod(centres - a + math.pi, 2.0 * math.pi) - math.pi)
            ok &= d > half
        return ok

    def widths(self, flags: np.ndarray) -> np.ndarray:
        """Radial width (mm) per sector of the band pixels where ``flags`` is set."""
        # counts of the flagged pixels per sector (integers: the same numbers as summing
        # weights of 1.0, without a float array as large as the band)
        return np.bincount(self.sector[flags], minlength=self.n_sectors) * self.width_per_px


#: inside :func:`shared_layers`: (manifold id, layer height, layers) -> :class:`_Sections`
_SHARED: contextvars.ContextVar[dict | None] = contextvars.ContextVar("pcprint_shared_layers", default=None)


@contextlib.contextmanager
def shared_layers():
    """Within it, the slices of one part at one layer height share the work that does not
    depend on the exposure constants (:class:`_Sections`): each layer is cut from the mesh,
    and each distinct layer rasterised and blurred by the spot, once for every slice with
    the same pixel and spot (the nominal slice and those with Dp or the cure-depth ratio
    moved, :func:`pcprint.calibrate.uncertainty.exposure_elasticities`). Each slice's numbers
    are those it has alone: the same arrays enter the same arithmetic. Nested, the outer
    one holds; on leaving, what was kept is dropped."""
    if _SHARED.get() is not None:
        yield
        return
    token = _SHARED.set({})
    try:
        yield
    finally:
        _SHARED.reset(token)


class _Sections:
    """What the slices of one part at one layer height share (:func:`shared_layers`): which
    layers are the layer above's (:func:`_same_as_above`), each layer's cut (cross-section,
    polygons, key), the islands of each pair of distinct layers, and each distinct layer's
    mask and blurred light on one grid and spot (the exposure constants only scale it)."""

    def __init__(self, manifold, z_mid: list[float]):
        self.manifold = manifold  # held, so that its id in the key stays its own
        self.same_as_above = _same_as_above(manifold, z_mid)
        self.cuts: dict[int, tuple[Any, Any, str]] = {}
        self.islands: dict[tuple[str, str], list[dict[str, Any]]] = {}
        self.light: dict[tuple, tuple[np.ndarray, np.ndarray]] = {}
        self.light_bytes = 0


def _sections(manifold, layer_height_mm: float, z_mid: list[float]) -> _Sections | None:
    """The shared :class:`_Sections` of ``manifold`` at this layer height (made on first
    use), or None outside :func:`shared_layers`."""
    shared = _SHARED.get()
    if shared is None:
        return None
    key = (id(manifold), layer_height_mm, len(z_mid))
    found = shared.get(key)
    if found is None:  # (a held manifold's id is no other's)
        found = shared[key] = _Sections(manifold, z_mid)
    return found


def slice_part(part, model: ExposureModel, *, z_overcure_allowance_mm: float = 0.0, keep_images: bool = False,
               on_layer: Callable[[int, int], None] | None = None) -> SliceResult:
    """Slice ``part`` (a :class:`pcprint.geometry.Part`) with ``model``; see the module text.

    ``z_overcure_allowance_mm``: the top of each cavity left out of its dose maximum (the
    ceiling growth the table allows). ``keep_images``: keep every layer's exposure mask
    (for PNGs). ``on_layer(done, total)`` after each layer (progress). The work is not
    bounded here: :func:`pcprint.slicing.bounds.refuse_slice_work` counts it first."""
    bands = _Bands(part.design, model)
    layers = _LayerWalk(part.manifold, bands, model, z_overcure_allowance_mm, keep_images)
    layers.run(on_layer)
    for c in bands.cavities:
        _ceiling_zone(c, model.layer_height_mm)
        c.as_printed_volume_mm3 = float(c.as_printed_volume_mm3)
    for w in bands.walls:
        w.uncured_z_mm.sort()
    layers.islands.sort(key=lambda f: f["z_mm"])
    return SliceResult(model=model, grid=bands.grid, z_mm=layers.z_mid, cavities=bands.cavities, walls=bands.walls,
                       bore=bands.bore, islands=layers.islands, images=layers.images, distinct_layers=len(layers.seen))


class _Bands:
    """The raster of a design and its measured bands: each cavity's gap annulus, each
    wall's lamella, the bore; the pixel order that makes each band a contiguous slice of
    the dose vector; and the sectors of each gap measured away from its ties."""

    def __init__(self, design, model: ExposureModel):
        p = model.pixel_mm
        self.grid = grid = Grid.around(design.outer_radius_mm + 4.0 * model.sigma_mm + 2.0 * p, p)
        xs, ys = grid.centres()
        r = np.hypot(xs[None, :], ys[:, None])
        theta = np.mod(np.arctan2(ys[:, None], xs[None, :]), 2.0 * math.pi)
        slack = 0.5 * p
        self.z_span = z0, z1 = design.cavity_z_mm
        self.length_mm = design.length_mm
        self.cavities, cav_bands = [], []
        for g, layer in enumerate(design.layers):
            c = CavityResult(layer=layer.number, path=f"layers.{g}.gap_mm", gap_mm=layer.gap_mm,
                             inner_radius_mm=layer.gap_inner_radius_mm, outer_radius_mm=layer.gap_outer_radius_mm,
                             span_z_mm=(z0, z1))
            self.cavities.append(c)
            cav_bands.append(_Band(r, theta, c.inner_radius_mm, c.outer_radius_mm, p, slack))
        core_in = design.bore_radius_mm if design.has_bore else 0.0
        self.walls = [WallResult("core", "core.radius_mm", core_in, design.core_radius_mm)]
        for g, layer in enumerate(design.layers):
            self.walls.append(WallResult(f"lamella {layer.number}", f"layers.{g}.wall_mm", layer.gap_outer_radius_mm,
                                         layer.wall_outer_radius_mm))
        wall_bands = [_Band(r, theta, w.inner_radius_mm, w.outer_radius_mm, p, -slack) for w in self.walls]
        self.bore = BoreResult(design.bore_diameter_mm) if design.has_bore else None
        bore_idx = np.flatnonzero(r.ravel() < design.bore_radius_mm + slack) if self.bore else None
        self.n_pixels = r.size
        del r, theta
        # The dose is kept as one vector in band order (every cavity band, every wall band,
        # the bore, then the rest of the raster): each band is then a contiguous slice of it,
        # read without gathering its pixels from the image every layer. The arithmetic on
        # each pixel is the same as on the image, so are the numbers.
        self.order, views = _band_order([b.idx for b in cav_bands] + [b.idx for b in wall_bands]
                                        + ([bore_idx] if self.bore is not None else []), self.n_pixels)
        n_cav = len(cav_bands)
        self.cav_bands, self.cav_views = cav_bands, views[:n_cav]
        self.wall_views = views[n_cav:n_cav + len(wall_bands)]
        self.bore_view = views[-1] if self.bore is not None else None
        self.clear = self._clear_sectors(design, model)
        self.index_type = np.int32 if grid.nx * grid.ny < 2 ** 31 else np.int64

    def _clear_sectors(self, design, model: ExposureModel) -> dict[int, np.ndarray]:
        """Per gap (its layer number): the sectors measured for the open width and the
        mid-surface dose: away from every tie of the gap by the tie's radius plus the
        light's reach (4 sigma: beyond it the spot adds < 3e-5 of E0) plus the ceiling
        overcure (a tie's underside grows down into the liquid as a ceiling does). Next to a
        tie the liquid cures onto the tie: the tie thickens (the as-printed volume counts
        it), the cavity does not close."""
        reach = 4.0 * model.sigma_mm + model.pixel_mm + model.steady_overcure_mm()
        tie_angles: dict[int, list[float]] = {}
        for tie in design.tie_positions():
            tie_angles.setdefault(tie.layer, []).append(tie.angle_deg)
        tie_r = 0.5 * design.ties.diameter_mm if design.ties is not None else 0.0
        return {c.layer: band.away_from(sorted(set(tie_angles.get(c.layer, []))), tie_r + reach)
                for c, band in zip(self.cavities, self.cav_bands)}

    def mask_parts(self, flat_mask: np.ndarray) -> tuple:
        """What a layer's numbers need of its mask alone (which pixels are designed liquid,
        the designed width per sector, the sectors measured, the wall pixels...), computed
        once per distinct layer and kept with it: a run of identical layers then gathers
        only the dose. The numbers are the same as recomputing them every layer."""
        cav = []
        for c, band, view in zip(self.cavities, self.cav_bands, self.cav_views):
            designed = ~flat_mask[view]
            w_design = band.widths(designed)
            ok = self.clear[c.layer] & (w_design >= TIE_SECTOR_FRACTION * c.gap_mm)
            sel = band.mid & designed & ok[band.sector]
            cav.append((designed, int(designed.sum()), ok, bool(ok.any()), sel, bool(sel.any())))
        wal = []
        for view in self.wall_views:
            idx = _positions(view)[flat_mask[view]].astype(self.index_type)
            wal.append(idx if len(idx) else None)
        bore_liquid = None
        if self.bore is not None:
            bore_liquid = _positions(self.bore_view)[~flat_mask[self.bore_view]].astype(self.index_type)
        return cav, wal, bore_liquid


class _LayerWalk:
    """The walk from the top layer down: slice (or reuse the layer above), rasterise and
    expose each distinct layer once, follow the running dose, measure, record."""

    def __init__(self, manifold, bands: _Bands, model: ExposureModel, allowance_mm: float, keep_images: bool):
        self.manifold, self.bands, self.model, self.allowance_mm = manifold, bands, model, allowance_mm
        h = model.layer_height_mm
        self.n_layers = max(1, int(math.ceil(bands.length_mm / h - 1e-9)))
        self.z_mid = [(j + 0.5) * h for j in range(self.n_layers)]
        self.cache: dict[str, tuple[np.ndarray, np.ndarray, tuple]] = {}  # key -> (mask, exposure, mask_parts)
        self.cache_size: int | None = None  # entries kept: set from the size of the first
        self.sections = _sections(manifold, h, self.z_mid)
        self.island_cache: dict[tuple[str, str], list[dict[str, Any]]] = (
            self.sections.islands if self.sections is not None else {})
        self.images: dict[int, np.ndarray] | None = {} if keep_images else None
        self.islands: list[dict[str, Any]] = []
        self.seen: set[str] = set()
        ec = model.critical_exposure_mj_cm2
        self.ec, self.ln_ec, self.dp, self.h = ec, math.log(ec), model.penetration_depth_mm, h
        self.t_layer = model.layer_transmission
        self.t_half = math.sqrt(self.t_layer)
        self.px_area = model.pixel_mm ** 2
        # the dose in single precision, as fast and exact enough for the working curve, unless
        # the window dose would pass its range (a layer of many penetration depths: E0 = Ec
        # exp(ratio h / Dp) is about 1e58 Ec at 10 mm); then in double
        self.dtype = np.float32 if model.surface_exposure_mj_cm2 < FLOAT32_DOSE_MAX else np.float64

    def run(self, on_layer: Callable[[int, int], None] | None) -> None:
        b = self.bands
        z0, z1 = b.z_span
        dose = np.zeros(b.n_pixels, dtype=self.dtype)  # at the top of the layer, in band order
        steady_tol = STEADY_TOL * self.ec
        prev_key, prev_span, run_diff, steady, rec = None, None, None, False, None
        above_cs, above_key = None, None
        shared = self.sections
        same_as_above = shared.same_as_above if shared is not None else _same_as_above(self.manifold, self.z_mid)
        cs = polys = key = None
        for step, j in enumerate(range(self.n_layers - 1, -1, -1)):
            z = self.z_mid[j]
            if cs is None or not same_as_above[j]:
                cs, polys, key = self._cut(j)
            mask, expo, parts = self._exposed(key, polys)
            if self.images is not None:
                self.images[j] = mask
            in_span = z0 < z < z1
            # A run of identical layers drives the dose to E / (1 - t); the change from one
            # layer to the next shrinks by t each layer. Once it is below STEADY_TOL x Ec the
            # layer's numbers are those of the layer above (and the dose is left as it is:
            # it is then within STEADY_TOL / (1 - t) x Ec of its limit).
            if not (key == prev_key and in_span == prev_span and steady):
                if key == prev_key and run_diff is None:
                    new = dose * self.dtype(self.t_layer) + expo
                    run_diff = float(np.abs(new - dose).max())
                    dose = new
                else:
                    run_diff = run_diff * self.t_layer if key == prev_key else None
                    dose *= self.dtype(self.t_layer)
                    dose += expo
                steady = run_diff is not None and run_diff < steady_tol
                rec = self._measure(dose, parts, in_span)
            prev_key, prev_span = key, in_span
            if above_cs is not None:
                for f in self._islands(above_cs, above_key, cs, key):
                    self.islands.append({"z_mm": self.z_mid[j + 1], **f})
            above_cs, above_key = cs, key
            self._record(rec, z, z1)
            if on_layer is not None:
                on_layer(step + 1, self.n_layers)

    def _cut(self, j: int) -> tuple[Any, Any, str]:
        """Layer ``j``'s cross-section, its polygons and their key (shared: cut once)."""
        shared = self.sections
        if shared is not None and j in shared.cuts:
            return shared.cuts[j]
        cs = self.manifold.slice(self.z_mid[j]).simplify(SIMPLIFY_MM)
        polys = cs.to_polygons()
        cut = (cs, polys, _key(polys))
        if shared is not None:
            shared.cuts[j] = cut
        return cut

    def _light(self, key: str, polys) -> tuple[np.ndarray, np.ndarray]:
        """The layer's mask and its light blurred by the spot (shared: kept while the
        shared images stay within SHARED_BYTES)."""
        b, m, shared = self.bands, self.model, self.sections
        lkey = (b.grid, m.sigma_mm, m.lcd_pixel_mm, key)
        if shared is not None and lkey in shared.light:
            return shared.light[lkey]
        mask = rasterise(polys, b.grid)
        # the light: the cross-section itself under a laser, the open LCD pixels on a masked-LCD printer
        light = mask if m.lcd_pixel_mm is None else pixel_grid.lcd_mask(polys, b.grid, m.lcd_pixel_mm)
        blurred = ndimage.gaussian_filter(light.astype(np.float64), m.sigma_mm / m.pixel_mm, mode="constant",
                                          truncate=4.0)
        if shared is not None and shared.light_bytes + mask.nbytes + blurred.nbytes <= SHARED_BYTES:
            shared.light[lkey] = (mask, blurred)
            shared.light_bytes += mask.nbytes + blurred.nbytes
        return mask, blurred

    def _exposed(self, key: str, polys) -> tuple[np.ndarray, np.ndarray, tuple]:
        """(mask, exposure in band order, mask parts) of the layer ``key``: from the cache,
        or rasterised, blurred by the spot and cached (the oldest entry dropped)."""
        self.seen.add(key)
        if key not in self.cache:
            if self.cache_size is not None and len(self.cache) >= self.cache_size:
                self.cache.pop(next(iter(self.cache)))
            b, m = self.bands, self.model
            mask, blurred = self._light(key, polys)
            expo = (m.surface_exposure_mj_cm2 * blurred).astype(self.dtype).ravel()[b.order]
            self.cache[key] = (mask, expo, b.mask_parts(mask.ravel()[b.order]))
            if self.cache_size is None:
                self.cache_size = int(max(2, min(CACHED_LAYERS, CACHE_BYTES // _nbytes(self.cache[key]))))
        return self.cache[key]

    def _measure(self, flat_dose: np.ndarray, parts: tuple, in_span: bool) -> tuple:
        """One layer's numbers: per cavity (designed volume, as-printed volume, open width,
        highest mid-surface dose / Ec), per wall (lowest bottom dose / Ec), the bore's open
        diameter."""
        b, ec, t_half, h, px_area = self.bands, self.ec, self.t_half, self.h, self.px_area
        cav_parts, wal_parts, bore_liquid = parts
        cav, wal = [], []
        if in_span:
            for band, view, (designed, n_designed, ok, any_ok, sel, any_sel) in zip(b.cav_bands, b.cav_views,
                                                                                    cav_parts):
                d = flat_dose[view]
                open_ = designed & (d * t_half < ec)
                hot = designed & (d > ec)  # only there does any of the column cure
                cured = np.clip(self.dp * (np.log(d[hot].astype(np.float64)) - self.ln_ec), 0.0, h).sum()
                w_open = band.widths(open_)
                width = float(w_open[ok].min()) if any_ok else math.inf
                top = float(d[sel].max()) * t_half / ec if any_sel else None
                cav.append((n_designed * px_area * h, (n_designed * h - float(cured)) * px_area, width, top))
            for idx in wal_parts:
                wal.append(float(flat_dose[idx].min()) * self.t_layer / ec if idx is not None else None)
        dia = None
        if b.bore is not None:
            open_n = int(np.count_nonzero(flat_dose[bore_liquid] * t_half < ec))
            dia = 2.0 * math.sqrt(float(open_n) * px_area / math.pi)
        return cav, wal, dia

    def _islands(self, above_cs, above_key: str, cs, key: str) -> list[dict[str, Any]]:
        """Pieces of the layer above that rest on nothing in this layer (once per pair)."""
        pair = (above_key, key)
        if pair not in self.island_cache:
            found = []
            for piece in above_cs.decompose():
                if (piece ^ cs).area() <= 1e-9:
                    (bx0, by0), (bx1, by1) = _bounds(piece)
                    found.append({"area_mm2": piece.area(), "x_mm": 0.5 * (bx0 + bx1), "y_mm": 0.5 * (by0 + by1)})
            self.island_cache[pair] = found
        return self.island_cache[pair]

    def _record(self, rec: tuple, z: float, z1: float) -> None:
        """Add one layer's numbers to its cavities, walls and bore."""
        b = self.bands
        cav, wal, dia = rec
        for c, (v_designed, v_printed, width, top) in zip(b.cavities, cav):
            c.designed_volume_mm3 += v_designed
            c.as_printed_volume_mm3 += v_printed
            c._layers.append((z, width))
            if width < c.min_open_width_mm:
                c.min_open_width_mm, c.min_open_z_mm = width, z
            if top is not None and z < z1 - self.allowance_mm and top > c.max_dose_ec:
                c.max_dose_ec, c.max_dose_z_mm = top, z
        for w, m in zip(b.walls, wal):
            if m is None:
                continue
            if m < w.min_dose_ec:
                w.min_dose_ec, w.min_dose_z_mm = m, z
            if m < 1.0:
                w.uncured_z_mm.append(z)
        if dia is not None and dia < b.bore.min_open_diameter_mm:
            b.bore.min_open_diameter_mm, b.bore.min_open_z_mm = dia, z


#: a facet is vertical when the z part of its normal is below this fraction of the normal
#: (facets of an extrusion have 1e-12 or less: rounding; over a 100 mm tall slab such a
#: facet moves 1e-8 mm sideways, a tenth of the rounding of a layer's key)
VERTICAL_NZ = 1e-10


def _same_as_above(manifold, z_mid: list[float]) -> list[bool]:
    """Per layer: True when its cross-section is that of the layer above it, known from the
    mesh without slicing: no vertex lies at a height between the two layers' planes (or on
    them) and every facet crossing that height range is vertical. A vertical surface
    without a vertex inside a slab of heights cuts every plane of the slab in the same
    curve (its facets' cuts move only along the lines of their vertical planes, the
    collinear vertices ``simplify`` removes), so slicing again would give the same
    polygons. Most layers of a pcprint part are such (the cavity span between tie rings,
    the caps): each is sliced once."""
    mesh = manifold.to_mesh64()
    verts = np.asarray(mesh.vert_properties, dtype=np.float64)[:, :3]
    tris = np.asarray(mesh.tri_verts, dtype=np.int64)
    n = len(z_mid)
    if not len(tris) or n < 2:
        return [False] * n
    corners = verts[tris]  # (triangles, 3 corners, xyz)
    normal = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    vertical = np.abs(normal[:, 2]) <= VERTICAL_NZ * np.linalg.norm(normal, axis=1)
    z_lo, z_hi = corners[:, :, 2].min(axis=1), corners[:, :, 2].max(axis=1)
    levels = np.unique(verts[:, 2])
    # slab k: the open heights between levels k-1 and k; a slanted facet spanning levels
    # a..b crosses slabs a+1..b
    slanted = ~vertical & (z_hi > z_lo)
    first = np.searchsorted(levels, z_lo[slanted], side="right")
    last = np.searchsorted(levels, z_hi[slanted], side="left")
    count = np.zeros(len(levels) + 2, dtype=np.int64)
    np.add.at(count, first, 1)
    np.add.at(count, last + 1, -1)
    crossed = np.cumsum(count)[:len(levels) + 1] > 0
    z = np.asarray(z_mid, dtype=np.float64)
    slab = np.searchsorted(levels, z, side="left")
    on_level = (slab < len(levels)) & (levels[np.minimum(slab, len(levels) - 1)] == z)
    same = [False] * n
    for j in range(n - 1):
        same[j] = bool(slab[j] == slab[j + 1] and not crossed[slab[j]] and not on_level[j] and not on_level[j + 1])
    return same


def _band_order(bands: list[np.ndarray], n: int) -> tuple[np.ndarray, list]:
    """A permutation of the ``n`` pixels listing each band's pixels in turn (a pixel in two
    bands is listed with the first), then the rest; and each band's place in it: a slice
    when the band is contiguous there (always, for bands that do not overlap), else its
    positions."""
    seen = np.zeros(n, dtype=bool)
    parts = []
    for idx in bands:
        new = idx[~seen[idx]]
        seen[new] = True
        parts.append(new)
    parts.append(np.flatnonzero(~seen))
    index = np.int32 if n < 2 ** 31 else np.int64  # half the memory of numpy's default
    order = np.concatenate(parts).astype(index)
    where = np.empty(n, dtype=index)
    where[order] = np.arange(n, dtype=index)
    views = []
    for idx in bands:
        pos = where[idx]
        if len(pos) and np.array_equal(pos, np.arange(pos[0], pos[0] + len(pos))):
            views.append(slice(int(pos[0]), int(pos[0]) + len(pos)))
        elif not len(pos):
            views.append(slice(0, 0))
        else:
            views.append(pos)
    return order, views


def _positions(view) -> np.ndarray:
    """The positions a band view (slice or index array) reads."""
    return np.arange(view.start, view.stop) if isinstance(view, slice) else view


def _nbytes(obj) -> int:
    """Bytes of the numpy arrays in ``obj`` (nested tuples and lists)."""
    if isinstance(obj, np.ndarray):
        return obj.nbytes
    if isinstance(obj, (tuple, list)):
        return sum(_nbytes(o) for o in obj)
    return 0


def _bounds(cs) -> tuple[tuple[float, float], tuple[float, float]]:
    b = cs.bounds()
    if hasattr(b, "min"):
        return (b.min[0], b.min[1]), (b.max[0], b.max[1])
    b = np.asarray(b, dtype=float).ravel()
    return (b[0], b[1]), (b[2], b[3])


def _ceiling_zone(c: CavityResult, h: float) -> None:
    """Split the closed layers of a cavity into its ceiling's growth (the closed layers at
    the top of the span, contiguous with the cap) and the layers where it closes below it.
    ``_layers`` is top-down."""
    if not c._layers:
        return
    if c.cured_shut:
        c.closed_z_mm = sorted(z for z, _ in c._layers)
        c.ceiling_cured_mm = 0.0
        return
    k = 0
    while k < len(c._layers) and c._layers[k][1] < _CLOSED_MM:
        k += 1
    c.ceiling_cured_mm = k * h
    c.closed_z_mm = sorted(z for z, w in c._layers[k:] if w < _CLOSED_MM)
    below = [(z, w) for z, w in c._layers[k:] if math.isfinite(w)]  # (inf: no sector measured)
    if below:
        z, w = min(below, key=lambda zw: zw[1])
        c.min_open_width_mm, c.min_open_z_mm = w, z
    else:  # no layer below the ceiling measured a sector: no width to report
        c.min_open_width_mm, c.min_open_z_mm = math.inf, None
