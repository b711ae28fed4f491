"""The exposure model of ``pcprint slice`` (docs/printing.md sections 2-4).

* In-plane: the laser traces each layer's cross-section with a Gaussian spot whose full
  width at half maximum is the profile's ``laser_spot``; scanned densely, the surface dose
  is the cross-section's indicator convolved with that Gaussian, times the dose E0 a large
  exposed area receives. A masked-LCD printer (a profile with ``lcd_pixel``) lights the
  open pixels of its LCD instead, each a full square, spread by that Gaussian
  (:mod:`pcprint.slicing.pixel_grid`).
* In depth: Beer-Lambert attenuation with the resin's penetration depth Dp; resin gels
  where its accumulated dose reaches the critical exposure Ec (Jacobs 1992: cure depth
  Cd = Dp ln(E/Ec)). E0 is set so that a large area cures ``cure_depth_ratio`` layer
  heights deep (the profile's value), so every verdict depends on Ec only through doses
  relative to it.
* Bottom-up SLA: the part hangs from the platform and each new layer is exposed through
  the tank's window below it, so the light of layer k reaches on into layers k-1, k-2, ...
  (already cured, or liquid trapped in a cavity). Doses add (reciprocity).

Left out (each said in docs/printing.md with what it does to a verdict): scattering
(widens the in-plane spread), oxygen inhibition (bottom-up tanks have little oxygen at the
cure surface), cure shrinkage, resin flow between layers (liquid keeps its dose), the
light's spread with depth.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

#: FWHM of a Gaussian = this many standard deviations
FWHM_PER_SIGMA = 2.0 * math.sqrt(2.0 * math.log(2.0))


@dataclass(frozen=True)
class ExposureModel:
    """Every number the exposure model uses, with where it came from (``sources``)."""

    spot_fwhm_mm: float
    penetration_depth_mm: float
    critical_exposure_mj_cm2: float
    cure_depth_ratio: float
    layer_height_mm: float
    pixel_mm: float
    printer: str
    resin: str
    sources: tuple[tuple[str, str], ...] = ()
    #: each sourced number's confidence tag (P, S, I, U, or M for a lab's), as ``sources``
    confidence: tuple[tuple[str, str], ...] = ()
    #: a masked-LCD printer's pixel pitch, mm (None: a laser); then ``spot_fwhm_mm`` is the
    #: light's spread between pixels (:mod:`pcprint.slicing.pixel_grid`)
    lcd_pixel_mm: float | None = None

    @property
    def sigma_mm(self) -> float:
        """Standard deviation of the in-plane Gaussian spot, mm."""
        return self.spot_fwhm_mm / FWHM_PER_SIGMA

    @property
    def surface_exposure_mj_cm2(self) -> float:
        """E0: the dose at the window of a large exposed area, chosen so that the working
        curve gives a cure depth of ``cure_depth_ratio`` layer heights."""
        return self.critical_exposure_mj_cm2 * math.exp(
            self.cure_depth_ratio * self.layer_height_mm / self.penetration_depth_mm)

    @property
    def layer_transmission(self) -> float:
        """exp(-h / Dp): the fraction of light left after one layer of resin."""
        return math.exp(-self.layer_height_mm / self.penetration_depth_mm)

    def cure_depth_mm(self, dose_mj_cm2: float) -> float:
        """The working curve: Dp ln(E/Ec), 0 below Ec."""
        if dose_mj_cm2 <= self.critical_exposure_mj_cm2:
            return 0.0
        return self.penetration_depth_mm * math.log(dose_mj_cm2 / self.critical_exposure_mj_cm2)

    def steady_overcure_mm(self) -> float:
        """How far below the lowest exposed layer of a tall solid the resin gels, once
        every layer above it has been exposed: the dose just below it is
        E0 t / (1 - t) (t the layer transmission), so the depth is Dp ln(that / Ec).
        This is how far a cavity's ceiling grows down into its liquid."""
        t = self.layer_transmission
        return self.cure_depth_mm(self.surface_exposure_mj_cm2 * t / (1.0 - t))

    def to_dict(self) -> dict[str, Any]:
        return {
            "printer": self.printer,
            "resin": self.resin,
            "laser_spot_fwhm_mm": self.spot_fwhm_mm,
            "spot_sigma_mm": self.sigma_mm,
            "penetration_depth_mm": self.penetration_depth_mm,
            "critical_exposure_mj_cm2": self.critical_exposure_mj_cm2,
            "cure_depth_ratio": self.cure_depth_ratio,
            "surface_exposure_mj_cm2": self.surface_exposure_mj_cm2,
            "layer_height_mm": self.layer_height_mm,
            "pixel_mm": self.pixel_mm,
            "light": "laser spot" if self.lcd_pixel_mm is None else "masked LCD: pixel grid, Gaussian spread",
            "lcd_pixel_mm": self.lcd_pixel_mm,
            "ceiling_overcure_mm": self.steady_overcure_mm(),
            "sources": {k: v for k, v in self.sources},
            "confidence": {k: v for k, v in self.confidence},
            "left_out": ["scattering", "oxygen inhibition", "cure shrinkage", "resin flow between layers",
                         "spread of the beam with depth"],
        }
