"""Lumped elements of the corpuscle network (docs/model.md sections 3-5), in SI.

Everything here is computed for a *batch* of designs at once (numpy arrays of shape
``(designs, layers)``); a single design is a batch of one, so the vectorised sweep
and a single ``pcprint response`` run exactly the same code.

Geometry arrives in mm (the :class:`pcprint.design.Design` contract) and is converted
to metres in exactly one place, :func:`_si_rows` (``MM_TO_M``). Materials are SI
already.

Conventions (docs/model.md section 3) come from :class:`pcprint.design.ModelOptions`; each
design in a batch may use its own options.

Choices docs/model.md leaves open, and where this module goes beyond it:

* ``area: common`` uses one area for every element, the outer lamella's 2 pi R_N L;
  the core's A_c becomes it too, for its stiffness *and* its mass (M_c is scaled by
  A_common / (2 pi b L), and B_sc follows from both), so the core's own resonance
  sqrt(K_pc/M_c) does not move with the layer count; the tie-derived K_M keeps its
  stiffness per area (K_M / A of its own layer). Every K, B and M is then proportional
  to the one area, so any common choice gives the same T (a common factor cancels).
* ``radius: gap_mid`` (the default) puts B, K_M and the fluid inertance M_f (the fluid
  elements) at the gap mid-radius; K_L and M stay on the lamella mid-surface.
  ``radius: lamella_mid`` (the paper's model) puts every element at the lamella
  mid-surface.
* ``formulas: paper`` changes only K_L (R for R^2) and B (H for H^3); the paper gives no
  core formulas, so the core is the same tube in both variants.
* ties present *and* a matrix modulus: the ties are used (the matrix is for designs
  without ties) and the derivation string says so.
* ``lamella_mass: node`` on the outer lamella has no effect: its displacement is the
  input X_N.
* the axial membrane term of the core uses the same F factor with R_m = (a + b) / 2
  and the core's wall b - a as its thickness (docs/model.md section 4).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

import numpy as np

from pcprint.design import Design
from pcprint.errors import SpecError

MM_TO_M = 1e-3  # the one unit conversion of the physics

ASSUMPTIONS = (
    "resin Poisson ratio, cured resin density and liquid resin density are the spec's "
    "values (docs/model.md: 0.45, 1150 kg/m3, 1100 kg/m3 are assumed, not sourced)",
    "core damping ratio is model.core.damping_ratio (0.05 by default, assumed)",
    "the core is an elastic tube of lamella material (plane-strain Michell solution); "
    "its own ends are not modelled",
)

_FORMULAS = ("corrected", "paper")
_RADIUS = ("lamella_mid", "gap_mid")
_AREA = ("per_layer", "common")
_MASS = ("series", "node", "none")
_LENGTH = ("part", "cavity_span")
_SQUEEZE = ("open-ends", "sealed-ends")
_ELASTICITY = ("lumped", "fe")


# --------------------------------------------------------------------------------------
# The elastic core: exact plane-strain solution for a tube under p cos(2 theta)
# --------------------------------------------------------------------------------------
def tube_stiffness_factor(bore_ratio, poisson_ratio) -> np.ndarray:
    """Dimensionless radial compliance of a hollow cylinder (plane strain).

    Returns ``U_hat = 2 G u / (p b)`` for the amplitude ``u`` of the inward radial
    displacement at ``r = b`` when the outer surface carries the normal traction
    ``sigma_rr = -p cos 2theta`` with no shear and the bore ``r = a`` is traction-free.
    Then ``k_c = p / u = 2 G / (b U_hat)``.

    Airy stress function ``phi = (C1 r^2 + C2 r^4 + C3 r^-2 + C4) cos 2theta`` (Michell);
    with ``b = 1``, ``p = 1`` and the scaled unknowns ``C3 = D3 beta^4``,
    ``C4 = D4 beta^2`` (``beta = a/b``) the 4x4 system stays well conditioned as the
    bore closes (beta -> 0), where it tends to the solid cylinder,
    ``U_hat = 1 - 2 nu / 3``.

    Stresses (per cos 2theta / sin 2theta)::

        sigma_rr  = -(2 C1 + 6 C3 r^-4 + 4 C4 r^-2)
        sigma_rth =   2 C1 + 6 C2 r^2 - 6 C3 r^-4 - 2 C4 r^-2
    Displacement (plane strain, kappa = 3 - 4 nu)::

        2 G u_r = -2 C1 r + (kappa - 3) C2 r^3 + 2 C3 r^-3 + (kappa + 1) C4 r^-1

    Vectorised: ``bore_ratio`` and ``poisson_ratio`` broadcast to one shape.
    """
    beta, nu = np.broadcast_arrays(np.asarray(bore_ratio, float), np.asarray(poisson_ratio, float))
    shape = beta.shape
    beta = beta.ravel()
    nu = nu.ravel()
    kappa = 3.0 - 4.0 * nu
    b2, b4 = beta**2, beta**4
    n = beta.size
    A = np.zeros((n, 4, 4))
    rhs = np.zeros((n, 4))
    # unknowns x = (C1, C2, D3, D4)
    # r = b (=1): sigma_rr = -1  ->  2C1 + 6 D3 beta^4 + 4 D4 beta^2 = 1
    A[:, 0] = np.stack([np.full(n, 2.0), np.zeros(n), 6.0 * b4, 4.0 * b2], axis=1)
    rhs[:, 0] = 1.0
    # r = b: no shear        ->  2C1 + 6C2 - 6 D3 beta^4 - 2 D4 beta^2 = 0
    A[:, 1] = np.stack([np.full(n, 2.0), np.full(n, 6.0), -6.0 * b4, -2.0 * b2], axis=1)
    # r = a: sigma_rr = 0    ->  2C1 + 6 D3 + 4 D4 = 0        (C3 a^-4 = D3, C4 a^-2 = D4)
    A[:, 2] = np.stack([np.full(n, 2.0), np.zeros(n), np.full(n, 6.0), np.full(n, 4.0)], axis=1)
    # r = a: no shear        ->  2C1 + 6 C2 beta^2 - 6 D3 - 2 D4 = 0
    A[:, 3] = np.stack([np.full(n, 2.0), 6.0 * b2, np.full(n, -6.0), np.full(n, -2.0)], axis=1)
    x = np.linalg.solve(A, rhs[..., None])[..., 0]
    c1, c2, d3, d4 = x.T
    two_g_u = -2.0 * c1 + (kappa - 3.0) * c2 + 2.0 * d3 * b4 + (kappa + 1.0) * d4 * b2
    return (-two_g_u).reshape(shape)  # inward displacement is positive


def solid_core_stiffness_pa_per_m(radius_m, modulus_pa, poisson_ratio):
    """Closed form for the solid cylinder (docs/model.md section 4): k_c = 2G / (b (1 - 2 nu/3))."""
    g = np.asarray(modulus_pa) / (2.0 * (1.0 + np.asarray(poisson_ratio)))
    return 2.0 * g / (np.asarray(radius_m) * (1.0 - 2.0 * np.asarray(poisson_ratio) / 3.0))


def tube_core_stiffness_pa_per_m(outer_radius_m, bore_radius_m, modulus_pa, poisson_ratio):
    """Pressure per inward radial displacement of the tube (plane strain), Pa/m."""
    b = np.asarray(outer_radius_m, float)
    g = np.asarray(modulus_pa) / (2.0 * (1.0 + np.asarray(poisson_ratio)))
    u_hat = tube_stiffness_factor(np.asarray(bore_radius_m) / b, poisson_ratio)
    return 2.0 * g / (b * u_hat)


def sealed_ends_factor(radius_m, length_m, z0_m, z1_m, n_quad: int = 48) -> np.ndarray:
    """B with the cavity's ends sealed over docs/model.md's open-ends B, per gap (broadcasts).

    The gap's Reynolds equation, unwrapped (x = R theta) with a uniform film H, under the
    wall velocity of the mode ``w' cos 2theta sin(pi z / L)``::

        (H^3 / 12 mu) (p_xx + p_zz) = w' cos 2theta sin(pi z / L)

    is separable: ``p = -(12 mu w' / H^3) cos 2theta q(z)`` with ``q'' - k^2 q = -sin(m z)``
    (k = 2/R, m = pi/L). docs/model.md's B takes q = sin(m z)/(k^2 + m^2), which vanishes at
    z = 0 and L (fluid free to leave: *open ends*). The printed cavity spans z0..z1 and
    is sealed there: q'(z0) = q'(z1) = 0. Exactly::

        q = sin(m z)/(k^2 + m^2) + P e^{-k (z - z0)} + Q e^{-k (z1 - z)}

    (decaying exponentials, no overflow for any k (z1 - z0)), with P and Q from the two
    no-flux conditions. The lumped B is the Galerkin projection of the pressure on the
    mode (the power it dissipates), so the factor is
    ``int_{z0}^{z1} q sin(m z) dz / int_0^L sin^2(m z)/(k^2 + m^2) dz``, evaluated by
    Gauss-Legendre quadrature (``n_quad`` points: smooth integrands, exact to ~1e-12
    for the printed and biological sizes)."""
    R, L, z0, z1 = np.broadcast_arrays(*(np.asarray(x, float) for x in (radius_m, length_m, z0_m, z1_m)))
    k = 2.0 / R
    m = math.pi / L
    s2 = k * k + m * m
    lc = z1 - z0
    e = np.exp(-k * lc)
    # q'(z) = m cos(m z)/s2 - k P e^{-k(z-z0)} + k Q e^{-k(z1-z)} = 0 at z0 and z1
    g0 = m * np.cos(m * z0) / s2
    g1 = m * np.cos(m * z1) / s2
    # -k P + k Q e = -g0 ;  -k P e + k Q = -g1
    kp = (g0 - e * g1) / (1.0 - e * e)
    kq = (e * g0 - g1) / (1.0 - e * e)
    P, Q = kp / k, kq / k
    x, w = _gauss_legendre(n_quad)
    zq = z0[..., None] + (0.5 * (x + 1.0)) * lc[..., None]
    wq = 0.5 * w * lc[..., None]
    sq = np.sin(m[..., None] * zq)
    q = sq / s2[..., None] + P[..., None] * np.exp(-k[..., None] * (zq - z0[..., None])) + Q[..., None] * np.exp(
        -k[..., None] * (z1[..., None] - zq)
    )
    sealed = np.sum(wq * q * sq, axis=-1)
    open_ = 0.5 * L / s2
    return sealed / open_


@functools.lru_cache(maxsize=8)
def _gauss_legendre(n: int):
    """Gauss-Legendre nodes and weights (cached: computing them is most of the cost of a
    one-design network, which a fit evaluates hundreds of times)."""
    x, w = np.polynomial.legendre.leggauss(n)
    x.setflags(write=False)
    w.setflags(write=False)
    return x, w


def _f_factor(length_m, radius_m):
    return 1.0 + 4.0 * length_m**2 / (math.pi**2 * radius_m**2)


# --------------------------------------------------------------------------------------
# Result containers
# --------------------------------------------------------------------------------------
@dataclass
class NetworkBatch:
    """Element arrays for a batch of designs with the same layer count.

    The evaluable network (what :mod:`pcprint.physics.network` needs):

    * ``Ms`` (D, N): inertance in the series branch (lamella mass when
      ``lamella_mass: series`` plus fluid inertance when on) [kg]
    * ``B`` (D, N) [N s/m], ``K_M`` (D, N) [N/m]: the rest of the series branch
    * ``K_L`` (D, N) [N/m] and ``Mn`` (D, N) [kg]: node to ground (lamella stiffness,
      lamella mass when ``lamella_mass: node``)
    * core (D,): ``K_pc``, ``B_sc``, ``M_c``, ``K_sc`` (``inf`` = no series spring)

    Plus the descriptive arrays reported per layer and per design (``info``).
    """

    Ms: np.ndarray
    B: np.ndarray
    K_M: np.ndarray
    K_L: np.ndarray
    Mn: np.ndarray
    K_pc: np.ndarray
    B_sc: np.ndarray
    M_c: np.ndarray
    K_sc: np.ndarray
    layer_arrays: dict[str, np.ndarray] = field(default_factory=dict)
    core_arrays: dict[str, np.ndarray] = field(default_factory=dict)
    info: list[dict[str, Any]] = field(default_factory=list)

    @property
    def n_designs(self) -> int:
        return self.B.shape[0]

    @property
    def n_layers(self) -> int:
        return self.B.shape[1]

    def take(self, idx) -> "NetworkBatch":
        """A sub-batch (designs ``idx``), same layer count."""
        idx = np.atleast_1d(np.asarray(idx))
        return NetworkBatch(
            **{k: getattr(self, k)[idx] for k in ("Ms", "B", "K_M", "K_L", "Mn", "K_pc", "B_sc", "M_c", "K_sc")},
            layer_arrays={k: v[idx] for k, v in self.layer_arrays.items()},
            core_arrays={k: v[idx] for k, v in self.core_arrays.items()},
            info=[self.info[i] for i in idx],
        )

    def scaled(self, factor: float) -> "NetworkBatch":
        """Every K, B and M times ``factor`` (T must not change: docs/model.md section 3)."""
        f = float(factor)
        return NetworkBatch(
            Ms=self.Ms * f, B=self.B * f, K_M=self.K_M * f, K_L=self.K_L * f, Mn=self.Mn * f,
            K_pc=self.K_pc * f, B_sc=self.B_sc * f, M_c=self.M_c * f, K_sc=self.K_sc * f,
            layer_arrays=self.layer_arrays, core_arrays=self.core_arrays, info=self.info,
        )


@dataclass
class Network:
    """The elements of one design (a batch of one, with per-layer/core dicts)."""

    batch: NetworkBatch

    @property
    def n_layers(self) -> int:
        return self.batch.n_layers

    def layers(self) -> list[dict[str, Any]]:
        """Per layer, SI: radii and areas used, K_L, B, K_M, M (+ M_f, bending term)."""
        b = self.batch
        info = b.info[0]
        out = []
        for i in range(b.n_layers):
            row: dict[str, Any] = {"layer": i + 1}
            for key, arr in b.layer_arrays.items():
                row[key] = int(arr[0, i]) if key == "ties" else float(arr[0, i])
            row["K_M_derivation"] = info["K_M_derivation"]
            out.append(row)
        return out

    def core(self) -> dict[str, Any]:
        b = self.batch
        info = b.info[0]
        k_sc = float(b.K_sc[0])
        out: dict[str, Any] = {
            "K_pc": float(b.K_pc[0]),
            "B_sc": float(b.B_sc[0]),
            "M_c": float(b.M_c[0]),
            "K_sc": k_sc if math.isfinite(k_sc) else None,
            "K_sc_infinite": not math.isfinite(k_sc),
            "derivation": dict(info["core_derivation"]),
        }
        for key, arr in b.core_arrays.items():
            out[key] = float(arr[0])
        return out

    def options(self) -> dict[str, Any]:
        return dict(self.batch.info[0]["model"])


# --------------------------------------------------------------------------------------
# Design -> arrays
# --------------------------------------------------------------------------------------
def _check_options(d: Design) -> None:
    m = d.model
    for path, value, allowed in (
        ("model.formulas", m.formulas, _FORMULAS),
        ("model.radius", m.radius, _RADIUS),
        ("model.area", m.area, _AREA),
        ("model.lamella_mass", m.lamella_mass, _MASS),
        ("model.mechanical_length", m.mechanical_length, _LENGTH),
        ("model.squeeze_film", m.squeeze_film, _SQUEEZE),
        ("model.elasticity", m.elasticity, _ELASTICITY),
    ):
        if value not in allowed:
            raise d.spec_error(path, f"unknown value {value!r}", "one of " + ", ".join(allowed))
    if not d.layers:
        raise SpecError("no layers", file=d.source, path="layers", expected="at least one layer")


def _tie_factor(d: Design, length_m: float, z0_mm: float) -> tuple[np.ndarray, np.ndarray]:
    """Per layer: sum_j cos^2(2(theta_j - alpha)) sin^2(pi z_j / L) over the ties built,
    and each layer's tie count. The ties of :meth:`Design.tie_positions` are every ring
    height times every angle of the layer (:meth:`Design.tie_rings_z_mm`,
    :meth:`Design.tie_angles_deg`), so the sum is the product of a sum over the rings and a
    sum over the angles (vectorised: a search evaluates thousands of tie layouts)."""
    n = len(d.layers)
    alpha = math.radians(d.model.load_angle_deg)
    z_m = (np.array(d.tie_rings_z_mm(), float) - z0_mm) * MM_TO_M
    along = float(np.sum(np.sin(math.pi * z_m / length_m) ** 2))
    angles = np.radians(np.array([d.tie_angles_deg(g) for g in range(n)], float))  # (layers, per ring)
    around = np.sum(np.cos(2.0 * (angles - alpha)) ** 2, axis=1)
    return around * along, np.full(n, float(z_m.size * angles.shape[1]))


def _tie_key(d: Design):
    """Everything the tie angles and heights depend on (not the radii, nor the tie
    diameter): designs of a sweep that share it share one :meth:`Design.tie_positions`
    evaluation (a search over tie diameters or radial sizes pays for it once)."""
    t = d.ties
    return ((t.per_ring, t.rings, t.stagger_deg), len(d.layers), d.end_cap_mm, d.length_mm,
            d.model.mechanical_length, d.model.load_angle_deg)


# The tie sums of :func:`_tie_factor` by :func:`_tie_key`, kept between batches: a pure
# memo (the sums depend on the key alone), so that a search evaluating many small batches
# of designs that share tie layouts (pcprint design) pays for each layout once.
_TIE_CACHE: dict[Any, tuple[np.ndarray, np.ndarray]] = {}
_TIE_CACHE_MAX = 50_000


def _si_rows(designs: Sequence[Design]) -> dict[str, np.ndarray]:
    """Pull the plain numbers out of the designs; mm -> m happens here and only here."""
    lay = np.array(
        [[(la.gap_mm, la.wall_mm, la.gap_inner_radius_mm) for la in d.layers] for d in designs], float
    ) * MM_TO_M
    mm = np.array(
        [
            (
                d.length_mm,
                d.cavity_span_mm,
                d.end_cap_mm,
                d.core_radius_mm,
                d.bore_radius_mm,
                d.ties.diameter_mm if d.ties is not None else 0.0,
            )
            for d in designs
        ],
        float,
    ) * MM_TO_M
    si = np.array(
        [
            (
                d.lamella.modulus_pa,
                d.lamella.density_kg_m3,
                d.lamella.poisson_ratio,
                d.fluid.operating_viscosity_pa_s,  # at the operating temperature (docs/resins.md section 7)
                d.fluid.density_kg_m3,
                d.matrix_modulus_pa if d.matrix_modulus_pa is not None else 0.0,
            )
            for d in designs
        ],
        float,
    )
    out = {"gap": lay[..., 0], "wall": lay[..., 1], "r_gap_inner": lay[..., 2]}
    out.update(zip(("length", "span", "end_cap", "core_b", "core_a", "tie_d"), mm.T))
    out.update(zip(("E", "rho", "nu", "mu", "rho_f", "E_M"), si.T))
    return out


def _describe(d: Design, tube: bool, km_how: str, length_m: float) -> dict[str, Any]:
    """How each term was obtained and every model option with its value."""
    cm = d.model.core
    shape = "tube" if tube else "solid cylinder"
    how = {
        "K_pc": "override"
        if cm.parallel_stiffness_n_per_m is not None
        else "derived: finite elements, 3D tube clamped to the end caps (model.elasticity: fe), times A_c"
        if d.model.elasticity == "fe" and tube
        else f"derived: {shape} (exact plane-strain Michell solution, k_c = p/u_r) + axial membrane term, times A_c",

        "M_c": "override"
        if cm.mass_kg is not None
        else f"derived: {shape}, rho pi (b^2 - a^2) L"
        + (" times A_c / (2 pi b L) (area: common)" if d.model.area == "common" else ""),
        "B_sc": "override"
        if cm.damping_n_s_per_m is not None
        else f"derived: 2 zeta sqrt(K_pc M_c), zeta = {cm.damping_ratio:g}",
        "K_sc": "override" if cm.series_stiffness_n_per_m is not None else "default: infinite (no series core spring)",
    }
    m = d.model
    return {
        "K_M_derivation": km_how,
        "core_derivation": how,
        "model": {
            "formulas": m.formulas,
            "radius": m.radius,
            "area": m.area,
            "lamella_mass": m.lamella_mass,
            "fluid_inertance": bool(m.fluid_inertance),
            "lamella_bending": bool(m.lamella_bending),
            "mechanical_length": m.mechanical_length,
            "mechanical_length_m": length_m,
            "squeeze_film": m.squeeze_film,
            "elasticity": m.elasticity,
            "load_angle_deg": float(m.load_angle_deg),
            "core": {
                "damping_ratio": cm.damping_ratio,
                "parallel_stiffness_n_per_m": cm.parallel_stiffness_n_per_m,
                "damping_n_s_per_m": cm.damping_n_s_per_m,
                "mass_kg": cm.mass_kg,
                "series_stiffness_n_per_m": cm.series_stiffness_n_per_m,
            },
            "assumptions": list(ASSUMPTIONS),
            "label": "corrected (docs/model.md)"
            if m.formulas == "corrected"
            else "PAPER'S PRINTED FORMULAS (R, H instead of R^2, H^3): dimensionally inconsistent, comparison only",
        },
    }


def _descriptions(designs: Sequence[Design], tube: np.ndarray, km_how: Sequence[str], L: np.ndarray) -> list[dict]:
    """:func:`_describe` of every design: one dict per distinct (options object, core shape,
    K_M source, mechanical length), shared by the designs of a sweep that have the same (they
    are read-only); a length of its own (a draw of length_mm) copies its options' description
    with that length, since nothing else in it depends on the length."""
    info = []
    described: dict[Any, dict[str, Any]] = {}
    for i, d in enumerate(designs):
        key = (id(d.model), bool(tube[i]), km_how[i])
        length = float(L[i])
        if key not in described:
            described[key] = _describe(d, bool(tube[i]), km_how[i], length)
        base = described[key]
        if base["model"]["mechanical_length_m"] != length:
            base = described.setdefault(key + (length,), {**base, "model": {**base["model"], "mechanical_length_m": length}})
        info.append(base)
    return info


def network_elements_batch(designs: Sequence[Design]) -> NetworkBatch:
    """Elements of many designs with the same layer count, vectorised over designs."""
    designs = list(designs)
    n_layers = _check_batch(designs)
    v = _si_rows(designs)
    opts = _option_columns(designs)
    flags = opts[:, :12] > 0.5
    paper, gap_radius = flags[:, 0, None], flags[:, 1, None]
    common_area = flags[:, 2]
    mass_series, mass_node = flags[:, 3, None], flags[:, 4, None]
    inertance, bending = flags[:, 5, None], flags[:, 6, None]
    use_span = flags[:, 7]
    sealed = opts[:, 17] > 0.5

    L = np.where(use_span, v["span"], v["length"])  # (D,)
    Lc = L[:, None]
    H = v["gap"]
    T = v["wall"]
    R_lam = v["r_gap_inner"] + H + 0.5 * T  # lamella mid-surface
    R_gmid = v["r_gap_inner"] + 0.5 * H
    R_fl = np.where(gap_radius, R_gmid, R_lam)  # radius for B, K_M (and M_f)
    # Area: per layer 2 pi R L; "common": one area for every element - the outer
    # lamella's (the core's mass too, so any common choice gives the same T).
    A_common = 2.0 * math.pi * R_lam[:, -1] * L  # (D,)
    A_lam = np.where(common_area[:, None], A_common[:, None], 2.0 * math.pi * R_lam * Lc)
    A_fl_own = 2.0 * math.pi * R_fl * Lc
    A_fl = np.where(common_area[:, None], A_common[:, None], A_fl_own)
    F_lam = _f_factor(Lc, R_lam)
    F_fl = _f_factor(Lc, R_fl)
    E = v["E"][:, None]
    nu = v["nu"][:, None]

    # K_L = E T A / (R^2 F^2)  [paper: R instead of R^2 - wrong units, comparison only]
    K_L = np.where(paper, E * T * A_lam / (R_lam * F_lam**2), E * T * A_lam / (R_lam**2 * F_lam**2))
    # Morley bending term D (lambda^2 + 3)^2 / R^4 per unit area (off by default)
    lam = math.pi * R_lam / Lc
    D_b = E * T**3 / (12.0 * (1.0 - nu**2))
    K_bend = np.where(bending, A_lam * D_b * (lam**2 + 3.0) ** 2 / R_lam**4, 0.0)
    K_L = K_L + K_bend
    # B = 12 mu L^2 A / (pi^2 H^3 F)  [paper: H instead of H^3]
    mu = v["mu"][:, None]
    B = np.where(
        paper,
        12.0 * mu * Lc**2 * A_fl / (math.pi**2 * H * F_fl),
        12.0 * mu * Lc**2 * A_fl / (math.pi**2 * H**3 * F_fl),
    )
    # sealed ends: the Reynolds equation with no flux through the caps (a factor on B)
    z0 = np.where(use_span, 0.0, v["end_cap"])
    z1 = z0 + v["span"]
    seal = (np.where(sealed[:, None], sealed_ends_factor(R_fl, Lc, z0[:, None], z1[:, None]), 1.0)
            if sealed.any() else np.ones_like(R_fl))
    B = B * seal
    M_lam = v["rho"][:, None] * T * A_lam
    # the film's kinetic energy in the same flow as B dissipates in: with the Poiseuille
    # profile both are integrals of |grad p|^2 over the gap (M_f / B = rho_f H^2 / (10 mu)),
    # so sealed ends scale M_f by the same factor as B (docs/model-notes.md, Sealed ends)
    M_f = np.where(inertance, 1.2 * v["rho_f"][:, None] * A_fl * Lc**2 / (math.pi**2 * H * F_fl) * seal, 0.0)
    Ms = np.where(mass_series, M_lam, 0.0) + M_f
    Mn = np.where(mass_node, M_lam, 0.0)

    tie_sum, tie_count, k_tie, K_M, km_how = _tie_elements(designs, v, L, H, A_fl, A_fl_own, n_layers)

    K_L, K_pc, M_c, B_sc, K_sc, core_arrays = _core_elements(designs, v, L, A_common, flags, opts, K_L, A_lam)
    info = _descriptions(designs, v["core_a"] > 0, km_how, L)

    layer_arrays = {
        "R_m": R_lam,
        "R_fluid_m": R_fl,
        "A_m2": A_lam,
        "A_fluid_m2": A_fl,
        "T_m": T,
        "H_m": H,
        "F": F_lam,
        "K_L": K_L,
        "K_bending": K_bend,
        "B": B,
        "B_sealed_over_open": seal,
        "K_M": K_M,
        "M": M_lam,
        "M_f": M_f,
        "k_tie": k_tie,
        "ties": tie_count,
        "tie_mode_sum": tie_sum,
    }
    return NetworkBatch(
        Ms=Ms, B=B, K_M=K_M, K_L=K_L, Mn=Mn, K_pc=K_pc, B_sc=B_sc, M_c=M_c, K_sc=K_sc,
        layer_arrays=layer_arrays, core_arrays=core_arrays, info=info,
    )


def _check_batch(designs: list[Design]) -> int:
    """The layer count all ``designs`` share (each distinct options checked once)."""
    if not designs:
        raise ValueError("no designs")
    n_layers = len(designs[0].layers)
    # the designs of a batch (a Monte Carlo draw's, a sweep's) share ModelOptions objects:
    # each object is checked once, found by identity (hashing one hashes every option)
    checked: set[int] = set()
    for d in designs:
        if id(d.model) not in checked or not d.layers:
            _check_options(d)
            checked.add(id(d.model))
        if len(d.layers) != n_layers:
            raise ValueError("network_elements_batch needs designs with the same layer count")
    return n_layers


def _option_columns(designs: Sequence[Design]) -> np.ndarray:
    """The model options as columns (D, 18): 12 booleans, the core's four given values
    (NaN when not given), its damping ratio and sealed ends."""
    # options as boolean columns; one row per distinct ModelOptions value (a sweep
    # shares one), so 10,000 designs cost a dictionary lookup each
    rows: dict[int, tuple] = {}

    def opt_row(m):
        r = rows.get(id(m))
        if r is None:
            c = m.core
            r = rows[id(m)] = (
                m.formulas == "paper", m.radius == "gap_mid", m.area == "common",
                m.lamella_mass == "series", m.lamella_mass == "node", bool(m.fluid_inertance),
                bool(m.lamella_bending), m.mechanical_length == "cavity_span",
                c.parallel_stiffness_n_per_m is not None, c.mass_kg is not None,
                c.damping_n_s_per_m is not None, c.series_stiffness_n_per_m is not None,
            ) + tuple(
                np.nan if x is None else float(x)
                for x in (c.parallel_stiffness_n_per_m, c.mass_kg, c.damping_n_s_per_m, c.series_stiffness_n_per_m)
            ) + (float(c.damping_ratio), m.squeeze_film == "sealed-ends")
        return r

    return np.array([opt_row(d.model) for d in designs], float)


def _tie_elements(designs: Sequence[Design], v: dict[str, np.ndarray], L: np.ndarray, H: np.ndarray, A_fl: np.ndarray,
                  A_fl_own: np.ndarray, n_layers: int):
    """K_M of every layer from the ties actually built (printed), else the matrix modulus
    (biological), else 0: ``(tie_sum, tie_count, k_tie, K_M, km_how)``."""
    D = len(designs)
    E = v["E"][:, None]
    # K_M: ties actually built (printed), else the matrix modulus (biological), else 0
    tie_sum = np.zeros((D, n_layers))
    tie_count = np.zeros((D, n_layers))
    has_ties = np.zeros(D, bool)
    has_matrix = np.zeros(D, bool)
    km_how = []
    cache = _TIE_CACHE
    if len(cache) > _TIE_CACHE_MAX:
        cache.clear()
    for i, d in enumerate(designs):
        if d.ties is not None and d.ties.per_ring > 0 and d.ties.rings > 0:
            key = _tie_key(d)
            if key not in cache:
                z0 = d.end_cap_mm if d.model.mechanical_length == "cavity_span" else 0.0
                cache[key] = _tie_factor(d, float(L[i]), z0)
            tie_sum[i], tie_count[i] = cache[key]
            has_ties[i] = True
            how = (
                f"ties: 4 k_tie sum cos^2(2(theta-alpha)) sin^2(pi z/L) over the "
                f"{d.ties.per_ring * d.ties.rings} ties per gap built (k_tie = E pi d^2/(4H))"
            )
            if d.matrix_modulus_pa is not None:
                how += "; matrix_modulus_pa ignored (ties present)"
        elif d.matrix_modulus_pa is not None:
            has_matrix[i] = True
            how = "matrix: E_M A / H"
        else:
            how = "none: no ties and no matrix, K_M = 0 (static transmittance is 0)"
        km_how.append(how)
    # each tie spans its gap (Tie.length_mm = the gap): k_tie = E_r pi d^2 / (4 H)
    k_tie = np.where(has_ties[:, None], E * math.pi * v["tie_d"][:, None] ** 2 / (4.0 * H), 0.0)
    K_M = np.where(
        has_ties[:, None],
        # the ties give a modal stiffness on the layer's own area; with `area: common`
        # it is carried over as the same stiffness per area (K_M/A), like every element
        4.0 * k_tie * tie_sum * (A_fl / A_fl_own),
        np.where(has_matrix[:, None], v["E_M"][:, None] * A_fl / H, 0.0),
    )
    return tie_sum, tie_count, k_tie, K_M, km_how


def _core_elements(designs: Sequence[Design], v: dict[str, np.ndarray], L: np.ndarray, A_common: np.ndarray,
                   flags: np.ndarray, opts: np.ndarray, K_L: np.ndarray, A_lam: np.ndarray):
    """The core's elements (derived, or as the options give them), with K_L and K_pc from
    finite elements under ``model.elasticity: fe``: ``(K_L, K_pc, M_c, B_sc, K_sc, core_arrays)``."""
    common_area = flags[:, 2]
    b, a = v["core_b"], v["core_a"]
    Ec, nuc = v["E"], v["nu"]
    k_plane = tube_core_stiffness_pa_per_m(b, a, Ec, nuc)
    k_solid = solid_core_stiffness_pa_per_m(b, Ec, nuc)
    R_m = 0.5 * (a + b)
    k_axial = Ec * (b - a) / (R_m**2 * _f_factor(L, R_m) ** 2)
    k_c = k_plane + k_axial
    A_c_own = 2.0 * math.pi * b * L
    A_c = np.where(common_area, A_common, A_c_own)
    # the core's mass on the same area as its stiffness (per unit area: rho (b^2 - a^2) / (2 b))
    M_c_derived = v["rho"] * math.pi * (b**2 - a**2) * L * (A_c / A_c_own)
    K_pc_derived = k_c * A_c

    has_kpc, has_mc, has_bsc, has_ksc = flags[:, 8], flags[:, 9], flags[:, 10], flags[:, 11]
    kpc_o, mc_o, bsc_o, ksc_o, zeta_c = opts[:, 12], opts[:, 13], opts[:, 14], opts[:, 15], opts[:, 16]
    if any(d.model.elasticity == "fe" for d in designs):
        K_L, K_pc_derived = _fe_elasticity(designs, K_L, K_pc_derived, A_lam, A_c, L)
    K_pc = np.where(has_kpc, kpc_o, K_pc_derived)
    M_c = np.where(has_mc, mc_o, M_c_derived)
    B_sc = np.where(has_bsc, bsc_o, 2.0 * zeta_c * np.sqrt(K_pc * M_c))
    K_sc = np.where(has_ksc, ksc_o, math.inf)
    core_arrays = {
        "b_m": b,
        "a_m": a,
        "A_c_m2": A_c,
        "k_c_pa_per_m": k_c,
        "k_c_plane_strain_pa_per_m": k_plane,
        "k_c_axial_pa_per_m": k_axial,
        "k_c_solid_pa_per_m": k_solid,
        "solid_over_tube": k_solid / k_plane,
    }
    return K_L, K_pc, M_c, B_sc, K_sc, core_arrays


# ``model.elasticity: fe`` takes K_L and K_pc from finite elements. The solver lives in the
# room above (pcprint.continuum, an optional extra whose check itself reads this module), so
# this kernel does not import it: pcprint.continuum hands its solver down through
# :func:`use_fe_stiffness` when it is imported, and pcprint.api.load imports it for any design
# that asks for ``fe``. The solver maps (design, mechanical length, z0, z1), lengths in m, to
# the per-area stiffness (Pa/m) of each lamella and of the core (None for a solid core).
FeStiffness = Callable[[Design, float, float, float], "tuple[Sequence[float], float | None]"]
_fe_stiffness: FeStiffness | None = None


def use_fe_stiffness(solver: FeStiffness | None) -> FeStiffness | None:
    """Install the finite-element solver ``model.elasticity: fe`` uses (None removes it);
    returns the one it replaces."""
    global _fe_stiffness
    old, _fe_stiffness = _fe_stiffness, solver
    return old


def has_fe_stiffness() -> bool:
    """Whether a finite-element solver was handed down (:func:`use_fe_stiffness`)."""
    return _fe_stiffness is not None


def _fe_elasticity(designs, K_L, K_pc, A_lam, A_c, L):
    """``model.elasticity: fe``: K_L and K_pc from the finite-element solutions of the
    continuum check, handed down by :func:`use_fe_stiffness`: each thick lamella under the
    mode's pressure with its ends clamped to the caps, and the core as a 3D tube clamped to
    the caps (a solid core keeps its Michell value: the 3D reduction needs a bore). Per area,
    times each element's own area."""
    if _fe_stiffness is None:
        raise SpecError("needs the finite-element solver, which pcprint.continuum provides: import "
                        "pcprint.continuum first (pcprint.api.load does so for such a spec)",
                        path="model.elasticity", expected="lumped, or fe with pcprint.continuum imported")
    K_L, K_pc = K_L.copy(), K_pc.copy()
    for i, d in enumerate(designs):
        if d.model.elasticity != "fe":
            continue
        length = float(L[i])
        if d.model.mechanical_length == "cavity_span":
            z0, z1 = 0.0, length
        else:
            z0, z1 = d.end_cap_mm * 1e-3, (d.length_mm - d.end_cap_mm) * 1e-3
        lamellae, core = _fe_stiffness(d, length, z0, z1)
        for j, k in enumerate(lamellae):
            K_L[i, j] = k * A_lam[i, j]
        if core is not None:
            K_pc[i] = core * A_c[i]
    return K_L, K_pc


def network_elements(design: Design) -> Network:
    """Per-layer elements and core terms of one design (docs/model.md sections 3-5), SI."""
    return Network(network_elements_batch([design]))
