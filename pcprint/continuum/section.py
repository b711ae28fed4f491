"""The r-z section of an axisymmetric body by one circumferential Fourier mode: the solver
under :mod:`pcprint.continuum.whole` (docs/model-notes.md, "The whole part").

Small-amplitude, time-harmonic motion e^{i omega t} of a body of revolution made of
rectangles in (r, z): linear elastic solids, incompressible viscous fluid (Stokes with
inertia), or void. For mode n the fields are

    u_r = U(r, z) cos n theta,  u_theta = V(r, z) sin n theta,  u_z = W(r, z) cos n theta

(the exact reduction of 3D small-strain kinematics; the theta integral of every energy
term is the same factor, pi for n >= 1, 2 pi for n = 0, and cancels). One displacement
field U, V, W (quadratic P2 triangles) runs through solid and fluid: the fluid's velocity
is i omega u, so no-slip at every wall is continuity of u, and the fluid is a solid of
complex shear modulus i omega mu with an incompressibility constraint carried by a
pressure on the fluid elements only (linear P1: Taylor-Hood P2/P1, inf-sup stable; the
pressure is discontinuous across every wall, as it must be). The solid's pressure is not
a separate field: its Poisson ratio (0.45 for the printed resin) is far enough from 1/2
for P2 displacement not to lock.

Ties across a gap are smeared: each fluid region may carry a radial fibre stiffness
``tie_modulus_pa`` (an extra stress E_t eps_rr in r), so a gap of thickness H resists the
difference of its walls' radial displacements by E_t / H per area: the spring per area
K_M / A of the lumped model (docs/model.md section 5) when E_t = H K_M / A. The ties'
blocking of the flow is left out (the continuum check measures it: a few per cent of B).

The mesh is a tensor grid of the rectangles' edges (every interface is a mesh line),
split into right triangles; each cell takes the material of the last region containing
its centre.
"""

from __future__ import annotations

import contextlib
import dataclasses
import logging
import math
import warnings
from typing import Callable, Iterator, Sequence

import numpy as np

from pcprint.continuum.study import Stopped
from pcprint.errors import require

__lazy_modules__ = ["scipy.sparse", "scipy.sparse.linalg"]
import scipy.sparse as sparse
import scipy.sparse.linalg as sparse_linalg

#: bytes of one complex LU entry (value 16, index 8, with SuperLU's working overhead)
BYTES_PER_LU_ENTRY = 32
#: Gauss order of every integral (P2 x P2 x r is degree 5)
INTORDER = 5


def _skfem():
    skfem = require("skfem", "scikit-fem", "fe", "the whole-part continuum solve", file="pcprint validate --whole")
    logging.getLogger("skfem").setLevel(logging.ERROR)
    warnings.filterwarnings("ignore", message="Writing 'u.value' is unnecessary", category=DeprecationWarning)
    return skfem


@contextlib.contextmanager
def one_blas_thread() -> Iterator[None]:
    """The BLAS held to one thread while SuperLU factorises: its supernodes here are small
    (a 2D mesh of a few thousand unknowns), and a threaded OpenBLAS spends more in waking and
    waiting than it computes (the 3-layer part's LU at h = 1 mm: 155 ms of CPU with two
    OpenBLAS threads, 16 ms with one, on the shared 2-core machine). The limit is lifted on
    leaving (threadpoolctl, with the ``fe`` extra)."""
    tpc = require("threadpoolctl", "threadpoolctl", "fe", "the whole-part continuum solve",
                  file="pcprint validate --whole")
    with tpc.threadpool_limits(limits=1, user_api="blas"):
        yield


@dataclasses.dataclass(frozen=True)
class Region:
    """A rectangle r0..r1 x z0..z1 (m) of one material. ``kind``: solid | fluid | void."""

    r0: float
    r1: float
    z0: float
    z1: float
    kind: str
    modulus_pa: float = 0.0
    poisson_ratio: float = 0.0
    density_kg_m3: float = 0.0
    viscosity_pa_s: float = 0.0
    tie_modulus_pa: float = 0.0  # fluid only: smeared radial ties


@dataclasses.dataclass(frozen=True)
class Section:
    """The body: regions (later ones win), and the mesh size ``h_m`` (every rectangle edge
    is split into ceil(length / h) equal parts, at least ``min_parts``)."""

    regions: tuple[Region, ...]
    h_m: float
    min_parts: int = 1

    @property
    def r_range(self) -> tuple[float, float]:
        return min(g.r0 for g in self.regions), max(g.r1 for g in self.regions)

    @property
    def z_range(self) -> tuple[float, float]:
        return min(g.z0 for g in self.regions), max(g.z1 for g in self.regions)

    def grid(self, axis: str) -> np.ndarray:
        """The node coordinates along r or z: each interval between region edges split evenly."""
        edges = sorted({round(v, 15) for g in self.regions for v in ((g.r0, g.r1) if axis == "r" else (g.z0, g.z1))})
        pts = [edges[0]]
        for a, b in zip(edges[:-1], edges[1:]):
            k = max(self.min_parts, int(math.ceil((b - a) / self.h_m - 1e-9)))
            pts += list(np.linspace(a, b, k + 1)[1:])
        return np.array(pts)

    def size(self) -> tuple[int, int]:
        """(cells, P2 displacement dofs) of the mesh, without building it."""
        nr, nz = len(self.grid("r")) - 1, len(self.grid("z")) - 1
        return 2 * nr * nz, 3 * (2 * nr + 1) * (2 * nz + 1)

    def lu_bytes(self) -> float:
        """The memory the sparse LU of one solve is expected to take (bytes): 4 N^1.5 entries
        for N dofs (the fill of a minimum-degree order on a 2D grid grows as N^1.5; SuperLU's
        factors of the 3-layer part measured 3.1 N^1.5 at 1.6k and 5.7k dofs), times
        :data:`BYTES_PER_LU_ENTRY`."""
        _, n = self.size()
        return 4.0 * n**1.5 * BYTES_PER_LU_ENTRY


@dataclasses.dataclass
class Mode:
    """The assembled matrices of one Fourier mode: everything but the frequency.

    A(omega) = K + i omega C - omega^2 M on the displacement, with the pressure block."""

    n: int
    section: Section
    mesh: object
    basis: object
    K: object
    C: object
    M: object
    D: object  # minus the divergence (pressure rows x displacement columns)
    Wp: np.ndarray  # the lumped P1 mass of each pressure dof
    scale: float  # the solids' largest modulus (Pa)
    n_p: int
    p_keep: np.ndarray
    fixed: np.ndarray  # displacement dofs held (value in u_fixed)
    u_fixed_shape: np.ndarray  # prescribed values at ``fixed`` for a unit drive
    f_shape: np.ndarray  # load vector for a unit traction drive

    @property
    def n_dofs(self) -> int:
        return int(self.basis.N + self.n_p)


def _strain_parts(u, r):
    """The strains of mode n are eps0 + n eps1: (eps0, eps1), each (rr, tt, zz, rz, rt, tz)."""
    U, V, W = u.value
    g = u.grad  # (3, 2, ...): d/dr, d/dz
    zero = 0.0 * U
    return ((g[0, 0], U / r, g[2, 1], g[0, 1] + g[2, 0], g[1, 0] - V / r, g[1, 1]),
            (zero, V / r, zero, zero, -U / r, -W / r))


def _div(u, r, n):
    U, V, W = u.value
    return u.grad[0, 0] + (U + n * V) / r + u.grad[2, 1]


@dataclasses.dataclass
class Parts:
    """What every mode of a section shares: the mesh, the bases and the matrices as
    polynomials in the mode number n. The strains are linear in n (eps0 + n eps1), so the
    stiffness is K0 + n K1 + n^2 K2, the damping likewise, the divergence D0 + n D1, the
    mass and the ties' fibre stiffness independent of n: assembled once, any mode is a sum."""

    mesh: object
    element: object
    basis: object
    K: tuple  # (K0, K1, K2)
    C: tuple  # (C0, C1, C2)
    M: object
    D: tuple  # (D0, D1), pressure rows (the kept ones) x displacement columns
    Wp: np.ndarray
    p_keep: np.ndarray
    scale: float

    def at(self, n: int):
        """(K, C, M, D) of mode ``n``."""
        K0, K1, K2 = self.K
        C0, C1, C2 = self.C
        return ((K0 + n * K1 + (n * n) * K2).tocsr(), (C0 + n * C1 + (n * n) * C2).tocsr(), self.M,
                (self.D[0] + n * self.D[1]).tocsr())


def _asm(should_stop: Callable[[], bool] | None, form, *bases):
    """One chunk of a section's assembly: one form on one region's elements (tens of ms on
    the presets' meshes), after asking ``should_stop``: once it answers true the assembly
    raises :class:`pcprint.continuum.study.Stopped`, so a stop waits at most one chunk. The
    chunks are the assembly's own sums, in its own order: the matrices are the same bytes
    with or without the question."""
    if should_stop is not None and should_stop():
        raise Stopped()
    return _skfem().asm(form, *bases)


def assemble_parts(section: Section, should_stop: Callable[[], bool] | None = None) -> Parts:
    """The mode-independent assembly of ``section`` (:class:`Parts`); ``should_stop`` is
    asked before every chunk of it (:func:`_asm`)."""
    skfem = _skfem()
    mesh, kind = _region_mesh(section)
    e = skfem.ElementVector(skfem.ElementTriP2(), 3)
    if should_stop is not None and should_stop():
        raise Stopped()
    basis = skfem.Basis(mesh, e, intorder=INTORDER)
    groups: dict[int, np.ndarray] = {}
    for i in np.unique(kind):
        groups[int(i)] = np.nonzero(kind == i)[0]
    fluid_elems = [groups[i] for i in groups if section.regions[i].kind == "fluid"]
    scale = max([g.modulus_pa for g in section.regions if g.kind == "solid"] + [1.0])
    K, C, M = _region_matrices(section, mesh, e, basis.N, groups, should_stop)
    D, p_keep, Wp = _fluid_pressure(mesh, e, basis.N, fluid_elems, should_stop)
    return Parts(mesh=mesh, element=e, basis=basis, K=K, C=C, M=M.tocsr(), D=D, Wp=Wp, p_keep=p_keep, scale=scale)


def assemble(section: Section, n: int, *, outer: str = "displacement", shape: Callable | None = None,
             held: Sequence[tuple[str, Sequence[int]]] = (), parts: Parts | None = None,
             should_stop: Callable[[], bool] | None = None) -> Mode:
    """Assemble mode ``n`` of ``section``.

    ``outer``: ``displacement`` (U on the outer surface r = r_max prescribed as ``shape(z)``,
    V and W free) or ``traction`` (an inward pressure ``shape(z)`` on it). ``held``: extra
    boundaries (``inner``, ``outer``, ``bottom``, ``top``) and the components held at zero
    there (0 = U, 1 = V, 2 = W). The top z = z_max is a symmetry plane (W = 0) always;
    an axis r = 0 gets the regularity conditions of the mode. ``parts``: the section's
    :func:`assemble_parts`, to share between modes (made here if not given, asking
    ``should_stop`` before each chunk)."""
    parts = parts or assemble_parts(section, should_stop)
    K, C, M, D = parts.at(n)
    fixed, u_fixed, f = _boundary_conditions(section, n, parts.mesh, parts.element, parts.basis, outer=outer,
                                             shape=shape, held=held)
    return Mode(n=n, section=section, mesh=parts.mesh, basis=parts.basis, K=K, C=C, M=M, D=D, Wp=parts.Wp,
                scale=parts.scale, n_p=int(D.shape[0]), p_keep=parts.p_keep, fixed=fixed,
                u_fixed_shape=u_fixed[fixed], f_shape=f)


def _region_mesh(section: Section):
    """The tensor mesh of the section's grid with the void (and unclaimed) elements taken
    out, and each element's region index."""
    skfem = _skfem()
    r = section.grid("r")
    z = section.grid("z")
    mesh = skfem.MeshTri.init_tensor(r, z)
    mid = mesh.p[:, mesh.t].mean(axis=1)
    kind = np.full(mid.shape[1], -1)
    for i, g in enumerate(section.regions):
        inside = (mid[0] > g.r0) & (mid[0] < g.r1) & (mid[1] > g.z0) & (mid[1] < g.z1)
        kind[inside] = i
    void = np.array([k < 0 or section.regions[k].kind == "void" for k in kind])
    if void.any():
        keep_old = np.nonzero(~void)[0]
        mesh = mesh.remove_elements(np.nonzero(void)[0])
        kind = kind[keep_old]
    return mesh, kind


def _region_matrices(section: Section, mesh, e, N: int, groups: dict[int, np.ndarray],
                     should_stop: Callable[[], bool] | None = None):
    """Stiffness K (the solids' elasticity, the ties' fibre stiffness in the fluid), damping
    C (the fluid's viscosity), each as the coefficients (of n^0, n^1, n^2) of its polynomial
    in the mode number, and mass M, each region's assembled on its own elements, each form
    a chunk (:func:`_asm`)."""
    skfem = _skfem()
    K = [sparse.csr_matrix((N, N)) for _ in range(3)]
    C = [sparse.csr_matrix((N, N)) for _ in range(3)]
    M = sparse.csr_matrix((N, N))

    def elastic(lam, mu_s, i, j):
        """The elastic energy's term of eps_i(u) against eps_j(v)."""
        @skfem.BilinearForm
        def a(u, v, w):
            rr = w.x[0]
            su, sv = _strain_parts(u, rr)[i], _strain_parts(v, rr)[j]
            tr_u, tr_v = su[0] + su[1] + su[2], sv[0] + sv[1] + sv[2]
            normal = su[0] * sv[0] + su[1] * sv[1] + su[2] * sv[2]
            shear = su[3] * sv[3] + su[4] * sv[4] + su[5] * sv[5]
            return (lam * tr_u * tr_v + 2 * mu_s * normal + mu_s * shear) * rr
        return a

    def polynomial(lam, mu_s, sub):
        a00 = _asm(should_stop, elastic(lam, mu_s, 0, 0), sub)
        a01 = _asm(should_stop, elastic(lam, mu_s, 0, 1), sub)
        a11 = _asm(should_stop, elastic(lam, mu_s, 1, 1), sub)
        return a00, a01 + a01.T, a11

    @skfem.BilinearForm
    def fibre(u, v, w):
        return u.grad[0, 0] * v.grad[0, 0] * w.x[0]

    @skfem.BilinearForm
    def mass(u, v, w):
        return (u.value[0] * v.value[0] + u.value[1] * v.value[1] + u.value[2] * v.value[2]) * w.x[0]

    for i, elems in groups.items():
        g = section.regions[i]
        sub = skfem.Basis(mesh, e, elements=elems, intorder=INTORDER)
        if g.kind == "solid":
            lam = g.modulus_pa * g.poisson_ratio / ((1 + g.poisson_ratio) * (1 - 2 * g.poisson_ratio))
            for k, a in enumerate(polynomial(lam, g.modulus_pa / (2 * (1 + g.poisson_ratio)), sub)):
                K[k] = K[k] + a
        else:
            for k, a in enumerate(polynomial(0.0, 1.0, sub)):  # 2 eps:eps, deviatoric once div u = 0
                C[k] = C[k] + g.viscosity_pa_s * a
            if g.tie_modulus_pa:
                K[0] = K[0] + g.tie_modulus_pa * _asm(should_stop, fibre, sub)
        M = M + g.density_kg_m3 * _asm(should_stop, mass, sub)
    return tuple(k.tocsr() for k in K), tuple(c.tocsr() for c in C), M


def _fluid_pressure(mesh, e, N: int, fluid_elems: list[np.ndarray], should_stop: Callable[[], bool] | None = None):
    """The divergence constraint (pressure dofs x displacement dofs) as (D0, D1) of
    D0 + n D1, the kept pressure nodes and their lumped mass Wp: pressure on the fluid
    elements only (P1), with its lumped (row-sum) mass for the augmented-Lagrangian solve."""
    if not fluid_elems:
        empty = sparse.csr_matrix((0, N))
        return (empty, empty), np.zeros(0, int), np.zeros(0)
    skfem = _skfem()
    f_el = np.concatenate(fluid_elems)
    pe = skfem.ElementTriP1()
    pb = skfem.Basis(mesh, pe, elements=f_el, intorder=INTORDER)
    ub = skfem.Basis(mesh, e, elements=f_el, intorder=INTORDER)

    @skfem.BilinearForm
    def bdiv0(u, q, w):
        return -_div(u, w.x[0], 0) * q * w.x[0]

    @skfem.BilinearForm
    def bdiv1(u, q, w):
        return -u.value[1] * q

    @skfem.BilinearForm
    def pmass(p, q, w):
        return p * q * w.x[0]

    # each gap's own pressure: the P1 nodes of every fluid region (walls between gaps keep them apart)
    p_keep = np.unique(mesh.t[:, f_el])
    D0 = _asm(should_stop, bdiv0, ub, pb).tocsr()[p_keep]  # (p dofs, u dofs)
    D1 = _asm(should_stop, bdiv1, ub, pb).tocsr()[p_keep]
    Wp = np.asarray(_asm(should_stop, pmass, pb).sum(axis=1)).ravel()[p_keep]
    return (D0, D1), p_keep, Wp


def _boundary_conditions(section: Section, n: int, mesh, e, basis, *, outer: str, shape: Callable | None,
                         held: Sequence[tuple[str, Sequence[int]]]):
    """The held dofs (sorted), the prescribed displacement per dof for a unit amplitude,
    and the load vector for a unit amplitude: the symmetry plane on top, the ``held``
    sides, the axis's regularity, torsion out for n = 0, and the outer surface driven."""
    skfem = _skfem()
    N = basis.N
    rmin, rmax = section.r_range
    zmin, zmax = section.z_range
    tol = 1e-9 * (rmax - rmin + zmax - zmin)
    sides = {
        "inner": lambda x: x[0] < rmin + tol,
        "outer": lambda x: x[0] > rmax - tol,
        "bottom": lambda x: x[1] < zmin + tol,
        "top": lambda x: x[1] > zmax - tol,
    }

    def dofs_of(side, comps):
        d = basis.get_dofs(mesh.facets_satisfying(sides[side], boundaries_only=True))
        names = [f"u^{c + 1}" for c in comps]
        return np.concatenate([d.nodal.get(c, np.zeros(0, int)) for c in names]
                              + [d.facet.get(c, np.zeros(0, int)) for c in names]).astype(int)

    fixed = [dofs_of("top", [2])]
    for side, comps in held:
        fixed.append(dofs_of(side, comps))
    if rmin < tol:  # the axis: the mode's regularity (n = 0: U = 0; n >= 2: U = V = W = 0)
        fixed.append(dofs_of("inner", [0] if n == 0 else [0, 1, 2]))
    if n == 0:  # torsion decouples and is not loaded: V = 0
        fixed.append(basis.nodal_dofs[1])
        fixed.append(basis.facet_dofs[1])
    shape = shape or (lambda zz: np.ones_like(zz))
    u_fixed = np.zeros(N)
    f = np.zeros(N)
    if outer == "displacement":
        drive = dofs_of("outer", [0])
        u_fixed[drive] = shape(basis.doflocs[1, drive])
        fixed.append(drive)
    else:
        fb = skfem.FacetBasis(mesh, e, intorder=INTORDER, facets=mesh.facets_satisfying(sides["outer"], boundaries_only=True))

        @skfem.LinearForm
        def load(v, w):
            return -shape(w.x[1]) * v.value[0] * w.x[0]

        f = skfem.asm(load, fb)
    return np.unique(np.concatenate(fixed)), u_fixed, f


def solve(mode: Mode, omega: float, amplitude: complex = 1.0, *, full: bool = False) -> tuple[np.ndarray, dict]:
    """The displacement (all dofs, complex) at angular frequency ``omega`` (rad/s) for a drive
    of ``amplitude``, and the solve's size (dofs, LU entries, iterations); ``full``: the
    pressure (Pa, per pressure dof) follows the displacement.

    The saddle-point system [A D^T; D 0] is solved by the augmented Lagrangian (Uzawa)
    iteration, each step one back-substitution with the LU of A + r D^T W^-1 D (W the
    lumped pressure mass, r = 1e6 times the largest of the solids' modulus and omega mu):
    no zero pivots, so a minimum-degree order of A + A^T with diagonal pivots holds; the iteration
    stops when a step moves no displacement by more than 1e-10 of the largest (a few steps:
    the error falls by about 1e-3 a step)."""
    solver = ModeSolver(mode, amplitude)
    with one_blas_thread():
        x = solver(omega, full=full)
    return x, solver.info


class ModeSolver:
    """The solves of one mode at many frequencies.

    A(omega) = K + i omega C - omega^2 M + r P (P = D^T W^-1 D, the augmented Lagrangian's
    penalty) on the free dofs is a sum of four fixed matrices: they, and their coupling to
    the prescribed dofs, are split once, so a frequency costs one sparse sum, one LU and the
    Uzawa iteration's back-substitutions (:func:`solve`'s algorithm, which calls this).
    ``should_stop`` is asked before every frequency's LU: once it answers true the solve
    raises :class:`pcprint.continuum.study.Stopped` (a stop waits at most one LU)."""

    def __init__(self, mode: Mode, amplitude: complex = 1.0, *, should_stop: Callable[[], bool] | None = None):
        self.mode = mode
        self.should_stop = should_stop
        N = mode.basis.N
        self.free = np.setdiff1d(np.arange(N), mode.fixed)
        self.x_fixed = np.asarray(mode.u_fixed_shape, complex) * amplitude
        self.f = (np.asarray(mode.f_shape) * amplitude)[self.free]
        parts = [mode.K, mode.C, mode.M]
        if mode.n_p:
            parts.append((mode.D.T @ sparse.diags(1.0 / mode.Wp) @ mode.D).tocsr())
            self.DF = mode.D.tocsr()[:, self.free].tocsr()
            self.dx = mode.D.tocsr()[:, mode.fixed] @ self.x_fixed
        self.blocks = [a.tocsr()[self.free][:, self.free].tocsc() for a in parts]
        self.coupled = [a.tocsr()[self.free][:, mode.fixed] @ self.x_fixed for a in parts]
        self.mu_max = max([g.viscosity_pa_s for g in mode.section.regions if g.kind == "fluid"] + [0.0])
        self.solves = 0
        self.info: dict = {}

    def __call__(self, omega: float, *, full: bool = False) -> np.ndarray:
        """The displacement (all dofs; the pressure after it if ``full``) at ``omega``."""
        if self.should_stop is not None and self.should_stop():
            raise Stopped()
        c = [1.0, 1j * omega, -omega * omega]
        if self.mode.n_p:
            c.append(1e6 * max(self.mode.scale, omega * self.mu_max))
        A = sum(ci * a for ci, a in zip(c, self.blocks)).tocsc()
        lu = sparse_linalg.splu(A, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                                options={"SymmetricMode": True})
        b0 = self.f - sum(ci * v for ci, v in zip(c, self.coupled))
        x = lu.solve(b0)
        n_p = self.mode.n_p
        p = np.zeros(n_p, complex)
        big = float(np.abs(self.x_fixed).max()) if self.x_fixed.size else 0.0
        steps = 0
        for steps in range(1, 31 if n_p else 1):
            p = p + c[3] * (self.DF @ x + self.dx) / self.mode.Wp
            step = lu.solve(b0 - self.DF.T @ p)
            change = np.abs(step - x).max()
            x = step
            if change <= 1e-10 * max(np.abs(x).max(), big):
                break
        self.solves += 1
        self.info = {"dofs": int(self.free.size), "lu_entries": int(lu.L.nnz + lu.U.nnz), "iterations": steps}
        u = np.zeros(self.mode.basis.N, complex)
        u[self.mode.fixed] = self.x_fixed
        u[self.free] = x
        return np.concatenate([u, p]) if full else u

    def many(self, omegas: Sequence[float], *, full: bool = False) -> list[np.ndarray]:
        """The solves at every one of ``omegas`` (the BLAS on one thread: :func:`one_blas_thread`)."""
        with one_blas_thread():
            return [self(float(w), full=full) for w in omegas]


def reaction(mode: Mode, x: np.ndarray, omega: float) -> np.ndarray:
    """The force at every displacement dof (zero at the free ones, up to the solve): the
    reaction of the held and driven dofs, in the section's units (N/m of arc times m: the
    theta integral, pi for n >= 1, is left out). ``x`` from :func:`solve` with ``full=True``."""
    N = mode.basis.N
    A = (mode.K + 1j * omega * mode.C - omega * omega * mode.M).tocsr()
    return A @ x[:N] + mode.D.T @ x[N:] - mode.f_shape


def line_dofs(mode: Mode, r_m: float, z0_m: float, z1_m: float, comp: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """The dofs of component ``comp`` on the mesh line r = r_m between z0 and z1, sorted by z,
    and their z (vertices and edge midpoints alternate: Simpson's rule on each element)."""
    locs = mode.basis.doflocs
    tol = 1e-9 * max(abs(r_m), 1e-3)
    comp_dofs = np.concatenate([mode.basis.nodal_dofs[comp], mode.basis.facet_dofs[comp]])
    sel = comp_dofs[(np.abs(locs[0, comp_dofs] - r_m) < tol) & (locs[1, comp_dofs] > z0_m - tol)
                    & (locs[1, comp_dofs] < z1_m + tol)]
    order = np.argsort(locs[1, sel])
    return sel[order], locs[1, sel[order]]


def simpson(values: np.ndarray, z: np.ndarray) -> complex:
    """The integral of P2 values along a line (vertex, midpoint, vertex, ...): exact for the
    piecewise quadratic trace times a linear weight."""
    if len(z) < 3 or len(z) % 2 == 0:
        raise ValueError("a line of P2 dofs has an odd count >= 3")
    h = z[2::2] - z[:-2:2]
    return complex(np.sum(h / 6.0 * (values[:-2:2] + 4 * values[1::2] + values[2::2])))


def point_dof(mode: Mode, r_m: float, z_m: float, comp: int = 0) -> int:
    """The dof of component ``comp`` at the mesh node nearest (r, z)."""
    locs = mode.basis.doflocs
    comp_dofs = mode.basis.nodal_dofs[comp]
    return int(comp_dofs[np.argmin((locs[0, comp_dofs] - r_m) ** 2 + (locs[1, comp_dofs] - z_m) ** 2)])
