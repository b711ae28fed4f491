"""``pcprint slice``: the part as the printer makes it, layer by layer (docs/printing.md).

* :func:`exposure_model` - the model's numbers for a design on a printer and resin
* :func:`slice_part` - slice a built part, expose every layer, measure cavities, walls,
  bore and islands (:class:`SliceResult`)
* :func:`shared_layers` - within it, the slices of one part share its cut and blurred layers
"""

from __future__ import annotations

from pcprint.errors import SpecError
from pcprint.slicing.exposure import ExposureModel
from pcprint.slicing.slicer import SliceResult, shared_layers, slice_part

from pcprint import resins

__all__ = ["ExposureModel", "SliceResult", "exposure_model", "shared_layers", "slice_part", "resin_for"]


def resin_for(design, resin: str | None = None):
    """The resin library entry the design prints in: ``resin`` (a library name) if given,
    else the entry with the design's ``print.resin`` material code. None when neither is known."""
    if resin is not None:
        return resins.get(resin)
    if design.print.resin is None:
        return None
    return resins.by_code(design.print.resin)


def exposure_model(design, profile, *, resin: str | None = None, layer_height_mm: float | None = None,
                   pixel_mm: float | None = None) -> ExposureModel:
    """The exposure model for ``design`` on ``profile`` (a PrinterProfile): the laser spot
    (on a masked-LCD printer, a profile with ``lcd_pixel``: its pixel pitch, and the light's
    spread between pixels as ``laser_spot``) and cure-depth ratio from the profile, Dp and Ec from the resin library entry
    (:func:`resin_for`; SpecError at ``print.resin`` when there is none), the layer
    height from the design unless given, the pixel from the profile's ``slice_pixel``
    unless given."""
    entry = resin_for(design, resin)
    if entry is None:
        code = design.print.resin
        what = f"no resin library entry has the material code {code!r}" if code else "the design names no resin"
        raise SpecError(what, file=design.source, path="print.resin",
                        expected="a resin of the library (pcprint resins), or --resin NAME")
    h = design.print.layer_height_mm if layer_height_mm is None else layer_height_mm
    p = profile.value("slice_pixel") if pixel_mm is None else pixel_mm
    sources, confidence = [], []
    lcd = profile.limits.get("lcd_pixel")  # a masked-LCD printer: its pixel grid
    for key in ("laser_spot", "cure_depth_ratio", "slice_pixel") + (("lcd_pixel",) if lcd is not None else ()):
        lim = profile.limit(key)
        sources.append((key, f"{profile.name}: {', '.join(lim.source)} (confidence {lim.confidence})"))
        confidence.append((key, str(lim.confidence)))
    for key in ("penetration_depth_mm", "critical_exposure_mj_cm2"):
        v = entry.values[key]
        sources.append((key, f"{entry.name}: {', '.join(v.source)} (confidence {v.confidence})"))
        confidence.append((key, str(v.confidence)))
    return ExposureModel(
        spot_fwhm_mm=profile.value("laser_spot"),
        penetration_depth_mm=entry.penetration_depth_mm,
        critical_exposure_mj_cm2=entry.critical_exposure_mj_cm2,
        cure_depth_ratio=profile.value("cure_depth_ratio"),
        layer_height_mm=h,
        pixel_mm=p,
        printer=profile.name,
        resin=entry.name,
        sources=tuple(sources),
        confidence=tuple(confidence),
        lcd_pixel_mm=None if lcd is None else float(lcd.value),
    )
