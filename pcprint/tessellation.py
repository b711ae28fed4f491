"""How a design's circles are tessellated, and what can be built from them (math only).

Shared by the spec loader (a design whose ties would poke through a wall is refused when
it is loaded, before any command runs) and the geometry (which builds exactly these
polygons). No numpy: loading a spec stays cheap.

* :func:`segments_for_radius`, :func:`polygon_factor`, :func:`sagitta_mm` - how a circle of
  radius r is tessellated at a chord tolerance, and what that does to areas;
* :func:`segment_table` - the segment count of every surface of a design;
* :func:`buildable_problems` - what cannot be tessellated as a sealed solid.
"""

from __future__ import annotations

import math
from typing import Iterator

from pcprint.design import Design

Problem = tuple[str, str, str]  # (spec path, what is wrong, what is expected)

#: Fewest segments any circle gets, however coarse the tolerance: a 16-gon keeps
#: 97.4 % of the circle's area and keeps ties recognisably round.
MIN_SEGMENTS = 16
#: Segment counts are rounded up to a multiple of this, so that every polygon is
#: symmetric about both axes (ties at 0/90/180/270 degrees meet equivalent facets).
SEGMENT_MULTIPLE = 4

#: The relative precision manifold3d gives a solid built from its factories (float
#: epsilon, ``Manifold.get_precision()``): the kernel's absolute vertex tolerance is this
#: times the solid's largest coordinate.
KERNEL_RELATIVE_PRECISION = 2.0**-23
#: manifold3d's CrossSection (Clipper2) rounds coordinates to 8 decimals: a vertex moves
#: by up to sqrt(2)/2 * 1e-8 mm.
CROSS_SECTION_GRID_MM = 1e-8
#: float32 keeps 24 bits: a coordinate x moves by at most |x| * 2**-24 when it is written.
FLOAT32_RELATIVE = 2.0**-24
#: How many vertex tolerances apart two neighbouring cavities must be: the verifier
#: (pcprint.geometry.verify) identifies each cavity by its radii within this many vertex
#: tolerances of the written file, so cavities closer than that would be taken for each
#: other, and the loader refuses them (pcprint.spec.feasibility) rather than fail
#: verification after building.
KERNEL_SEPARATION_FACTOR = 1e3
#: How many vertex tolerances wide a gap must be: both its walls move by up to one vertex
#: tolerance, so its fluid by up to 2 / this of itself; 200 keeps that within the 1 %
#: fluid drift warning (pcprint.checks.mesh_rules).
KERNEL_GAP_FACTOR = 200.0


# ---- tessellation arithmetic ---------------------------------------------------------
def segments_for_radius(radius_mm: float, chord_tolerance_mm: float) -> int:
    """Fewest segments n (>= MIN_SEGMENTS, a multiple of 4) with sagitta r(1-cos(pi/n)) <= tol."""
    if not (radius_mm > 0.0):
        raise ValueError(f"radius must be positive, got {radius_mm!r}")
    ratio = chord_tolerance_mm / radius_mm
    if ratio >= 1.0:
        n = MIN_SEGMENTS
    else:
        n = math.ceil(math.pi / math.acos(1.0 - ratio) - 1e-9)
    n = max(MIN_SEGMENTS, n)
    n = SEGMENT_MULTIPLE * math.ceil(n / SEGMENT_MULTIPLE)
    # guard the rounding of acos: the sagitta must really be within the tolerance
    while sagitta_mm(radius_mm, n) > chord_tolerance_mm * (1.0 + 1e-12):
        n += SEGMENT_MULTIPLE
    return n


def sagitta_mm(radius_mm: float, segments: int) -> float:
    """Largest distance between the circle and its inscribed regular n-gon."""
    return radius_mm * (1.0 - math.cos(math.pi / segments))


def written_tolerance_mm(scale_mm: float) -> float:
    """A vertex's tolerance in a written file of a solid whose largest coordinate is
    ``scale_mm``: the kernel's rounding (never below CrossSection's grid) plus float32
    rounding (one ulp per coordinate, 3 coordinates)."""
    kernel = max(KERNEL_RELATIVE_PRECISION * scale_mm, CROSS_SECTION_GRID_MM)
    return kernel + math.sqrt(3.0) * FLOAT32_RELATIVE * scale_mm


def design_tolerance_mm(design: Design) -> float:
    """:func:`written_tolerance_mm` for ``design``'s solid, whose largest coordinate is its
    outer radius or its length (the part stands on z = 0)."""
    return written_tolerance_mm(max(design.outer_radius_mm, design.length_mm))


def kernel_separation_mm(design: Design) -> float:
    """How far apart neighbouring cavities of ``design`` must be for the verifier to tell
    them apart: :data:`KERNEL_SEPARATION_FACTOR` vertex tolerances."""
    return KERNEL_SEPARATION_FACTOR * design_tolerance_mm(design)


def kernel_gap_mm(design: Design) -> float:
    """The narrowest gap ``design``'s solid and its STL represent reliably:
    :data:`KERNEL_GAP_FACTOR` vertex tolerances."""
    return KERNEL_GAP_FACTOR * design_tolerance_mm(design)


def polygon_factor(segments: int) -> float:
    """Area of the inscribed regular n-gon divided by the circle's area."""
    return segments * math.sin(2.0 * math.pi / segments) / (2.0 * math.pi)


# ---- the numbers the solid is made of ------------------------------------------------------
def surface_radii(design: Design) -> list[float]:
    """Every cylindrical surface radius, innermost first (bore, gap walls, outside)."""
    radii = [design.bore_radius_mm] if design.has_bore else []
    for layer in design.layers:
        radii += [layer.gap_inner_radius_mm, layer.gap_outer_radius_mm]
    radii.append(design.outer_radius_mm)
    return radii


def _has_ties(design: Design) -> bool:
    t = design.ties
    return t is not None and bool(design.layers) and t.rings > 0 and t.per_ring > 0


def tie_surface_radii(design: Design) -> set[float]:
    """The wall surfaces the ties cross: both walls of every gap."""
    if not _has_ties(design):
        return set()
    return {r for layer in design.layers for r in (layer.gap_inner_radius_mm, layer.gap_outer_radius_mm)}


def segment_table(design: Design) -> dict[float, int]:
    """radius (mm) -> segment count, for every surface and the tie radius.

    A wall the ties cross gets a multiple of ``ties.per_ring`` (and of 4) segments, so every
    tie of a ring meets the wall's facets in the same place (see :func:`polygon_phases`)."""
    tol = design.mesh.chord_tolerance_mm
    radii = set(surface_radii(design))
    table = {r: segments_for_radius(r, tol) for r in radii}
    if _has_ties(design):
        per_ring = design.ties.per_ring
        step = per_ring * SEGMENT_MULTIPLE // math.gcd(per_ring, SEGMENT_MULTIPLE)
        for r in tie_surface_radii(design):
            table[r] = step * math.ceil(table[r] / step)
        rho = 0.5 * design.ties.diameter_mm
        table[rho] = segments_for_radius(rho, tol)
    return dict(sorted(table.items()))


def tie_sinks_mm(design: Design, layer_index: int) -> tuple[float, float]:
    """How deep a tie of gap ``layer_index`` (0-based) is sunk into its inner and outer wall.

    min(d/2, half the wall): deep enough that the tie's end disk sits wholly inside the
    wall whatever the tessellation, never more than half a wall so the ties of
    neighbouring gaps cannot meet inside it."""
    assert design.ties is not None
    rho = 0.5 * design.ties.diameter_mm
    if layer_index == 0:
        inner_wall = design.core_radius_mm - design.bore_radius_mm
    else:
        inner_wall = design.layers[layer_index - 1].wall_mm
    outer_wall = design.layers[layer_index].wall_mm
    return min(rho, 0.5 * inner_wall), min(rho, 0.5 * outer_wall)


def buildable_problems(design: Design, segments: dict[float, int] | None = None) -> Iterator[Problem]:
    """What cannot be tessellated and built as a sealed solid, as (path, message, expected).

    These are conditions on the *mesh* (inscribed polygons at the chosen segment counts),
    on top of the spec-level feasibility rules: a tolerance so coarse that two polygonal
    surfaces cross, or ties whose ends would poke out of the walls they are sunk into or
    that touch each other."""
    if segments is None:
        segments = segment_table(design)
    tol = design.mesh.chord_tolerance_mm
    radii = surface_radii(design)
    for r1, r2 in zip(radii, radii[1:]):
        apothem = r2 * math.cos(math.pi / segments[r2])
        if not apothem > r1:
            yield (
                "mesh.chord_tolerance_mm",
                f"chord tolerance {tol:g} mm is too coarse for the {r2 - r1:g} mm between radii "
                f"{r1:g} and {r2:g} mm: their polygons would cross",
                f"a tolerance well below {r2 - r1:g} mm",
            )
    if not _has_ties(design):
        return
    # (ring spacing along the span is a spec-level rule: pcprint.spec.feasibility)
    t = design.ties
    rho = 0.5 * t.diameter_mm
    for g, layer in enumerate(design.layers):
        r_a, r_b = layer.gap_inner_radius_mm, layer.gap_outer_radius_mm
        s_in, s_out = tie_sinks_mm(design, g)
        inner_apothem = r_a * math.cos(math.pi / segments[r_a])
        if t.per_ring > 1:
            clearance = 2.0 * inner_apothem * math.sin(math.pi / t.per_ring)
            if not clearance > t.diameter_mm:
                yield (
                    "ties.per_ring",
                    f"{t.per_ring} ties of {t.diameter_mm:g} mm do not fit around layer "
                    f"{layer.number}'s inner wall (radius {r_a:g} mm): neighbours would touch",
                    f"at most {max(1, int(math.pi / math.asin(min(1.0, t.diameter_mm / (2 * inner_apothem)))))} "
                    "ties per ring, or thinner ties",
                )
        # the tie's inner end disk must lie inside the inner wall's polygon ...
        if not math.hypot(r_a - s_in, rho) < inner_apothem:
            yield (
                "ties.diameter_mm",
                f"a {t.diameter_mm:g} mm tie cannot be sunk into the wall inside layer "
                f"{layer.number} (radius {r_a:g} mm, sink {s_in:g} mm): its end would poke "
                "into the gap",
                "ties thinner than the walls they join",
            )
        # ... and its outer end inside the lamella, not through it
        # the same float the surface list (and so the segment table) holds
        r_wall_out = design.layers[g + 1].gap_inner_radius_mm if g + 1 < len(design.layers) else design.outer_radius_mm
        outer_apothem = r_wall_out * math.cos(math.pi / segments[r_wall_out])
        if not math.hypot(r_b + s_out, rho) < outer_apothem:
            yield (
                "ties.diameter_mm",
                f"a {t.diameter_mm:g} mm tie sunk {s_out:g} mm into layer {layer.number}'s "
                f"{layer.wall_mm:g} mm lamella would poke through it",
                "ties thinner than the walls they join",
            )


