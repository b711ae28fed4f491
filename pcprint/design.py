"""The validated design: plain numbers, mm for geometry, SI for materials.

A :class:`Design` is what every later stage consumes (geometry, checks, physics,
outputs). It is built by :mod:`pcprint.spec` from a YAML spec, or directly in
Python. It holds no file handles and no mesh; everything derived from it (radii,
tie positions) is computed here, once, so that the geometry that is built and the
physics that is predicted use the same numbers.

Conventions
-----------
* Layer numbers are 1-based, innermost first (layer 1 surrounds the core), as in
  the model (``docs/model.md``). Spec paths are 0-based list indices
  (``layers.0.wall_mm`` is layer 1).
* Each layer is a fluid gap followed by the lamella (wall) around it.
* Z runs along the axis from 0 (bottom end cap) to ``length_mm``.
* Tie rings are evenly spaced along the cavity span: ring k of n sits at
  ``end_cap_mm + span * k / (n + 1)``. Tie j of a ring in gap g (0-based) sits at
  ``360 * j / per_ring + stagger_deg * g`` degrees from +X, reduced to [0, 360).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Mapping

from pcprint.errors import SpecError


@dataclass(frozen=True)
class Layer:
    """One fluid gap and the lamella around it."""

    number: int  # 1-based, innermost first
    gap_mm: float
    wall_mm: float
    gap_inner_radius_mm: float  # outer surface of whatever is inside (core or lamella)

    @property
    def gap_outer_radius_mm(self) -> float:
        """Inner surface of this layer's lamella."""
        return self.gap_inner_radius_mm + self.gap_mm

    @property
    def wall_outer_radius_mm(self) -> float:
        """Outer surface of this layer's lamella."""
        return self.gap_outer_radius_mm + self.wall_mm

    @property
    def lamella_mid_radius_mm(self) -> float:
        return self.gap_outer_radius_mm + 0.5 * self.wall_mm

    @property
    def gap_mid_radius_mm(self) -> float:
        return self.gap_inner_radius_mm + 0.5 * self.gap_mm


@dataclass(frozen=True)
class TieLayout:
    """Spacer ties: ``rings`` rings of ``per_ring`` radial cylinders in every gap."""

    per_ring: int
    rings: int
    diameter_mm: float
    stagger_deg: float = 0.0


@dataclass(frozen=True)
class Tie:
    """One radial spacer tie, bridging the gap of layer ``layer``."""

    layer: int  # 1-based
    ring: int  # 0-based ring index along Z
    index: int  # 0-based index around the ring
    angle_deg: float
    z_mm: float
    diameter_mm: float
    inner_radius_mm: float  # the gap's inner wall
    outer_radius_mm: float  # the gap's outer wall (inner surface of the lamella)

    @property
    def length_mm(self) -> float:
        """Length of the free span across the gap (wall to wall along the tie axis)."""
        return self.outer_radius_mm - self.inner_radius_mm


@dataclass(frozen=True)
class Material:
    """Cured lamella resin."""

    modulus_pa: float
    density_kg_m3: float
    poisson_ratio: float


#: the gas constant (J/(mol K)) of the Arrhenius law of :class:`Fluid`
GAS_CONSTANT_J_MOL_K = 8.314462618
ZERO_CELSIUS_K = 273.15
#: the reference temperature of a fluid viscosity that does not state one: the paper's
#: room-temperature value (docs/resins.md section 7)
REFERENCE_TEMPERATURE_C = 22.0
#: the activation energy of the viscosity when neither the spec nor its resin entry states
#: one: a printable acrylate's viscosity falls by roughly 80 % from 25 to 50 degC, i.e.
#: Ea = R ln 5 / (1/298.15 K - 1/323.15 K) = 51.6 kJ/mol (docs/resins.md section 7; no
#: Formlabs figure is public, confidence U)
ACTIVATION_ENERGY_J_MOL = 51_600.0


@dataclass(frozen=True)
class Fluid:
    """Uncured resin trapped in the gaps.

    ``viscosity_pa_s`` is the viscosity at ``reference_temperature_c``; the model uses it at
    the operating temperature ``temperature_c`` (None: the reference temperature, the
    value as given) through an Arrhenius law with ``activation_energy_j_mol``:
    mu(T) = mu_ref exp(Ea / R (1/T - 1/T_ref)), T in kelvin (docs/resins.md section 7)."""

    viscosity_pa_s: float
    density_kg_m3: float
    temperature_c: float | None = None
    reference_temperature_c: float = REFERENCE_TEMPERATURE_C
    activation_energy_j_mol: float = ACTIVATION_ENERGY_J_MOL

    @property
    def operating_temperature_c(self) -> float:
        """The temperature the model runs at (degC)."""
        return self.reference_temperature_c if self.temperature_c is None else self.temperature_c

    @property
    def operating_viscosity_pa_s(self) -> float:
        """The viscosity the model uses: ``viscosity_pa_s`` moved from the reference to the
        operating temperature by the Arrhenius law (exactly ``viscosity_pa_s`` at the
        reference temperature)."""
        t, t_ref = self.operating_temperature_c, self.reference_temperature_c
        if t == t_ref:
            return self.viscosity_pa_s
        inv = 1.0 / (t + ZERO_CELSIUS_K) - 1.0 / (t_ref + ZERO_CELSIUS_K)
        return self.viscosity_pa_s * math.exp(self.activation_energy_j_mol / GAS_CONSTANT_J_MOL_K * inv)


@dataclass(frozen=True)
class PrintSettings:
    orientation: str = "axis-vertical"  # "axis-vertical" | "axis-horizontal"
    layer_height_mm: float = 0.05
    resin: str | None = None  # Formlabs material code, e.g. "FLFL8001"; None = unknown


@dataclass(frozen=True)
class MeshSettings:
    chord_tolerance_mm: float = 0.005
    max_triangles: int = 2_000_000  # size budget; specs estimated above it are refused


@dataclass(frozen=True)
class CoreModel:
    """How the core's lumped terms are obtained (docs/model.md section 4).

    Any explicit value overrides the derived one. ``series_stiffness_n_per_m`` of
    None means K_sc is infinite (no series core spring)."""

    damping_ratio: float = 0.05
    parallel_stiffness_n_per_m: float | None = None  # K_pc
    damping_n_s_per_m: float | None = None  # B_sc
    mass_kg: float | None = None  # M_c
    series_stiffness_n_per_m: float | None = None  # K_sc


@dataclass(frozen=True)
class ModelOptions:
    """The conventions of docs/model.md section 3; defaults are docs/model.md's defaults."""

    formulas: str = "corrected"  # "corrected" | "paper" (comparison only)
    radius: str = "gap_mid"  # "gap_mid" (gap mid-radius for B, K_M and M_f; the whole part supports it) | "lamella_mid" (the paper's)
    area: str = "per_layer"  # "per_layer" | "common"
    lamella_mass: str = "series"  # "series" | "node" | "none"
    fluid_inertance: bool = False
    lamella_bending: bool = False
    mechanical_length: str = "part"  # "part" | "cavity_span"
    squeeze_film: str = "open-ends"  # "open-ends" (docs/model.md, p = 0 at z = 0, L) | "sealed-ends" (no flux at the caps)
    elasticity: str = "lumped"  # "lumped" (docs/model.md's closed forms) | "fe" (the continuum check's FE values)
    load_angle_deg: float = 0.0  # alpha, direction of the squeeze
    core: CoreModel = field(default_factory=CoreModel)


@dataclass(frozen=True)
class Design:
    """A complete, validated corpuscle design."""

    name: str
    length_mm: float
    end_cap_mm: float
    core_radius_mm: float
    bore_diameter_mm: float  # 0 = solid core, no bore
    layers: tuple[Layer, ...]
    lamella: Material
    fluid: Fluid
    ties: TieLayout | None = None
    matrix_modulus_pa: float | None = None  # continuous matrix (no ties) - biological
    printer: str = "form2"
    description: str = ""
    print: PrintSettings = field(default_factory=PrintSettings)
    mesh: MeshSettings = field(default_factory=MeshSettings)
    model: ModelOptions = field(default_factory=ModelOptions)
    # Provenance, not geometry: excluded from equality.
    source: str | None = field(default=None, compare=False)  # file the spec came from
    spec: Mapping[str, Any] = field(default_factory=dict, compare=False, repr=False)
    locations: Mapping[str, tuple[int, int]] = field(default_factory=dict, compare=False, repr=False)
    # spec path -> the ``--set path=value`` it came from (for paths set on the command line)
    overridden: Mapping[str, str] = field(default_factory=dict, compare=False, repr=False)
    # the ``path=value`` overrides the design was loaded with, in the order given
    overrides: tuple[str, ...] = field(default=(), compare=False, repr=False)
    # spec paths filled from the resin library entry ``spec["resin"]`` (not given in the spec)
    resin_fields: tuple[str, ...] = field(default=(), compare=False, repr=False)
    meta: Mapping[str, Any] = field(default_factory=dict, compare=False, repr=False)
    expect: Mapping[str, Any] = field(default_factory=dict, compare=False, repr=False)

    # ---- derived sizes -------------------------------------------------------
    @property
    def bore_radius_mm(self) -> float:
        return 0.5 * self.bore_diameter_mm

    @property
    def outer_radius_mm(self) -> float:
        return self.layers[-1].wall_outer_radius_mm if self.layers else self.core_radius_mm

    @property
    def cavity_span_mm(self) -> float:
        """Axial length of every sealed cavity (length minus both end caps)."""
        return self.length_mm - 2.0 * self.end_cap_mm

    @property
    def cavity_z_mm(self) -> tuple[float, float]:
        return (self.end_cap_mm, self.length_mm - self.end_cap_mm)

    @property
    def has_bore(self) -> bool:
        return self.bore_diameter_mm > 0.0

    def location(self, path: str) -> tuple[int, int] | None:
        """(line, column) of a spec path in its file, 1-based, if known.

        Falls back to the nearest enclosing path that has a location."""
        while path:
            if path in self.locations:
                return self.locations[path]
            path = path.rpartition(".")[0]
        return None

    def spec_error(self, path: str, message: str, expected: str | None = None):
        """A :class:`~pcprint.errors.SpecError` at ``path``, located where its value came
        from (:meth:`origin`: the file's line, or the ``--set`` that set it)."""

        file, line, col = self.origin(path)
        return SpecError(message, file=file, line=line, col=col, path=path, expected=expected)

    def origin(self, path: str) -> tuple[str | None, int | None, int | None]:
        """Where a spec path's value came from, as (file, line, column) for a message.

        The nearest enclosing path that is known decides: set by ``--set`` ->
        (``"--set path=value"``, None, None); in the file -> (source, line, column);
        otherwise (a default, or a Design made in Python) -> (source, None, None)."""
        p = path
        while p:
            if p in self.overridden:
                return (self.overridden[p], None, None)
            if p in self.locations:
                line, col = self.locations[p]
                return (self.source, line, col)
            p = p.rpartition(".")[0]
        return (self.source, None, None)

    def tie_rings_z_mm(self) -> tuple[float, ...]:
        if self.ties is None:
            return ()
        z0, span, n = self.end_cap_mm, self.cavity_span_mm, self.ties.rings
        return tuple(z0 + span * (k + 1) / (n + 1) for k in range(n))

    def tie_angles_deg(self, layer_index: int) -> tuple[float, ...]:
        """The angles of the ties in gap ``layer_index`` (0-based); every ring has the same."""
        if self.ties is None:
            return ()
        t = self.ties
        # stagger_deg * g reduced mod 360 *before* the j term is added: with a huge stagger
        # (1e300) the sum would otherwise round the j term away and every tie coincide.
        # fmod is exact, so fmod(fmod(s, 360) * g, 360) is (s * g) mod 360 to one rounding,
        # and it cannot overflow.
        stagger = math.fmod(math.fmod(t.stagger_deg, 360.0) * layer_index, 360.0)
        return tuple(_wrap_deg(360.0 * j / t.per_ring + stagger) for j in range(t.per_ring))

    def tie_positions(self) -> tuple[Tie, ...]:
        """Every tie the geometry builds, in a fixed order (layer, ring, index)."""
        if self.ties is None:
            return ()
        t = self.ties
        out = []
        for g, layer in enumerate(self.layers):
            angles = self.tie_angles_deg(g)
            for ring, z in enumerate(self.tie_rings_z_mm()):
                for j, angle in enumerate(angles):
                    out.append(
                        Tie(
                            layer=layer.number,
                            ring=ring,
                            index=j,
                            angle_deg=angle,
                            z_mm=z,
                            diameter_mm=t.diameter_mm,
                            inner_radius_mm=layer.gap_inner_radius_mm,
                            outer_radius_mm=layer.gap_outer_radius_mm,
                        )
                    )
        return tuple(out)


def _wrap_deg(a: float) -> float:
    """``a`` degrees reduced to [0, 360)."""
    a = math.fmod(a, 360.0)
    if a < 0.0:
        a += 360.0
    return 0.0 if a >= 360.0 else a  # -1e-17 + 360 rounds to 360


def make_layers(core_radius_mm: float, gaps_walls: list[tuple[float, float]]) -> tuple[Layer, ...]:
    """Stack (gap_mm, wall_mm) pairs outward from the core."""
    layers = []
    r = core_radius_mm
    for i, (gap, wall) in enumerate(gaps_walls):
        layer = Layer(number=i + 1, gap_mm=gap, wall_mm=wall, gap_inner_radius_mm=r)
        layers.append(layer)
        r = layer.wall_outer_radius_mm  # exactly the previous surface, no re-summed rounding
    return tuple(layers)
