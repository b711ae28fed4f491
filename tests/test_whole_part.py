"""The whole-part continuum solve (pcprint.continuum.whole, docs/model-notes.md "The whole
part") verified as a solver: closed-form limits of the section solver, its convergence,
the point load's mode sum, the interface and its refusals. Solves of a whole design are
marked slow."""

from __future__ import annotations

import json
import math
import pickle

import numpy as np
import pytest

pytest.importorskip("skfem")

from click.testing import CliRunner  # noqa: E402

from pcprint import api  # noqa: E402
from pcprint.cli import main as main_cli  # noqa: E402
from pcprint.cli import whole_lines  # noqa: E402
from pcprint.continuum import section as sec  # noqa: E402
from pcprint.continuum import whole  # noqa: E402
from pcprint.errors import SpecError  # noqa: E402
from pcprint.physics.elements import tube_core_stiffness_pa_per_m  # noqa: E402

E, NU, RHO = 5.5e6, 0.45, 1150.0
SOLID = dict(kind="solid", modulus_pa=E, poisson_ratio=NU, density_kg_m3=RHO)


def _tube(a, b, h, z=0.5e-3):
    """A plane-strain slice: the tube a < r < b, W = 0 on both faces (z-independent exactly)."""
    return sec.Section((sec.Region(a, b, 0.0, z, **SOLID),), h_m=h)


def _static_u(section, n, shape=None, parts=None):
    m = sec.assemble(section, n, outer="traction", shape=shape, held=[("bottom", [2])], parts=parts)
    u, _ = sec.solve(m, 0.0)
    return m, u


def test_michell_tube_n2_converges_at_order_above_three():
    """No fluid, n = 2, p cos 2theta on the outer surface: the Michell solution (plane strain)."""
    a, b = 1.5e-3, 4e-3
    exact = tube_core_stiffness_pa_per_m(b, a, E, NU)
    errs = []
    for h in (0.5e-3, 0.25e-3, 0.125e-3):
        m, u = _static_u(_tube(a, b, h, z=0.25e-3), 2)
        errs.append(abs(-1.0 / u[sec.point_dof(m, b, 0.0)].real / exact - 1.0))
    order = [math.log2(errs[i] / errs[i + 1]) for i in range(2)]
    assert errs[-1] < 3e-5
    assert min(order) > 3.0, (errs, order)


def test_lame_n0_thick_tube_under_pressure():
    """n = 0, uniform external pressure: Lame's plane-strain u(b) = A b + B / b."""
    a, b = 1.5e-3, 4e-3
    lam = E * NU / ((1 + NU) * (1 - 2 * NU))
    mu = E / (2 * (1 + NU))
    # sigma_rr = 2 (lam + mu) A - 2 mu B / r^2: 0 at a, -1 at b
    A, B = np.linalg.solve([[2 * (lam + mu), -2 * mu / a**2], [2 * (lam + mu), -2 * mu / b**2]], [0.0, -1.0])
    m, u = _static_u(_tube(a, b, 0.25e-3), 0)
    assert u[sec.point_dof(m, b, 0.0)].real == pytest.approx(A * b + B / b, rel=1e-6)


@pytest.mark.slow
def test_point_load_static_limit_is_the_ring_under_diametral_load():
    """The point load's static limit: two opposite patches on a thin ring (plane strain), the
    even-mode sum n = 0..N of the section solver against the ring's closed form, the diameter's change
    (pi/4 - 2/pi) P R^3 / (E' I) (Timoshenko, Strength of Materials I, curved bars), with
    P the line load, E' = E/(1 - nu^2), I = t^3/12. The sum converges (terms fall)."""
    R, t = 10e-3, 0.2e-3
    a, b = R - t / 2, R + t / 2
    section = sec.Section((sec.Region(a, b, 0.0, 0.1e-3, **SOLID),), h_m=0.1e-3)
    beta = 0.05  # patch half-width, rad
    coef = whole.patch_coefficients(beta, 40)
    parts = sec.assemble_parts(section)
    terms = []
    for n in range(0, 41, 2):
        m, u = _static_u(section, n, parts=parts)
        terms.append(coef[n] * u[sec.point_dof(m, b, 0.0)].real)
    delta = -2.0 * sum(terms)  # inward at theta = 0 and pi
    line_load = b * np.trapezoid(0.5 * (1 + np.cos(np.pi * np.linspace(-beta, beta, 2001) / beta))
                                 * np.cos(np.linspace(-beta, beta, 2001)), np.linspace(-beta, beta, 2001)) \
        if hasattr(np, "trapezoid") else b * beta
    ring = (math.pi / 4 - 2 / math.pi) * line_load * R**3 / (E / (1 - NU**2) * t**3 / 12)
    assert delta == pytest.approx(ring, rel=0.03)
    assert abs(terms[-1]) < 1e-3 * abs(sum(terms))
    assert abs(terms[1]) > abs(terms[5]) > abs(terms[-1])


def _film_damping(H):
    """B of a thin film (R = 5 mm, L = 20 mm, mu = 4.5 Pa s), open at z = 0 and L, between a
    held wall and one driven in the mode cos 2theta sin(pi z / L), walls moving radially
    only (as Reynolds assumes), over docs/model.md's B = 12 mu L^2 A / (pi^2 H^3 F)."""
    R, L, mu = 5e-3, 20e-3, 4.5
    section = sec.Section((sec.Region(R - H / 2, R + H / 2, 0.0, L / 2, "fluid", density_kg_m3=1100.0,
                                      viscosity_pa_s=mu),), h_m=0.5e-3, min_parts=2)
    psi = lambda z: np.sin(np.pi * z / L)  # noqa: E731
    m = sec.assemble(section, 2, outer="displacement", shape=psi, held=[("inner", [0, 1, 2]), ("outer", [1, 2])])
    omega = 2 * np.pi * 1.0
    x, info = sec.solve(m, omega, full=True)
    force = sec.reaction(m, x, omega)
    free = np.setdiff1d(np.arange(m.basis.N), m.fixed)
    drive = m.fixed[np.abs(m.u_fixed_shape) > 0]
    assert np.abs(force[free]).max() < 1e-9 * np.abs(force[drive]).max()  # the saddle-point solve converged
    generalized = np.pi * 2.0 * np.sum(force[drive] * x[drive].real)  # the theta integral, both halves
    area = 2 * np.pi * R * L
    lumped_force = generalized * area / (np.pi * R * L / 2)  # the lumped convention: mode amplitude x A
    F = 1 + 4 * L**2 / (np.pi**2 * R**2)
    return lumped_force.imag / omega / (12 * mu * L**2 * area / (np.pi**2 * H**3 * F))


def test_open_thin_film_is_reynolds_squeeze_film():
    """Stokes tends to Reynolds as H/R -> 0, the difference first order in H/R (the film's
    curvature): 2.05 % at H/R = 0.02, 1.02 % at 0.01."""
    coarse, fine = _film_damping(0.1e-3), _film_damping(0.05e-3)
    assert coarse - 1 == pytest.approx(0.0205, abs=0.002)
    assert (coarse - 1) / (fine - 1) == pytest.approx(2.0, rel=0.05)


def test_memory_estimate_refuses_before_solving():
    design = api.load("3layer", mesh=False)
    with pytest.raises(SpecError) as err:
        whole.solve_whole(design, refine=1, memory_budget_bytes=1e6)
    assert str(err.value).startswith("--refine: the whole-part solve needs about ")
    assert str(err.value).endswith("(at most 0.0 GB: a lower --refine)")


def test_cli_refuses_a_refinement_over_the_budget_in_one_line():
    res = CliRunner().invoke(main_cli, ["validate", "3layer", "--whole", "--refine", "4"])
    assert res.exit_code == 2
    lines = [x for x in res.output.splitlines() if x.strip()]
    assert len(lines) == 1 and "--refine: the whole-part solve needs about" in lines[0], res.output
    assert "at most 2.0 GB: a lower --refine" in lines[0]


def test_cli_load_and_plot_need_whole():
    res = CliRunner().invoke(main_cli, ["validate", "3layer", "--load", "point"])
    assert res.exit_code == 2 and "--load and --plot go with --whole" in res.output


def test_cli_bad_plot_name_is_refused_before_the_solve(tmp_path):
    target = tmp_path / "curve.txt"
    res = CliRunner().invoke(main_cli, ["validate", "3layer", "--whole", "--plot", str(target)])
    assert res.exit_code == 2 and "unsupported plot type '.txt'" in res.output
    assert not target.exists()


def test_unknown_load_is_refused():
    with pytest.raises(SpecError, match=r"--load: unknown load 'diametral' \(oval or point\)"):
        whole.solve_whole(api.load("3layer", mesh=False), load="diametral")


def test_locked_thin_gap_passes_the_oval_whole():
    """A thin gap (H/R = 0.05) above its corner: the fluid locks and the core follows the
    outer surface, |T| -> 1 as the lumped model's locked limit (to 2-4 %: the film's and the
    wall's thickness)."""
    design = api.load("1layer", ["layers.gap_mm=0.2", "layers.wall_mm=0.2", "ties=none"], mesh=False)
    problem = whole.OvalProblem(whole.design_section(design, 1), design)
    assert abs(api.respond(design, [300.0, 301.0]).transmittance[0]) > 0.999
    assert 0.96 < abs(problem(300.0)) < 1.0


def test_whole_result_is_frozen_and_picklable():
    design = api.load("1layer", ["layers.gap_mm=0.2", "layers.wall_mm=0.2", "ties=none"], mesh=False)
    res = whole.solve_whole(design, refine=0, freqs_hz=[100.0, 1000.0])
    back = pickle.loads(pickle.dumps(res))
    assert back.corner_hz is None and "already" in back.no_corner  # locked from the first frequency
    np.testing.assert_array_equal(back.transmittance, res.transmittance)
    with pytest.raises(Exception):
        res.corner_hz = 1.0


@pytest.mark.slow
def test_3layer_oval_cli_json_and_plot(tmp_path):
    """The paper's 3-layer part: the whole part's curve, its convergence over two levels, the
    lumped corner beside it, the rise named a resonance's flank (the finding of
    docs/model-notes.md), and the plot written."""
    plot = tmp_path / "whole.png"
    res = CliRunner().invoke(main_cli, ["validate", "3layer", "--whole", "--json", "--plot", str(plot)])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)["whole"]
    assert out["load"] == "oval" and [c["level"] for c in out["convergence"]] == [0, 1]
    assert out["lumped_corner_hz"] == pytest.approx(api.respond(api.load("3layer", mesh=False)).corner_hz)
    levels = [c["corner_hz"] for c in out["convergence"]]
    assert abs(levels[1] / levels[0] - 1) < 0.01
    assert out["corner_hz"] > 4 * out["lumped_corner_hz"]
    assert "resonance's flank" in out["remark"]
    mag = np.array(out["curve"]["magnitude"])
    f = np.array(out["curve"]["freq_hz"])
    assert mag[f < 5000].max() < 0.4  # the plateau: far below 1/sqrt(2)
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.slow
def test_point_load_mode_sum_converges():
    """The point load's mode sum on the 1-layer part: the even-mode sum stops where the bound
    on its remainder is below 1e-3 of T, eight more modes move T by less than that bound,
    and the patch's local indentation of the outer lamella (in X_N, not in X_0) keeps |T|
    below the oval load's."""
    design = api.load("1layer", mesh=False)
    freqs = [20.0, 200.0, 2000.0]
    point = whole.solve_whole(design, load="point", refine=0, freqs_hz=freqs)
    oval = whole.solve_whole(design, load="oval", refine=0, freqs_hz=freqs)
    assert point.mode_bound < whole.MODE_TOL and point.modes[0] == 0 and len(point.modes) > 4
    assert np.all(point.transmittance < oval.transmittance)
    problem = whole.PointProblem(whole.design_section(design, 0), design)
    problem.n_max = max(point.modes) + 8
    assert abs(abs(problem(200.0)) / point.transmittance[1] - 1) < point.mode_bounds[1]


def test_patch_coefficients_in_closed_form():
    """The raised-cosine patches' a_n, integrated numerically (the terms) and in closed form
    (the remainder's bound): the same to 1e-9 of the largest, with the zeros every k = pi / w
    in n (sign changes at 2k and 3k) under an n^-3 envelope."""
    w = 1.0 / 13.0  # the 3-layer part: a 2 mm patch on its 13 mm outer radius
    n = np.arange(2, 241, 2)
    numeric = whole.patch_coefficients(w, 240)[2::2]
    closed = whole.patch_coefficient(w, n)
    assert np.abs(closed - numeric).max() < 1e-9 * np.abs(numeric).max()
    k = math.pi / w
    flips = n[1:][np.sign(closed[1:]) != np.sign(closed[:-1])]
    assert abs(flips[0] - 2 * k) <= 2 and abs(flips[1] - 3 * k) <= 2  # the first even n past each zero
    envelope = (2 / math.pi) * k * k / (n * np.abs(n * n - k * k))
    assert np.all(np.abs(closed) <= envelope * (1 + 1e-12))
    assert whole.patch_coefficient(w, [k])[0] == pytest.approx(w / math.pi, rel=1e-12)  # the limit at n = k


def test_remainder_bound_of_a_power_law_is_its_tail_sum():
    """The bound for responses that are exactly C n^-q (any phase) is the tail's sum of
    |a_m| C m^-q itself, summed here term by term to m = 4e6 (the rest below 1e-12 of it);
    responses that grow over the window are taken as flat (q = 0), not extrapolated."""
    w, c, q = 1.0 / 7.0, 3e-11, 1.4
    n = np.arange(62, 77, 2)
    g = c * n**-q * np.exp(1j * n)
    bound, q_fit = whole.remainder_bound(n, g, w)
    m = np.arange(78, 4_000_001, 2, dtype=float)
    assert q_fit == pytest.approx(q, rel=1e-9)
    assert bound == pytest.approx(float(np.sum(np.abs(whole.patch_coefficient(w, m)) * c * m**-q)), rel=1e-6)
    grow = c * (n / 62.0) ** 0.5
    bound, q_fit = whole.remainder_bound(n, grow, w)
    flat = float(np.sum(np.abs(whole.patch_coefficient(w, m)))) * grow.max()
    assert q_fit == 0.0 and bound == pytest.approx(flat, rel=1e-3)


@pytest.mark.slow
def test_cli_json_keys_and_a_corner_it_does_not_force():
    """A thin-gap part locked from the first frequency: no -3 dB point, said in one line
    and in the JSON, beside the lumped model's (also none); the keys users script against."""
    args = ["validate", "1layer", "--whole", "--refine", "0", "--json", "--set", "layers.gap_mm=0.2",
            "--set", "layers.wall_mm=0.2", "--set", "ties=none"]
    res = CliRunner().invoke(main_cli, args)
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)["whole"]
    assert {"load", "corner_hz", "lumped_corner_hz", "convergence", "curve"} <= set(out)
    assert out["corner_hz"] is None and out["convergence"] == [{"level": 0, "corner_hz": None,
                                                                 "magnitude": out["curve"]["magnitude"]}]
    assert out["no_corner"].startswith("|T| is already 0.9") and out["no_corner"].endswith("no rise through -3 dB")
    assert len(out["curve"]["freq_hz"]) == len(out["curve"]["magnitude"]) == 16
    assert "  no -3 dB point: |T| is already" in res.stderr


def _mixed_section():
    """A solid tube, a fluid gap with smeared ties and a solid wall: every kind of matrix."""
    fluid = dict(kind="fluid", density_kg_m3=1100.0, viscosity_pa_s=4.5, tie_modulus_pa=2e5)
    return sec.Section((sec.Region(2e-3, 3e-3, 0.0, 4e-3, **SOLID), sec.Region(3e-3, 3.8e-3, 1e-3, 4e-3, **fluid),
                        sec.Region(3.8e-3, 4.5e-3, 0.0, 4e-3, **SOLID), sec.Region(3e-3, 3.8e-3, 0.0, 1e-3, **SOLID)),
                       h_m=0.5e-3)


def test_shared_assembly_is_each_modes_own():
    """The section's matrices assembled once as polynomials in n (K0 + n K1 + n^2 K2, D0 + n D1)
    are mode n's assembled directly from its strains (the form of mode n written out here;
    n = 3 weighs each coefficient differently, so a wrong one shows)."""
    import skfem

    n = 3
    section = _mixed_section()
    mode = sec.assemble(section, n, outer="traction")
    mesh, basis = mode.mesh, mode.basis
    mid = mesh.p[:, mesh.t].mean(axis=1)

    def elems(g):
        return np.nonzero((mid[0] > g.r0) & (mid[0] < g.r1) & (mid[1] > g.z0) & (mid[1] < g.z1))[0]

    def strains(u, r):
        U, V, W = u.value
        g = u.grad
        return (g[0, 0], (U + n * V) / r, g[2, 1], g[0, 1] + g[2, 0], -n * U / r + g[1, 0] - V / r, g[1, 1] - n * W / r)

    def form(lam, mu):
        @skfem.BilinearForm
        def a(u, v, w):
            su, sv = strains(u, w.x[0]), strains(v, w.x[0])
            tu, tv = su[0] + su[1] + su[2], sv[0] + sv[1] + sv[2]
            return (lam * tu * tv + 2 * mu * sum(su[i] * sv[i] for i in range(3))
                    + mu * sum(su[i] * sv[i] for i in range(3, 6))) * w.x[0]
        return a

    @skfem.BilinearForm
    def fibre(u, v, w):
        return u.grad[0, 0] * v.grad[0, 0] * w.x[0]

    K = 0 * mode.K
    C = 0 * mode.C
    lam = E * NU / ((1 + NU) * (1 - 2 * NU))
    owner = np.full(mid.shape[1], -1)
    for i, g in enumerate(section.regions):
        owner[elems(g)] = i
    for i, g in enumerate(section.regions):
        sub = skfem.Basis(mesh, basis.elem, elements=np.nonzero(owner == i)[0], intorder=sec.INTORDER)
        if g.kind == "solid":
            K = K + skfem.asm(form(lam, E / (2 * (1 + NU))), sub)
        else:
            C = C + g.viscosity_pa_s * skfem.asm(form(0.0, 1.0), sub)
            K = K + g.tie_modulus_pa * skfem.asm(fibre, sub)
    fluid_el = np.nonzero(owner == 1)[0]

    @skfem.BilinearForm
    def div(u, q, w):
        U, V, W = u.value
        return -(u.grad[0, 0] + (U + n * V) / w.x[0] + u.grad[2, 1]) * q * w.x[0]

    D = skfem.asm(div, skfem.Basis(mesh, basis.elem, elements=fluid_el, intorder=sec.INTORDER),
                  skfem.Basis(mesh, skfem.ElementTriP1(), elements=fluid_el, intorder=sec.INTORDER)).tocsr()[mode.p_keep]
    for got, want in ((mode.K, K), (mode.C, C), (mode.D, D)):
        assert abs(got - want).max() <= 1e-12 * abs(want).max()
    assert abs(mode.K).max() > 0 and abs(mode.C).max() > 0 and abs(mode.D).max() > 0


def test_mode_solve_is_the_saddle_point_solution():
    """The augmented-Lagrangian solve of a mode with fluid, against the monolithic saddle-point
    system [A D^T; D 0] solved at once (no penalty): the same displacement to 1e-5 and
    pressure to 1e-4 (measured 2e-6 and 3e-5: the penalised LU's conditioning)."""
    from scipy import sparse
    from scipy.sparse import linalg as sparse_linalg

    section = _mixed_section()
    mode = sec.assemble(section, 2, outer="traction")
    omega = 2 * math.pi * 800.0
    x, info = sec.solve(mode, omega, full=True)
    A = (mode.K + 1j * omega * mode.C - omega**2 * mode.M).tocsr()
    big = sparse.bmat([[A, mode.D.T], [mode.D, None]]).tocsr()
    N = mode.basis.N
    free = np.concatenate([np.setdiff1d(np.arange(N), mode.fixed), N + np.arange(mode.n_p)])
    rhs = np.concatenate([mode.f_shape, np.zeros(mode.n_p)])
    want = np.zeros(N + mode.n_p, complex)
    want[free] = sparse_linalg.spsolve(big[free][:, free].tocsc(), rhs[free])
    assert info["iterations"] >= 1
    du = np.abs(x[:N] - want[:N]).max() / np.abs(want[:N]).max()
    dp = np.abs(x[N:] - want[N:]).max() / np.abs(want[N:]).max()
    assert du <= 1e-5
    assert dp <= 1e-4


def _bell(x, w):
    return np.where(np.abs(x) < w, 0.5 * (1 + np.cos(np.pi * x / w)), 0.0)


@pytest.mark.slow
def test_point_load_mode_sum_against_a_3d_solve():
    """The point load's Fourier mode sum against a 3D solve of the same body and load: a tube
    (a = 4, b = 5 mm, 12 mm long, free ends) pressed at mid-length by two opposite raised-
    cosine patches 2 mm wide round and along it, static. 3D: quadratic tetrahedra (P2, 16k
    dofs) on a quarter of the half tube (symmetry planes x = 0, y = 0 and the mid-plane),
    the patch resolved by 5 elements across its half-width, the cylinder faceted. The mode
    sum (n = 0..40, section h = 0.25 mm; its last term 1e-4 of the sum) and the 3D solve agree
    within 1.5 % at the patch's centre on both surfaces (measured 0.9 % outside, 0.8 %
    inside) and within 0.5 % in their ratio, the point load's T (0.2 %)."""
    import skfem
    from skfem.models.elasticity import lame_parameters, linear_elasticity

    a, b, half, c = 4e-3, 5e-3, 6e-3, 1e-3
    beta = c / b
    section = sec.Section((sec.Region(a, b, 0.0, half, **SOLID),), h_m=0.25e-3)
    parts = sec.assemble_parts(section)
    coef = whole.patch_coefficients(beta, 40)
    out = core = 0.0
    last = 0.0
    for n in range(0, 41, 2):
        m = sec.assemble(section, n, outer="traction", shape=lambda z: _bell(z - half, c), parts=parts)
        u, _ = sec.solve(m, 0.0)
        last = coef[n] * u[sec.point_dof(m, b, half)].real
        out += last
        core += coef[n] * u[sec.point_dof(m, a, half)].real
    assert abs(last) < 2e-4 * abs(out)

    th = np.unique(np.concatenate([np.linspace(0, 1.5 * beta, 9), np.linspace(1.5 * beta, np.pi / 2, 11)]))
    z = np.unique(np.concatenate([np.linspace(0, half - 1.5 * c, 7), np.linspace(half - 1.5 * c, half, 9)]))
    cyl = skfem.MeshTet.init_tensor(np.linspace(a, b, 3), th, z)
    R, T, Z = cyl.p
    mesh = skfem.MeshTet(np.array([R * np.cos(T), R * np.sin(T), Z]), cyl.t)
    e = skfem.ElementVector(skfem.ElementTetP2())
    basis = skfem.Basis(mesh, e, intorder=4)
    K = skfem.asm(linear_elasticity(*lame_parameters(E, NU)), basis)
    outer = mesh.facets_satisfying(lambda x: np.hypot(x[0], x[1]) > b - 0.1e-3, boundaries_only=True)

    @skfem.LinearForm
    def load(v, w):
        x, y, zz = w.x
        rr = np.sqrt(x * x + y * y)
        return -_bell(np.arctan2(y, x), beta) * _bell(zz - half, c) * (v.value[0] * x + v.value[1] * y) / rr

    f = skfem.asm(load, skfem.FacetBasis(mesh, e, facets=outer, intorder=6))
    held = np.concatenate([basis.get_dofs(lambda x: np.abs(x[0]) < 1e-12).all("u^1"),
                           basis.get_dofs(lambda x: np.abs(x[1]) < 1e-12).all("u^2"),
                           basis.get_dofs(lambda x: np.abs(x[2] - half) < 1e-12).all("u^3")])
    u3 = skfem.solve(*skfem.condense(K, f, D=held))

    def radial(r):  # u_x at the vertex (r, 0, L/2): radial there
        return u3[basis.nodal_dofs[0]][np.argmin(np.sum((mesh.p - np.array([[r], [0.0], [half]])) ** 2, axis=0))]

    assert radial(b) == pytest.approx(out, rel=0.015)
    assert radial(a) == pytest.approx(core, rel=0.015)
    assert radial(a) / radial(b) == pytest.approx(core / out, rel=0.005)


def _open_film_part(design, h_m):
    """The 1-layer part of ``design`` in the lumped model's deep limit, as the whole-part
    solver sees it: the core tube, the film and the lamella over the whole length, no caps
    (the film's ends open, traction-free), no ties; the outer surface driven in the oval
    mode cos 2theta sin(pi z / L). Returns T(f), the core's response projected on the drive."""
    mm = 1e-3
    solid = dict(kind="solid", modulus_pa=design.lamella.modulus_pa, poisson_ratio=design.lamella.poisson_ratio,
                 density_kg_m3=design.lamella.density_kg_m3)
    L, a, R0 = design.length_mm * mm, design.bore_radius_mm * mm, design.core_radius_mm * mm
    H, t = design.layers[0].gap_mm * mm, design.layers[0].wall_mm * mm
    fluid = dict(density_kg_m3=design.fluid.density_kg_m3, viscosity_pa_s=design.fluid.viscosity_pa_s)
    section = sec.Section((sec.Region(a, R0, 0.0, L / 2, **solid), sec.Region(R0, R0 + H, 0.0, L / 2, "fluid", **fluid),
                           sec.Region(R0 + H, R0 + H + t, 0.0, L / 2, **solid)), h_m=h_m)
    psi = lambda z: np.sin(np.pi * z / L)  # noqa: E731
    mode = sec.assemble(section, 2, outer="displacement", shape=psi)
    dofs, z = sec.line_dofs(mode, R0, 0.0, L / 2)
    norm = sec.simpson(psi(z) ** 2, z).real
    return lambda f: sec.simpson(sec.solve(mode, 2 * math.pi * f)[0][dofs] * psi(z), z) / norm


@pytest.mark.slow
def test_deep_limit_lumped_and_whole_corners_agree():
    """The lumped model's deep limit: a thin film (H/R = 0.0125), a thin lamella (t = H), a long
    span (L/R = 15), no ties, open ends, the fluid's inertia negligible (the corner is at
    0.05 Hz with the resin's viscosity). The whole part is then a first-order high-pass
    (|T| = 0.100 a decade below its corner) and its corner is the closed form k_c/(2 pi b)
    (Michell's core stiffness k_c, Reynolds' open-ends film b = 12 mu L^2/(pi^2 H^3 F) at the
    film's mid radius) to 2 % (measured -1.4 % at h = 0.5 mm, -2.3 % at 1 mm: mesh-limited);
    so is the lumped model's with ``model.radius: gap_mid`` (the default, -2.0 %). The paper's
    ``radius: lamella_mid`` takes the film's and the core's areas at the lamella's mid radius, R + H +
    t/2: its corner is lower than gap_mid's by 3.6 % here (-5.5 % from the whole part), twice
    that at twice the thickness: the convention, first order in the layer's thickness, is the
    lumped model's only difference in this limit (docs/model-notes.md, "The deep limit")."""
    from scipy import optimize

    from pcprint.physics.elements import tube_core_stiffness_pa_per_m

    over = ["ties=none", "layers.gap_mm=0.05", "layers.wall_mm=0.05", "length_mm=60"]
    freqs = np.geomspace(1e-3, 10.0, 200)
    lumped = api.respond(api.load("1layer", over + ["model.radius=lamella_mid"], mesh=False), freqs).corner_hz
    gap_mid = api.respond(api.load("1layer", over + ["model.radius=gap_mid"], mesh=False), freqs).corner_hz
    assert api.respond(api.load("1layer", over, mesh=False), freqs).corner_hz == gap_mid  # the default
    design = api.load("1layer", over, mesh=False)
    T = _open_film_part(design, 0.5e-3)
    whole_hz = math.exp(optimize.brentq(lambda lf: abs(T(math.exp(lf))) - whole.LEVEL, math.log(lumped / 3),
                                        math.log(lumped * 3), xtol=1e-5))
    mm = 1e-3
    R0, H, L = design.core_radius_mm * mm, 0.05 * mm, 60 * mm
    k = tube_core_stiffness_pa_per_m(R0, design.bore_radius_mm * mm, design.lamella.modulus_pa,
                                     design.lamella.poisson_ratio)
    F = 1 + 4 * L**2 / (math.pi**2 * (R0 + H / 2) ** 2)
    closed_hz = k / (2 * math.pi * 12 * design.fluid.viscosity_pa_s * L**2 / (math.pi**2 * H**3 * F))
    assert abs(T(whole_hz / 10)) == pytest.approx(0.1 / math.sqrt(1.01), rel=0.01)
    assert closed_hz / whole_hz - 1 == pytest.approx(0.0, abs=0.02)
    assert gap_mid / whole_hz - 1 == pytest.approx(0.0, abs=0.03)
    assert lumped / gap_mid - 1 == pytest.approx(-0.037, abs=0.01)


@pytest.mark.slow
def test_point_load_curve_mode_by_mode_is_the_sum_frequency_by_frequency():
    """The point load's curve, taken mode by mode over the band on one shared assembly, is the
    mode sum taken frequency by frequency with every mode assembled on its own (the previous
    algorithm): the same LUs, so the same T to rounding."""
    design = api.load("1layer", mesh=False)
    section = whole.design_section(design, 0)
    freqs = [50.0, 4000.0]
    problem = whole.PointProblem(section, design)
    problem.n_max = 4
    curve = problem.curve(freqs)
    reference = []
    for f in freqs:
        core = out = 0.0
        for n in range(0, 5, 2):
            m = sec.assemble(section, n, outer="traction", shape=problem.shape)
            u, _ = sec.solve(m, 2 * math.pi * f)
            core += problem.coef[n] * u[sec.point_dof(m, problem.r_core, problem.half)]
            out += problem.coef[n] * u[sec.point_dof(m, problem.r_out, problem.half)]
        reference.append(core / out)
    np.testing.assert_allclose(curve, reference, rtol=1e-7)
    assert problem.solves == 6 and abs(curve[0]) != abs(curve[1])


# ---- the point load's convergence: the mode sum over the band, the mesh ----------------------

@pytest.mark.slow
@pytest.mark.parametrize("name", ["1layer", "3layer"])
def test_point_load_mode_sum_remainder_is_within_its_bound(name, monkeypatch):
    """N is raised until the bound on T's remainder is below MODE_TOL at every frequency;
    40 more modes then move T by no more than the bound at each frequency, from 200 Hz
    to 20 kHz. The rule before the bound, two successive terms below MODE_TOL, stops
    earlier and understates what its sum leaves out (the terms are a_n g_n, and a_n passes
    through zeros): somewhere its true remainder is above its last terms."""
    design = api.load(name, mesh=False)
    freqs = [200.0, 1000.0, 5000.0, 20000.0]
    r = whole.solve_whole(design, load="point", refine=0, freqs_hz=freqs)
    n = max(r.modes)
    assert r.modes_converged_at_hz == tuple(freqs) and not r.modes_capped and r.level_modes == (n,)
    assert r.mode_bound == max(r.mode_bounds) < whole.MODE_TOL
    monkeypatch.setattr(whole, "MAX_MODE", n + 40)
    probe = whole.PointProblem(whole.design_section(design, 0), design)
    core, out = probe._band(freqs, n)
    core_more, out_more = probe._band(freqs, n + 40)
    moved = np.abs((core_more / out_more) / (core / out) - 1.0)
    assert np.allclose(np.abs(core / out), r.transmittance, rtol=1e-12)
    assert np.all(moved <= np.asarray(r.mode_bounds)) and np.all(moved > 0), (moved, r.mode_bounds)
    n_old = next(m for m in range(4, n, 2) if probe.band_tails(freqs, m).max() < whole.MODE_TOL)
    core_old, out_old = probe._band(freqs, n_old)
    moved_old = np.abs((core_more / out_more) / (core_old / out_old) - 1.0)
    assert np.any(moved_old > probe.band_tails(freqs, n_old)), (n_old, moved_old)


@pytest.mark.slow
def test_point_load_refine_1_against_refine_0_and_2():
    """The 1-layer part's point load at levels 0, 1, 2 (h = 2, 1, 0.5 mm): |T| at 200 Hz and
    1 kHz moves by less than 8 % from level 0 to 1 and by less than 2 % from 1 to 2; at
    5 kHz the coarse meshes are far off (+40 %, then +18 %: the patch and the resonance above
    are not resolved at h >= 1 mm), and the result reports that largest change, not the
    small ones. N is kept or raised level by level."""
    design = api.load("1layer", mesh=False)
    freqs = [200.0, 1000.0, 5000.0]
    r = whole.solve_whole(design, load="point", refine=2, freqs_hz=freqs)
    t0, t1, t2 = (np.asarray(t) for t in r.level_transmittance)
    assert np.all(np.abs(t1[:2] / t0[:2] - 1) < 0.08) and np.all(np.abs(t2[:2] / t1[:2] - 1) < 0.02)
    assert abs(t2[2] / t1[2] - 1) < abs(t1[2] / t0[2] - 1) and abs(t1[2] / t0[2] - 1) > 0.2
    assert r.level_change == (pytest.approx(abs(t2[2] / t1[2] - 1)), 5000.0)
    assert list(r.level_modes) == sorted(r.level_modes) and max(r.modes) == r.level_modes[-1]
    assert np.array_equal(t2, r.transmittance)
    line = [x for x in whole_lines.lines("1layer", r) if "last refinement moved it" in x][0]
    assert line == (f"  |T| on the grid: the last refinement moved it by at most {100 * r.level_change[0]:.2f} % "
                    "(at 5000 Hz)")


def test_point_load_that_hits_the_mode_cap_says_where(monkeypatch):
    """A mode sum stopped by the cap before its bound is met: the frequencies where it is
    not converged are left out of modes_converged_at_hz, the line says so with the bound
    there, and the JSON carries the bounds, the cap, each level's N and |T|."""
    monkeypatch.setattr(whole, "MAX_MODE", 20)
    design = api.load("1layer", mesh=False)
    r = whole.solve_whole(design, load="point", refine=0, freqs_hz=[20.0, 20000.0])
    assert r.modes == tuple(range(0, 21, 2)) and r.modes_converged_at_hz == () and r.modes_capped
    assert min(r.mode_bounds) >= whole.MODE_TOL and r.mode_bound == max(r.mode_bounds)
    q = r.mode_exponents
    assert [x for x in whole_lines.lines("1layer", r) if x.startswith("  modes n")] == [(
        f"  modes n = 0, 2, ..., 20 (T's remainder bounded by {r.mode_bound:.1e} over 20-20000 Hz, the responses "
        f"falling as n^-{min(q):.1f} to n^-{max(q):.1f}; last two terms at most {r.mode_tail:.1e} of the sum; NOT "
        f"converged at 2 of 2 frequencies, 20-20000 Hz: the sum stopped at its cap n = 20, the bound there up to "
        f"{r.mode_bound:.1e})")]
    out = r.to_dict()
    level = out["convergence"][0]
    assert level["modes"] == 20 and level["magnitude"] == pytest.approx(list(r.transmittance), rel=1e-12)
    assert out["mode_tails"] == pytest.approx(list(r.mode_tails)) and len(r.mode_tails) == 2
    assert out["mode_remainder_bounds"] == pytest.approx(list(r.mode_bounds), rel=1e-12)
    assert (out["mode_cap"], out["modes_capped"], out["mode_tolerance"]) == (20, True, whole.MODE_TOL)


def test_point_load_with_too_few_modes_for_a_bound_says_so(monkeypatch):
    """A cap below the fit window (FIT_MODES modes): no bound is made, the line says so, the
    JSON has null (not a number it does not have) and the sum is not converged anywhere."""
    monkeypatch.setattr(whole, "MAX_MODE", 6)
    r = whole.solve_whole(api.load("1layer", mesh=False), load="point", refine=0, freqs_hz=[20.0, 20000.0])
    assert r.modes == (0, 2, 4, 6) and r.modes_converged_at_hz == () and r.modes_capped
    line = [x for x in whole_lines.lines("1layer", r) if x.startswith("  modes n")][0]
    assert line.startswith("  modes n = 0, 2, ..., 6 (no bound on T's remainder (too few modes to fit their decay); ")
    assert line.endswith("the sum stopped at its cap n = 6, no bound)")
    out = json.loads(json.dumps(r.to_dict(), allow_nan=False))
    assert out["mode_remainder_bound"] is None and out["mode_remainder_bounds"] == [None, None]
