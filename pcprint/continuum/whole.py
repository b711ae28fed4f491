"""The whole part as a continuum: every lamella, the core with its bore and the end caps as
linear elastic solids, the fluid of every sealed gap as incompressible Stokes flow with
inertia, the ties smeared, solved on the r-z section by circumferential Fourier modes
(:mod:`pcprint.continuum.section`). Method, checks and findings: docs/model-notes.md,
"The whole part".

Two loads:

* ``oval`` (the default): the outer surface driven by u_r = cos 2theta psi(z), the lumped
  model's own idealization (docs/model.md section 1), with psi its axial shape:
  sin(pi z / L) over the mechanical length the spec's ``model.mechanical_length`` names
  (the part, or the cavity span with psi = 0 on the caps), so the two models compare term
  by term. The response X0 is the core surface's cos 2theta radial displacement over the
  cavity span, projected on psi (the least-squares amplitude of the lumped model's mode:
  ``measure="projection"``), or its mean over the span over psi's mean (``"mean"``).
* ``point``: the paper's vibration test, a small patch pressed at mid-length on one side,
  the other side held. Idealized as two equal and opposite patch pressures at theta = 0
  and pi (the held side's reaction; rigid-body motion, which the held side would remove,
  carries no strain): only the even modes n = 0, 2, 4, ... are loaded. Each patch is a
  raised cosine ``patch_mm`` wide round the circumference and along the axis. T is the core
  surface's radial displacement under the patch over the outer surface's there. Each term
  is t_n = a_n g_n, a_n the patch's Fourier coefficient (known in closed form: it
  oscillates, with zeros every pi R / (patch_mm / 2) in n, under an n^-3 envelope) and g_n
  the mode's response to a unit load (smooth in n, falling as a power of n). The sum runs
  to the N where a bound on what it leaves out (:func:`remainder_bound`: g_n's power-law
  envelope fitted over the last FIT_MODES modes, times |a_n|, summed to infinity) is below
  MODE_TOL of T at every frequency of the grid, on every mesh level, up to MAX_MODE; N,
  the bound at each frequency and the frequencies where it holds are reported.

The mesh is symmetric about mid-length (a half model, u_z = 0 on the mid-plane); at
refinement level l its size is h = max(t, 1 mm) 2^(1-l), t the thinnest wall, gap, cap or
core wall, and every wall, gap and cap is at least 2^(l-1) elements thick (one at levels 0
and 1; quadratic elements: one holds the parabolic Poiseuille profile across a gap
exactly). The default, refine 1, solves levels 0 and 1 (h = 2 and 1 mm for the paper's
parts); refine 2 adds h = 0.5 mm and so the observed order and an extrapolated corner.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, Callable, Sequence

import numpy as np

from pcprint import physics
from pcprint.continuum import section as sec
from pcprint.design import Design
from pcprint.errors import SpecError

__lazy_modules__ = ["scipy.optimize"]
import scipy.optimize as optimize

#: the -3 dB level, as the lumped model's corner (docs/model.md section 6)
LEVEL = 1.0 / math.sqrt(2.0)
#: the default curve: 16 points from 20 Hz to 20 kHz (about 5 a decade; the corner itself
#: is found by Brent's method between two of them)
DEFAULT_FREQS_HZ = np.geomspace(20.0, 20000.0, 16)
#: refuse a solve whose LU is expected above this (bytes)
MEMORY_BUDGET_BYTES = 2.0e9
#: the point load's patch: width round the circumference and along the axis (mm), assumed
PATCH_MM = 2.0
#: the point load's mode sum stops when the bound on its remainder is below this fraction of
#: T at every frequency (:func:`remainder_bound`)
MODE_TOL = 1e-3
#: the modes g_n's decay is fitted over: the last FIT_MODES even modes of the sum
FIT_MODES = 8
#: the remainder's sum runs term by term over this many even modes past N, the rest by an integral
TAIL_TERMS = 20000
#: the point load's largest mode, from cost: each mode is one LU per frequency and level
#: (about 25 ms at level 1 of the 3-layer part), so the 3-layer part's sum to its bound
#: stays within the 60 s goal; where the sum is not converged by it, the result says at
#: which frequencies (``modes_converged_at_hz`` lacks them) and with what bound there
MAX_MODE = 160
LOADS = ("oval", "point")


@dataclasses.dataclass(frozen=True)
class WholeResult:
    """The whole part's transmittance |T|(f) and -3 dB point under one load.

    ``corner_hz`` is the first rise of |T| through 1/sqrt(2) at the finest level, or None
    (then ``no_corner`` says why); ``convergence`` the corner at each level (coarse to
    fine) and ``level_transmittance`` |T| on the grid at each level; ``extrapolated_corner_hz``
    and ``observed_order`` from the last three levels (None with fewer); ``remark`` says when
    the rise is a resonance's flank. ``lumped_*``: the lumped model of the same design on
    the same frequencies. The point load's mode sum: ``modes`` (n = 0, 2, ..., N of the
    finest level; ``level_modes`` each level's N), ``mode_bounds`` at each frequency the
    bound on the relative error of T the sum leaves out (:meth:`PointProblem.remainder_bounds`,
    the finest level; inf where none could be made), ``mode_exponents`` the outer response's
    fitted decay exponent there, ``mode_tails`` the larger of the last two terms over the
    sum, ``mode_tail`` their largest, ``modes_converged_at_hz`` the frequencies where the
    bound is below ``mode_tolerance``, ``mode_cap`` the largest mode the sum may take."""

    load: str
    refine: int
    corner_hz: float | None
    freqs_hz: np.ndarray
    transmittance: np.ndarray
    phase_deg: np.ndarray
    lumped_corner_hz: float | None
    lumped_transmittance: np.ndarray
    convergence: tuple[tuple[int, float | None], ...]
    extrapolated_corner_hz: float | None
    observed_order: float | None
    no_corner: str | None
    remark: str | None
    modes: tuple[int, ...]
    mode_tail: float | None
    options: tuple[tuple[str, Any], ...]
    mesh: tuple[tuple[str, Any], ...]
    level_transmittance: tuple[tuple[float, ...], ...] = ()
    level_modes: tuple[int, ...] = ()
    mode_tails: tuple[float, ...] = ()
    modes_converged_at_hz: tuple[float, ...] = ()
    mode_bounds: tuple[float, ...] = ()
    mode_exponents: tuple[float, ...] = ()
    mode_tolerance: float | None = None
    mode_cap: int | None = None

    @property
    def mode_bound(self) -> float | None:
        """The largest bound on T's mode-sum remainder over the grid (inf: none could be
        made), or None (the oval load)."""
        return max(self.mode_bounds) if self.mode_bounds else None

    @property
    def modes_capped(self) -> bool:
        """Whether the cap stopped the sum before its bound was met at some frequency."""
        return bool(self.mode_bounds) and len(self.modes_converged_at_hz) < len(self.mode_bounds)

    @property
    def level_change(self) -> tuple[float, float] | None:
        """The last refinement's largest relative change of |T| on the grid and the
        frequency it is at, or None with one level."""
        if len(self.level_transmittance) < 2:
            return None
        a, b = np.asarray(self.level_transmittance[-2]), np.asarray(self.level_transmittance[-1])
        rel = np.abs(b / a - 1.0)
        i = int(np.argmax(rel))
        return float(rel[i]), float(self.freqs_hz[i])

    @property
    def difference_pct(self) -> float | None:
        """The lumped corner over the whole part's, minus one, in per cent."""
        if self.corner_hz is None or self.lumped_corner_hz is None:
            return None
        return 100.0 * (self.lumped_corner_hz / self.corner_hz - 1.0)

    def to_dict(self) -> dict[str, Any]:
        return {
            "load": self.load,
            "refine": self.refine,
            "corner_hz": self.corner_hz,
            "lumped_corner_hz": self.lumped_corner_hz,
            "lumped_over_whole_pct": self.difference_pct,
            "convergence": [self._level(k) for k in range(len(self.convergence))],
            "extrapolated_corner_hz": self.extrapolated_corner_hz,
            "observed_order": self.observed_order,
            "no_corner": self.no_corner,
            "remark": self.remark,
            "modes": list(self.modes),
            "mode_tail": self.mode_tail,
            "mode_tails": [float(x) for x in self.mode_tails],
            "modes_converged_at_hz": [float(x) for x in self.modes_converged_at_hz],
            "mode_remainder_bound": _finite(self.mode_bound),
            "mode_remainder_bounds": [_finite(x) for x in self.mode_bounds],
            "mode_decay_exponents": [_finite(x) for x in self.mode_exponents],
            "mode_tolerance": self.mode_tolerance,
            "mode_cap": self.mode_cap,
            "modes_capped": self.modes_capped,
            "options": dict(self.options),
            "mesh": dict(self.mesh),
            "curve": {
                "freq_hz": [float(x) for x in self.freqs_hz],
                "magnitude": [float(x) for x in self.transmittance],
                "phase_deg": [float(x) for x in self.phase_deg],
                "lumped_magnitude": [float(x) for x in self.lumped_transmittance],
            },
        }


    def _level(self, k: int) -> dict[str, Any]:
        lv, corner = self.convergence[k]
        out: dict[str, Any] = {"level": lv, "corner_hz": corner}
        if k < len(self.level_transmittance):
            out["magnitude"] = [float(x) for x in self.level_transmittance[k]]
        if k < len(self.level_modes):
            out["modes"] = int(self.level_modes[k])
        return out


def _finite(x: float | None) -> float | None:
    """A float for JSON: None where there is no finite value (no bound could be made)."""
    return None if x is None or not math.isfinite(x) else float(x)


# ---- the section of a design -------------------------------------------------------------

def thinnest_mm(design: Design) -> float:
    """The thinnest feature the mesh must resolve: walls, gaps, caps, the core's wall."""
    sizes = [design.end_cap_mm, design.core_radius_mm - design.bore_radius_mm]
    for layer in design.layers:
        sizes += [layer.gap_mm, layer.wall_mm]
    return min(s for s in sizes if s > 0)


def tie_modulus_pa(design: Design, layer) -> float:
    """The smeared ties' radial modulus E_t in one gap: the ties' share of the gap's mid
    surface over the cavity span times the resin's modulus, so E_t / H is the ties' total
    axial stiffness n k_tie (k_tie = E pi d^2 / 4H, docs/model.md section 5) per area. A
    design with a matrix instead (biological) has E_t = E_M, the lumped K_M = E_M A / H."""
    if design.ties is None:
        return float(design.matrix_modulus_pa or 0.0)
    n_ties = design.ties.per_ring * design.ties.rings
    area = n_ties * math.pi * design.ties.diameter_mm**2 / 4.0
    return design.lamella.modulus_pa * area / (2.0 * math.pi * layer.gap_mid_radius_mm * design.cavity_span_mm)


def design_section(design: Design, level: int, *, fluid: str = "stokes", ties: bool = True) -> sec.Section:
    """The half section z in [0, L/2] of ``design`` at refinement ``level``.

    ``fluid``: ``stokes`` (the resin), ``void`` (no fluid: the solids alone) or ``locked``
    (the gaps filled with the fluid at 1e6 times its viscosity)."""
    mm = 1e-3
    half = 0.5 * design.length_mm * mm
    cap = design.end_cap_mm * mm
    E, nu, rho = design.lamella.modulus_pa, design.lamella.poisson_ratio, design.lamella.density_kg_m3
    solid = dict(kind="solid", modulus_pa=E, poisson_ratio=nu, density_kg_m3=rho)
    regions = [sec.Region(design.bore_radius_mm * mm, design.core_radius_mm * mm, 0.0, half, **solid)]
    gaps = []
    for layer in design.layers:
        r0, r1, r2 = layer.gap_inner_radius_mm * mm, layer.gap_outer_radius_mm * mm, layer.wall_outer_radius_mm * mm
        regions.append(sec.Region(r0, r2, 0.0, half, **solid))
        mu = design.fluid.viscosity_pa_s * (1e6 if fluid == "locked" else 1.0)
        et = tie_modulus_pa(design, layer) if ties else 0.0
        gaps.append(sec.Region(r0, r1, cap, half, "void" if fluid == "void" else "fluid",
                               density_kg_m3=design.fluid.density_kg_m3, viscosity_pa_s=mu, tie_modulus_pa=et))
    h = max(thinnest_mm(design), 1.0) * mm * 2.0 ** (1 - level)
    return sec.Section(tuple(regions + gaps), h_m=h, min_parts=max(1, 2 ** (level - 1)))


def drive_shape(design: Design):
    """psi(z) (z in m): sin(pi z / L) on the lumped model's mechanical length."""
    L = design.length_mm * 1e-3
    if design.model.mechanical_length == "cavity_span":
        cap, span = design.end_cap_mm * 1e-3, design.cavity_span_mm * 1e-3
        return lambda z: np.where((z > cap) & (z < L - cap), np.sin(math.pi * np.clip(z - cap, 0, span) / span), 0.0)
    return lambda z: np.sin(math.pi * z / L)


def check_memory(section: sec.Section, budget_bytes: float, what: str = "--refine") -> None:
    """Refuse (exit 2, one line) a solve whose sparse LU is expected above the budget."""
    need = section.lu_bytes()
    if need > budget_bytes:
        cells, dofs = section.size()
        raise SpecError(f"the whole-part solve needs about {need / 1e9:.1f} GB ({dofs:,} unknowns, {cells:,} cells)",
                        file=what, expected=f"at most {budget_bytes / 1e9:.1f} GB: a lower --refine")


def check_study(designs: Sequence[Design], refine: int, budget_bytes: float = MEMORY_BUDGET_BYTES) -> None:
    """Refuse (exit 2) a study of :func:`solve_whole` in which some design's finest mesh is
    over the memory budget, before any solve (a mesh's size costs no solve)."""
    if isinstance(refine, bool) or int(refine) != refine or refine < 0:
        return  # (solve_whole names a bad --refine itself)
    for design in designs:
        check_memory(design_section(design, int(refine)), budget_bytes)


# ---- transmittance of one mesh -------------------------------------------------------------

class OvalProblem:
    """The oval load on one section: T(f) = X0 / XN, one solve per frequency."""

    def __init__(self, section: sec.Section, design: Design, measure: str = "projection", *,
                 should_stop: Callable[[], bool] | None = None):
        self.psi = drive_shape(design)
        self.mode = sec.assemble(section, 2, outer="displacement", shape=self.psi, should_stop=should_stop)
        self.solver = sec.ModeSolver(self.mode, should_stop=should_stop)
        cap, half = design.end_cap_mm * 1e-3, 0.5 * design.length_mm * 1e-3
        self.dofs, z = sec.line_dofs(self.mode, design.core_radius_mm * 1e-3, cap, half)
        w = self.psi(z)
        if measure == "projection":
            self.weights, self.norm = w, sec.simpson(w * w, z).real
        else:
            self.weights, self.norm = np.ones_like(z), sec.simpson(w, z).real
        self.z = z

    @property
    def info(self) -> dict[str, Any]:
        return self.solver.info

    @property
    def solves(self) -> int:
        return self.solver.solves

    def _value(self, u: np.ndarray) -> complex:
        return sec.simpson(u[self.dofs] * self.weights, self.z) / self.norm

    def __call__(self, f_hz: float) -> complex:
        return self._value(self.solver(2.0 * math.pi * f_hz))

    def curve(self, freqs_hz: Sequence[float]) -> np.ndarray:
        return np.array([self._value(u) for u in self.solver.many([2.0 * math.pi * f for f in freqs_hz])])


def patch_coefficients(half_width_rad: float, n_max: int) -> np.ndarray:
    """a_n of two raised-cosine patches at theta = 0 and pi (unit peak): p(theta) =
    sum a_n cos n theta, n = 0..n_max (odd terms vanish)."""
    th = np.linspace(-half_width_rad, half_width_rad, 2001)
    bell = 0.5 * (1.0 + np.cos(math.pi * th / half_width_rad))
    out = np.zeros(n_max + 1)
    for n in range(0, n_max + 1, 2):
        integral = np.trapezoid(bell * np.cos(n * th), th) if hasattr(np, "trapezoid") else np.trapz(bell * np.cos(n * th), th)
        out[n] = 2.0 * integral / (2.0 * math.pi if n == 0 else math.pi)
    return out


def patch_coefficient(half_width_rad: float, n) -> np.ndarray:
    """a_n of :func:`patch_coefficients` in closed form, for n >= 1: the raised cosine of
    half-width w has a_n = (2/pi) sin(n w) k^2 / (n (k^2 - n^2)), k = pi / w (w / pi at
    n = k). So a_n has zeros every k in n (n = 2k, 3k, ...) under the envelope
    (2/pi) k^2 / (n |n^2 - k^2|), which falls as n^-3."""
    w = float(half_width_rad)
    k = math.pi / w
    n = np.asarray(n, float)
    near = np.abs(n - k) < 1e-9 * k
    d = np.where(near, 1.0, k * k - n * n)
    return np.where(near, w / math.pi, (2.0 / math.pi) * np.sin(n * w) * k * k / (n * d))


def remainder_bound(n: Sequence[int], g: Sequence[complex], half_width_rad: float) -> tuple[float, float]:
    """(bound, q): a bound on |sum_{m > N} a_m g_m| over the even m past N = n[-1], from the
    responses ``g`` (a term over its a_m) at the modes ``n`` (the fit window), and the decay
    exponent q it assumes. |g_m| <= C m^-q: q the least-squares slope of log |g| on log n
    over the window (taken as 0 where it would grow: responses at the solver's round-off),
    C the smallest that holds at every mode of the window. Then sum |a_m| C m^-q, a_m in
    closed form (:func:`patch_coefficient`), over TAIL_TERMS modes (at least past 2k), and
    beyond them |a_m| <= (8 / 3 pi) k^2 m^-3 and its integral. It bounds the remainder as
    long as |g_m| stays under the envelope past the window; on the 1- and 3-layer parts
    (measured to n = 200) log |g| is concave in log n (q steepens, from about 1.0 at n = 40
    to 1.8 at n = 160: docs/model-notes.md, "The mode sum"), so the fitted line lies above
    the rest."""
    nw = np.asarray(n, float)
    gw = np.maximum(np.abs(np.asarray(g, complex)), 1e-300)
    q = max(0.0, -float(np.polyfit(np.log(nw), np.log(gw), 1)[0]))
    c = float(np.max(gw * nw**q))
    k = math.pi / half_width_rad
    m = nw[-1] + 2.0 * np.arange(1, max(TAIL_TERMS, int(k) + 1) + 1)
    near = float(np.sum(np.abs(patch_coefficient(half_width_rad, m)) * c * m**-q))
    big = m[-1] + 2.0
    far = 8.0 / (3.0 * math.pi) * k * k * c * (big ** -(3.0 + q) + big ** -(2.0 + q) / (2.0 * (2.0 + q)))
    return near + far, q


class PointProblem:
    """The point load on one section: the mode sum n = 0, 2, ..., N at each frequency; the
    modes share one assembly (:func:`pcprint.continuum.section.assemble_parts`), each mode's
    matrices are split once (:class:`pcprint.continuum.section.ModeSolver`)."""

    def __init__(self, section: sec.Section, design: Design, patch_mm: float = PATCH_MM, *,
                 should_stop: Callable[[], bool] | None = None):
        mm = 1e-3
        self.section = section
        self.should_stop = should_stop
        self.half = 0.5 * design.length_mm * mm
        self.r_out = design.outer_radius_mm * mm
        self.r_core = design.core_radius_mm * mm
        c = 0.5 * patch_mm * mm  # half-length along the axis
        self.shape = lambda z: np.where(np.abs(z - self.half) < c, 0.5 * (1 + np.cos(math.pi * (z - self.half) / c)), 0.0)
        self.half_width_rad = 0.5 * patch_mm / design.outer_radius_mm
        self.coef = patch_coefficients(self.half_width_rad, MAX_MODE)
        self.parts: sec.Parts | None = None
        self.modes: dict[int, sec.Mode] = {}
        self.solvers: dict[int, sec.ModeSolver] = {}
        self.n_max: int | None = None
        self.tail: float | None = None
        self.tails = self.bounds = self.exponents = np.zeros(0)
        self.info: dict[str, Any] = {}
        self._band_freqs: tuple[float, ...] = ()
        self._band_terms: dict[int, tuple[np.ndarray, np.ndarray]] = {}

    def _mode(self, n: int) -> sec.Mode:
        if n not in self.modes:
            _ask(self.should_stop)
            self.parts = self.parts or sec.assemble_parts(self.section, self.should_stop)
            m = sec.assemble(self.section, n, outer="traction", shape=self.shape, parts=self.parts)
            m.out_dof = sec.point_dof(m, self.r_out, self.half)
            m.core_dof = sec.point_dof(m, self.r_core, self.half)
            self.modes[n] = m
            self.solvers[n] = sec.ModeSolver(m, should_stop=self.should_stop)
        return self.modes[n]

    @property
    def solves(self) -> int:
        return sum(s.solves for s in self.solvers.values())

    def _pair(self, n: int, u: np.ndarray) -> tuple[complex, complex]:
        m = self.modes[n]
        self.info = self.solvers[n].info or self.info
        return self.coef[n] * u[m.core_dof], self.coef[n] * u[m.out_dof]

    def terms(self, f_hz: float, n: int) -> tuple[complex, complex]:
        self._mode(n)
        return self._pair(n, self.solvers[n](2.0 * math.pi * f_hz))

    def choose_modes(self, f_hz: float) -> int:
        """The N the mode-sum rule (:meth:`converge`) gives at the one frequency ``f_hz``."""
        self.converge([f_hz], 2 * FIT_MODES)
        return int(self.n_max)

    def __call__(self, f_hz: float) -> complex:
        core = out = 0.0
        for n in range(0, (self.n_max or MAX_MODE) + 1, 2):
            c, o = self.terms(f_hz, n)
            core, out = core + c, out + o
        return core / out

    def _band(self, freqs_hz: Sequence[float], n_to: int) -> tuple[np.ndarray, np.ndarray]:
        """The sums of the core's and the outer surface's terms at every one of
        ``freqs_hz`` over n = 0, 2, ..., ``n_to``: mode by mode, each over the whole band,
        every mode's terms kept (so raising N solves only the new modes)."""
        band = tuple(float(f) for f in freqs_hz)
        if band != self._band_freqs:
            self._band_freqs, self._band_terms = band, {}
        for n in range(0, n_to + 1, 2):
            if n not in self._band_terms:
                self._mode(n)
                pairs = [self._pair(n, u) for u in self.solvers[n].many([2.0 * math.pi * f for f in band])]
                self._band_terms[n] = (np.array([c for c, _ in pairs]), np.array([o for _, o in pairs]))
        core = sum(self._band_terms[n][0] for n in range(0, n_to + 1, 2))
        out = sum(self._band_terms[n][1] for n in range(0, n_to + 1, 2))
        return core, out

    def band_tails(self, freqs_hz: Sequence[float], n_to: int) -> np.ndarray:
        """At every frequency, the larger of the last two terms (n_to - 2 and n_to) over
        the sum, of the core's or the outer surface's displacement."""
        core, out = self._band(freqs_hz, n_to)
        last = [self._band_terms[n] for n in (n_to - 2, n_to) if n > 0]
        return np.max([np.maximum(np.abs(o) / np.abs(out), np.abs(c) / np.maximum(np.abs(core), 1e-300))
                       for c, o in last], axis=0)

    def remainder_bounds(self, freqs_hz: Sequence[float], n_to: int) -> tuple[np.ndarray, np.ndarray]:
        """At every one of ``freqs_hz``, a bound on the relative error of T that the sum to
        ``n_to`` leaves out, (r_c + r_o) / (1 - r_o), r_c and r_o the bounds
        (:func:`remainder_bound`, fitted over the last FIT_MODES modes) on the core's and the
        outer surface's remainders over their sums (inf while the window is not full or
        where r_o >= 1); and the outer response's fitted decay exponent q (|g_n| ~ n^-q)."""
        core, out = self._band(freqs_hz, n_to)
        window = [n for n in range(max(2, n_to - 2 * (FIT_MODES - 1)), n_to + 1, 2) if self.coef[n] != 0.0]
        size = len(self._band_freqs)
        if len(window) < FIT_MODES:
            return np.full(size, math.inf), np.full(size, math.nan)
        bounds, exponents = np.empty(size), np.empty(size)
        for j in range(size):
            rc, _ = remainder_bound(window, [self._band_terms[n][0][j] / self.coef[n] for n in window],
                                    self.half_width_rad)
            ro, q = remainder_bound(window, [self._band_terms[n][1][j] / self.coef[n] for n in window],
                                    self.half_width_rad)
            rc, ro = rc / max(abs(core[j]), 1e-300), ro / abs(out[j])
            bounds[j], exponents[j] = ((rc + ro) / (1.0 - ro) if ro < 1.0 else math.inf), q
        return bounds, exponents

    def converge(self, freqs_hz: Sequence[float], n_start: int) -> np.ndarray:
        """Raise N from ``n_start`` (even; at least the fit window, 2 FIT_MODES) until the
        bound on T's remainder (:meth:`remainder_bounds`) is below MODE_TOL at every one of
        ``freqs_hz``, or to MAX_MODE; sets ``n_max``, ``bounds`` and ``exponents`` (at each
        frequency), ``tails`` (the larger of the last two terms over the sum, at each
        frequency) and ``tail`` (their largest), and returns the bounds."""
        n = min(max(2 * FIT_MODES, int(n_start)), MAX_MODE)
        bounds, exponents = self.remainder_bounds(freqs_hz, n)
        while n < MAX_MODE and bounds.max() >= MODE_TOL:
            n += 2
            bounds, exponents = self.remainder_bounds(freqs_hz, n)
        self.n_max, self.bounds, self.exponents = n, bounds, exponents
        self.tails = self.band_tails(freqs_hz, n)
        self.tail = float(self.tails.max())
        return bounds

    def curve(self, freqs_hz: Sequence[float]) -> np.ndarray:
        """T at every one of ``freqs_hz``: mode by mode, each over the whole band."""
        core, out = self._band(freqs_hz, self.n_max or MAX_MODE)
        return core / out


def first_rise(problem, freqs_hz: np.ndarray, values: np.ndarray) -> tuple[float | None, str | None]:
    """The first frequency where |T| rises through 1/sqrt(2) (bracketed on the grid, then
    Brent's method on log f to 1e-3, 0.1 %), or None and why."""
    mag = np.abs(values)
    if mag[0] >= LEVEL:
        return None, f"|T| is already {mag[0]:.3f} >= 1/sqrt(2) at {freqs_hz[0]:.0f} Hz: no rise through -3 dB"
    up = np.nonzero((mag[:-1] < LEVEL) & (mag[1:] >= LEVEL))[0]
    if up.size == 0:
        return None, (f"|T| stays below 1/sqrt(2) from {freqs_hz[0]:.0f} to {freqs_hz[-1]:.0f} Hz "
                      f"(at most {mag.max():.3f}, at {freqs_hz[int(np.argmax(mag))]:.0f} Hz)")
    i = int(up[0])
    g = lambda lf: abs(problem(math.exp(lf))) - LEVEL  # noqa: E731
    lf = optimize.brentq(g, math.log(freqs_hz[i]), math.log(freqs_hz[i + 1]), xtol=1e-3)
    return math.exp(lf), None


def rise_remark(freqs_hz: np.ndarray, mag: np.ndarray, corner_hz: float | None) -> str | None:
    """Whether the rise through 1/sqrt(2) is a resonance's flank rather than a high-pass
    rise to a plateau near 1: |T| passes 1.2 within the next two grid points above the
    corner, after staying below 1/sqrt(2) (its plateau under the corner is then named)."""
    if corner_hz is None:
        return None
    below = mag[freqs_hz < corner_hz]
    after = mag[freqs_hz > corner_hz][:2]
    if after.size and after.max() > 1.2:
        plateau = below.max() if below.size else float("nan")
        return (f"the rise through -3 dB at {corner_hz:.0f} Hz is a resonance's flank (|T| {after.max():.2f} "
                f"just above it); below it |T| stays at most {plateau:.3f}: no high-pass corner as the lumped "
                "model means it")
    return None


def _observed(levels: Sequence[float | None]) -> tuple[float | None, float | None]:
    """Richardson from the last three corners: (extrapolated, observed order)."""
    c = [x for x in levels[-3:] if x is not None]
    if len(levels) < 3 or len(c) < 3:
        return None, None
    d1, d2 = c[1] - c[0], c[2] - c[1]
    if d1 == 0 or d2 == 0 or d1 * d2 < 0 or abs(d2) >= abs(d1):
        return None, None
    p = math.log2(abs(d1 / d2))
    return c[2] + d2 / (2.0**p - 1.0), p


def _ask(should_stop: Callable[[], bool] | None) -> None:
    if should_stop is not None and should_stop():
        raise sec.Stopped()


def solve_whole(design: Design, *, load: str = "oval", refine: int = 1, freqs_hz=None,
                measure: str = "projection", patch_mm: float = PATCH_MM, fluid: str = "stokes", ties: bool = True,
                memory_budget_bytes: float = MEMORY_BUDGET_BYTES,
                should_stop: Callable[[], bool] | None = None) -> WholeResult:
    """Solve ``design`` as a continuum under ``load`` (``oval`` | ``point``) on meshes of
    levels 0..``refine``; the curve is the finest level's on ``freqs_hz`` (default
    :data:`DEFAULT_FREQS_HZ`). ``fluid``: ``stokes`` | ``void`` | ``locked``, ``ties``:
    smeared ties on or off (the limits of docs/model-notes.md). Raises SpecError (exit 2)
    for an unknown load or a solve above ``memory_budget_bytes``. ``should_stop`` (a solve
    in this process) is asked before each mesh is made, before every chunk of its assembly
    (one form on one region's elements) and before every frequency's LU; once it answers
    true the solve raises :class:`pcprint.continuum.study.Stopped`, within one LU or one
    chunk of an assembly."""
    if load not in LOADS:
        raise SpecError(f"unknown load {load!r}", file="--load", expected="oval or point")
    if int(refine) != refine or refine < 0:
        raise SpecError(f"refine must be a whole number >= 0, not {refine!r}", file="--refine")
    freqs = np.asarray(DEFAULT_FREQS_HZ if freqs_hz is None else freqs_hz, float)
    if freqs.ndim != 1 or freqs.size < 2 or np.any(freqs <= 0) or np.any(np.diff(freqs) <= 0):
        raise SpecError("the frequencies must be at least two, positive and increasing", file="freqs_hz")
    sections = []
    for lv in range(refine + 1):
        _ask(should_stop)
        sections.append(design_section(design, lv, fluid=fluid, ties=ties))
    check_memory(sections[-1], memory_budget_bytes)
    lumped = physics.respond(design, freqs)
    with sec.one_blas_thread():
        return _solve_levels(design, sections, lumped, freqs, load=load, refine=refine, measure=measure,
                             patch_mm=patch_mm, fluid=fluid, ties=ties, should_stop=should_stop)


def _solve_levels(design: Design, sections: Sequence[sec.Section], lumped, freqs: np.ndarray, *, load: str,
                  refine: int, measure: str, patch_mm: float, fluid: str, ties: bool,
                  should_stop: Callable[[], bool] | None = None) -> WholeResult:
    """The solves of :func:`solve_whole`, level by level, and their result."""
    corners: list[float | None] = []
    why = None
    values = np.zeros(freqs.size, complex)
    modes: tuple[int, ...] = (2,)
    tail = None
    tails = bounds = exponents = np.zeros(0)
    problem: Any = None
    solves = 0
    n_start = 0
    levels: list[tuple[float, ...]] = []
    level_modes: list[int] = []
    for lv, section in enumerate(sections):
        _ask(should_stop)
        problem = (OvalProblem(section, design, measure, should_stop=should_stop) if load == "oval"
                   else PointProblem(section, design, patch_mm, should_stop=should_stop))
        if load == "point":  # N: the bound met at every frequency, on every level (never lowered)
            bounds = problem.converge(freqs, n_start)
            tails, exponents = problem.tails, problem.exponents
            n_start = problem.n_max
            modes, tail = tuple(range(0, problem.n_max + 1, 2)), problem.tail
            level_modes.append(problem.n_max)
        values = problem.curve(freqs)
        levels.append(tuple(float(x) for x in np.abs(values)))
        corner, why = first_rise(problem, freqs, values)
        corners.append(corner)
        solves += problem.solves
    extrapolated, order = _observed(corners)
    remark = rise_remark(freqs, np.abs(values), corners[-1])
    cells, dofs = sections[-1].size()
    mesh = (("h_mm", sections[-1].h_m * 1e3), ("cells", cells), ("dofs", dofs),
            ("lu_entries", problem.info.get("lu_entries")), ("lu_bytes_estimate", sections[-1].lu_bytes()),
            ("solves", solves))
    options = (("drive", "u_r = cos 2theta psi(z) on the outer surface, psi = sin(pi z/L) on the model's "
                         f"mechanical length ({design.model.mechanical_length})" if load == "oval"
                else f"two opposite raised-cosine patches {patch_mm:g} mm wide at mid-length, even modes"),
               ("measure", measure if load == "oval" else "core surface u_r under the patch / outer u_r there"),
               *((("mode_sum", f"n = 0, 2, ..., N: N raised until a bound on T's remainder (the responses' "
                                   f"decay fitted over the last {FIT_MODES} modes, times the patch's coefficients) is "
                                   f"below {MODE_TOL:g} at every frequency (at most n = {MAX_MODE})"),)
                 if load == "point" else ()),
               ("fluid", fluid), ("ties", "smeared radial springs" if ties else "none"),
               ("ends", "sealed by the caps, as printed; the part's ends traction-free"),
               ("solver", "matrices assembled once per mesh; one sparse LU per mode and frequency"))
    return WholeResult(
        load=load, refine=int(refine), corner_hz=corners[-1], freqs_hz=freqs, transmittance=np.abs(values),
        phase_deg=np.degrees(np.angle(values)), lumped_corner_hz=lumped.corner_hz,
        lumped_transmittance=np.abs(np.asarray(lumped.transmittance)), convergence=tuple(enumerate(corners)),
        extrapolated_corner_hz=extrapolated, observed_order=order, no_corner=why, remark=remark, modes=modes,
        mode_tail=tail, options=options, mesh=mesh, level_transmittance=tuple(levels),
        level_modes=tuple(level_modes), mode_tails=tuple(float(x) for x in tails),
        modes_converged_at_hz=tuple(float(f) for f, b in zip(freqs, bounds) if b < MODE_TOL),
        mode_bounds=tuple(float(x) for x in bounds), mode_exponents=tuple(float(x) for x in exponents),
        mode_tolerance=MODE_TOL if load == "point" else None, mode_cap=MAX_MODE if load == "point" else None)
