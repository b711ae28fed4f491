"""The frequency model (the properties that hold for any parameters).

Designs are built with ``make_design`` (tests/conftest.py) so these tests do not depend
on the spec loader."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import make_design
from pcprint.design import CoreModel, Fluid, Material, ModelOptions, TieLayout
from pcprint.physics import network as net_mod
from pcprint.physics.elements import (
    network_elements,
    solid_core_stiffness_pa_per_m,
    tube_core_stiffness_pa_per_m,
    tube_stiffness_factor,
)
from pcprint.physics.response import LEVEL, frequency_grid, respond, respond_batch

FAST = settings(max_examples=25, deadline=None)

# ---------------------------------------------------------------------------------------
# strategies
# ---------------------------------------------------------------------------------------
pos = dict(allow_nan=False, allow_infinity=False)


@st.composite
def designs(draw, min_layers=1, max_layers=5, ties=None, options=True):
    n = draw(st.integers(min_layers, max_layers))
    gaps = draw(st.lists(st.floats(0.3, 3.0, **pos), min_size=n, max_size=n))
    walls = draw(st.lists(st.floats(0.3, 2.0, **pos), min_size=n, max_size=n))
    core = draw(st.floats(1.0, 6.0, **pos))
    bore = draw(st.floats(0.0, 0.8, **pos)) * 2 * core
    length = draw(st.floats(5.0, 40.0, **pos))
    use_ties = draw(st.booleans()) if ties is None else ties
    tl = (
        TieLayout(
            per_ring=draw(st.integers(1, 12)),
            rings=draw(st.integers(1, 4)),
            diameter_mm=draw(st.floats(0.2, 1.0, **pos)),
            stagger_deg=draw(st.floats(0, 45, **pos)),
        )
        if use_ties
        else None
    )
    matrix = None if use_ties else draw(st.one_of(st.none(), st.floats(0.1, 1e5, **pos)))
    d = make_design(
        n, gaps, walls, core_radius_mm=core, bore_diameter_mm=bore, length_mm=length,
        end_cap_mm=min(1.0, length / 4), ties=tl, matrix_modulus_pa=matrix,
    )
    E = draw(st.floats(1e5, 1e8, **pos))
    mu = draw(st.floats(0.01, 50.0, **pos))
    d = dataclasses.replace(d, lamella=Material(E, 1150.0, draw(st.floats(0.1, 0.49, **pos))), fluid=Fluid(mu, 1100.0))
    if options:
        core_model = CoreModel(
            damping_ratio=draw(st.floats(0.01, 0.5, **pos)),
            series_stiffness_n_per_m=draw(st.one_of(st.none(), st.floats(1e3, 1e7, **pos))),
        )
        d = dataclasses.replace(
            d,
            model=ModelOptions(
                radius=draw(st.sampled_from(["lamella_mid", "gap_mid"])),
                area=draw(st.sampled_from(["per_layer", "common"])),
                lamella_mass=draw(st.sampled_from(["series", "node", "none"])),
                fluid_inertance=draw(st.booleans()),
                lamella_bending=draw(st.booleans()),
                mechanical_length=draw(st.sampled_from(["part", "cavity_span"])),
                squeeze_film=draw(st.sampled_from(["open-ends", "sealed-ends"])),
                load_angle_deg=draw(st.floats(0, 90, **pos)),
                core=core_model,
            ),
        )
    return d


def scaled_design(d, lam: float):
    """The same design with every length times ``lam`` (materials unchanged)."""
    t = d.ties
    out = make_design(
        len(d.layers),
        [la.gap_mm * lam for la in d.layers],
        [la.wall_mm * lam for la in d.layers],
        core_radius_mm=d.core_radius_mm * lam,
        bore_diameter_mm=d.bore_diameter_mm * lam,
        length_mm=d.length_mm * lam,
        end_cap_mm=d.end_cap_mm * lam,
        ties=None if t is None else dataclasses.replace(t, diameter_mm=t.diameter_mm * lam),
        matrix_modulus_pa=d.matrix_modulus_pa,
        model=d.model,
    )
    return dataclasses.replace(out, lamella=d.lamella, fluid=d.fluid)


# ---------------------------------------------------------------------------------------
# unit check: K/A and B/A scale as 1/length
# ---------------------------------------------------------------------------------------
def _per_area(design):
    la = network_elements(design).batch.layer_arrays
    core = network_elements(design).core()
    return {
        "K_L/A": la["K_L"][0] / la["A_m2"][0],
        "B/A": la["B"][0] / la["A_fluid_m2"][0],
        "K_M/A": la["K_M"][0] / la["A_fluid_m2"][0],
        "K_pc/A_c": np.array([core["K_pc"] / core["A_c_m2"]]),
    }


@FAST
@given(designs(options=False), st.floats(0.01, 100.0, **pos))
def test_stiffness_and_resistance_per_area_scale_as_one_over_length(d, lam):
    base, big = _per_area(d), _per_area(scaled_design(d, lam))
    for key in base:
        if np.all(base[key] == 0):  # no ties, no matrix
            assert np.all(big[key] == 0)
            continue
        np.testing.assert_allclose(big[key], base[key] / lam, rtol=1e-10, err_msg=key)


def test_paper_printed_formulas_fail_the_unit_check():
    """The check above is not vacuous: the paper's printed K_L (R) and B (H) fail it."""
    d = dataclasses.replace(make_design(2), model=ModelOptions(formulas="paper"))
    base, big = _per_area(d), _per_area(scaled_design(d, 10.0))
    # paper K_L/A = E T/(R F^2): scale-free; paper B/A = 12 mu L^2/(pi^2 H F): grows as L
    np.testing.assert_allclose(big["K_L/A"], base["K_L/A"], rtol=1e-10)
    np.testing.assert_allclose(big["B/A"], base["B/A"] * 10.0, rtol=1e-10)
    label = network_elements(d).options()["label"]
    assert "PAPER" in label and "comparison only" in label


# ---------------------------------------------------------------------------------------
# a common factor on every impedance leaves T unchanged
# ---------------------------------------------------------------------------------------
@FAST
@given(designs(), st.floats(1e-6, 1e6, **pos))
def test_common_factor_on_all_impedances_leaves_transmittance_unchanged(d, c):
    net = network_elements(d).batch
    f = frequency_grid(0.1, 1e6, 120)
    t0 = net_mod.transmittance(net, f)
    t1 = net_mod.transmittance(net.scaled(c), f)
    np.testing.assert_allclose(t1, t0, rtol=1e-9, atol=1e-14)
    np.testing.assert_allclose(net_mod.static_transmittance(net.scaled(c)), net_mod.static_transmittance(net), rtol=1e-12)


def test_common_area_option_gives_same_transmittance_when_radii_do_not_vary():
    """Area only matters through how it varies with radius (docs/model.md section 3): with
    per-layer areas the response differs from the common-area one."""
    d = make_design(3)
    a = respond(d)
    b = respond(dataclasses.replace(d, model=ModelOptions(area="common")))
    assert a.corner_hz != pytest.approx(b.corner_hz, rel=1e-3)
    assert b.report_sections()["model"]["area"] == "common"


# ---------------------------------------------------------------------------------------
# one massless stage on a spring core: Bs/(Bs + K), corner K/(2 pi B)
# ---------------------------------------------------------------------------------------
@FAST
@given(st.floats(1e2, 1e7, **pos), st.floats(0.01, 30.0, **pos), st.floats(0.5, 3.0, **pos))
def test_one_massless_stage_on_spring_core(k, mu, gap):
    core = CoreModel(parallel_stiffness_n_per_m=k, mass_kg=0.0, damping_n_s_per_m=0.0)
    d = make_design(1, gap, ties=None, model=ModelOptions(lamella_mass="none", core=core))
    d = dataclasses.replace(d, fluid=Fluid(mu, 1100.0))
    r = respond(d)
    b = network_elements(d).layers()[0]["B"]
    s = 2j * math.pi * r.freq_hz
    np.testing.assert_allclose(r.transmittance, b * s / (b * s + k), rtol=1e-12)
    f_c = k / (2 * math.pi * b)
    assert r.corner_hz == pytest.approx(f_c, rel=1e-8)  # wherever it is, on the grid or not
    assert r.static_magnitude == 0.0 and r.static_db is None  # no ties, no matrix
    assert r.upper_corner_hz is None  # a first-order high-pass never rolls off
    # no mass: no dynamics to resonate; one real pole, -K/B
    assert r.resonances == []
    np.testing.assert_allclose(r.poles_rad_s, [-k / b], rtol=1e-9)


def test_corner_found_off_the_grid_none_when_never_reached_and_when_already_passing():
    core = CoreModel(parallel_stiffness_n_per_m=1e12, mass_kg=0.0, damping_n_s_per_m=0.0)
    d = make_design(1, ties=None, model=ModelOptions(lamella_mass="none", core=core))
    r = respond(d, frequency_grid(1, 1e4, 50))  # corner K/(2 pi B) ~ 3.4e9 Hz: far above the grid
    b = network_elements(d).layers()[0]["B"]
    assert r.corner_hz == pytest.approx(1e12 / (2 * math.pi * b), rel=1e-8)
    assert r.upper_corner_hz is None
    # a heavy, well damped core: |T| never reaches the level at any frequency
    heavy = CoreModel(mass_kg=1.0, damping_n_s_per_m=1e3)
    r = respond(make_design(1, ties=None, model=ModelOptions(core=heavy)), frequency_grid(1e-3, 1e9, 3000))
    assert r.magnitude.max() < 0.1 and r.static_magnitude == 0.0
    assert r.corner_hz is None and r.upper_corner_hz is None
    assert r.report_sections()["response"]["corner_hz"] is None
    # ties far stiffer than a soft core: |T| >= 1/sqrt(2) from f = 0 on - no rising crossing
    soft = CoreModel(parallel_stiffness_n_per_m=10.0)
    r = respond(make_design(1, model=ModelOptions(lamella_mass="none", core=soft)))
    assert r.static_magnitude > LEVEL
    assert r.corner_hz is None


# ---------------------------------------------------------------------------------------
# static limit
# ---------------------------------------------------------------------------------------
@FAST
@given(designs())
def test_static_limit_equals_closed_form(d):
    net = network_elements(d).batch
    # closed form by hand: the spring ladder (no B, no M), impedance form
    z = net.K_pc[0] if not math.isfinite(net.K_sc[0]) else 1 / (1 / net.K_pc[0] + 1 / net.K_sc[0])
    t = 1.0
    for i in range(net.n_layers):
        km, kl = net.K_M[0, i], net.K_L[0, i]
        t *= km / (km + z)
        z = kl + km * z / (km + z)
    r = respond(d)
    assert r.static_magnitude == pytest.approx(t, rel=1e-12, abs=1e-300)
    # and the network itself tends to it as f -> 0
    t_low = abs(r.at([1e-9])[0])
    assert t_low == pytest.approx(t, rel=1e-6, abs=1e-8)


# ---------------------------------------------------------------------------------------
# recursion == direct nodal solve
# ---------------------------------------------------------------------------------------
@FAST
@given(designs())
def test_recursion_equals_direct_nodal_solve(d):
    net = network_elements(d).batch
    f = frequency_grid(0.1, 1e6, 80)
    rec = net_mod.transmittance(net, f)[0]
    direct = net_mod.nodal_transmittance(net, f)
    np.testing.assert_allclose(rec, direct, rtol=1e-8, atol=1e-13 * np.max(np.abs(direct)))


def test_stage_product_is_total_and_stages_are_per_layer():
    r = respond(make_design(4))
    assert r.stages.shape == (4, r.freq_hz.size)
    np.testing.assert_allclose(np.prod(r.stages, axis=0), r.transmittance, rtol=1e-12)


# ---------------------------------------------------------------------------------------
# the core: tube -> solid cylinder, thin-ring limit, the bore effect
# ---------------------------------------------------------------------------------------
@FAST
@given(st.floats(0.0, 0.499, **pos), st.floats(1e-7, 1e-3, **pos))
def test_tube_core_tends_to_solid_closed_form_as_bore_closes(nu, beta):
    solid = 1.0 - 2.0 * nu / 3.0
    assert tube_stiffness_factor(0.0, nu) == pytest.approx(solid, rel=1e-13)
    # the error vanishes with the bore (it is O(beta^2))
    err = abs(tube_stiffness_factor(beta, nu) - solid) / solid
    assert err <= 10 * beta**2
    k_t = tube_core_stiffness_pa_per_m(4e-3, beta * 4e-3, 5.5e6, nu)
    k_s = solid_core_stiffness_pa_per_m(4e-3, 5.5e6, nu)
    assert k_t == pytest.approx(k_s, rel=10 * beta**2 + 1e-13)


@pytest.mark.parametrize("nu", [0.3, 0.45])
def test_thin_tube_tends_to_ring_bending_stiffness(nu):
    """Independent check of the Michell solve: a thin ring under p cos 2theta bends
    inextensionally, k = 9 D / R^4 with D = E t^3 / (12 (1 - nu^2)) (plane strain)."""
    errs = []
    for beta in (0.98, 0.995, 0.999):
        b, a = 1.0, beta
        t, r = b - a, 0.5 * (a + b)
        E = 2.0 * (1.0 + nu)  # G = 1
        ring = 9.0 * E * t**3 / (12.0 * (1.0 - nu**2)) / r**4
        k = tube_core_stiffness_pa_per_m(b, a, E, nu)
        errs.append(abs(k / ring - 1.0))
    assert errs[-1] < 2e-3
    assert errs[0] > errs[1] > errs[2]  # converges as the wall thins


def test_bore_makes_paper_core_about_2_4_times_softer():
    core = network_elements(make_design(3)).core()
    assert core["solid_over_tube"] == pytest.approx(2.40, abs=0.01)  # docs/model.md: "about 2.4x"
    solid = network_elements(make_design(3, bore_diameter_mm=0.0)).core()
    assert solid["k_c_plane_strain_pa_per_m"] == pytest.approx(core["k_c_solid_pa_per_m"], rel=1e-12)
    assert "tube" in core["derivation"]["K_pc"] and "solid" in solid["derivation"]["K_pc"]


def test_core_terms_are_derived_then_overridable():
    d = make_design(2)
    c = network_elements(d).core()
    b, a, L = 4e-3, 1.5e-3, 20e-3
    assert c["M_c"] == pytest.approx(1150 * math.pi * (b * b - a * a) * L, rel=1e-12)
    assert c["A_c_m2"] == pytest.approx(2 * math.pi * b * L, rel=1e-12)
    assert c["K_pc"] == pytest.approx(c["k_c_pa_per_m"] * c["A_c_m2"], rel=1e-12)
    assert c["B_sc"] == pytest.approx(2 * 0.05 * math.sqrt(c["K_pc"] * c["M_c"]), rel=1e-12)
    assert c["K_sc"] is None and c["K_sc_infinite"] is True
    r_m = 0.5 * (a + b)
    f = 1 + 4 * L * L / (math.pi**2 * r_m**2)
    assert c["k_c_axial_pa_per_m"] == pytest.approx(5.5e6 * (b - a) / (r_m**2 * f**2), rel=1e-12)
    o = CoreModel(parallel_stiffness_n_per_m=1e5, damping_n_s_per_m=2.0, mass_kg=1e-3, series_stiffness_n_per_m=3e5)
    c2 = network_elements(dataclasses.replace(d, model=ModelOptions(core=o))).core()
    assert (c2["K_pc"], c2["B_sc"], c2["M_c"], c2["K_sc"]) == (1e5, 2.0, 1e-3, 3e5)
    assert set(c2["derivation"].values()) == {"override"}


# ---------------------------------------------------------------------------------------
# element formulas and the tie-derived K_M
# ---------------------------------------------------------------------------------------
def test_layer_elements_match_model_formulas():
    # every element at the lamella mid-surface: the paper's radius (lamella_mid)
    d = make_design(2, model=ModelOptions(radius="lamella_mid"))
    lay = network_elements(d).layers()[1]
    L, T, H = 20e-3, 1e-3, 2e-3
    R = (4 + 2 + 1 + 2 + 0.5) * 1e-3
    A = 2 * math.pi * R * L
    F = 1 + 4 * L * L / (math.pi**2 * R * R)
    assert lay["R_m"] == pytest.approx(R) and lay["A_m2"] == pytest.approx(A)
    assert lay["K_L"] == pytest.approx(5.5e6 * T * A / (R * R * F * F), rel=1e-12)
    assert lay["B"] == pytest.approx(12 * 4.5 * L * L * A / (math.pi**2 * H**3 * F), rel=1e-12)
    assert lay["M"] == pytest.approx(1150 * T * A, rel=1e-12)
    assert lay["M_f"] == 0.0 and lay["K_bending"] == 0.0
    on = dataclasses.replace(d, model=ModelOptions(fluid_inertance=True, lamella_bending=True, radius="lamella_mid"))
    lay_on = network_elements(on).layers()[1]
    assert lay_on["M_f"] == pytest.approx(1.2 * 1100 * A * L * L / (math.pi**2 * H * F), rel=1e-12)
    lam = math.pi * R / L
    D = 5.5e6 * T**3 / (12 * (1 - 0.45**2))
    assert lay_on["K_bending"] == pytest.approx(A * D * (lam**2 + 3) ** 2 / R**4, rel=1e-12)
    assert lay_on["K_L"] == pytest.approx(lay["K_L"] + lay_on["K_bending"], rel=1e-12)
    gm = network_elements(dataclasses.replace(d, model=ModelOptions(radius="gap_mid"))).layers()[1]
    assert gm["R_fluid_m"] == pytest.approx((4 + 3 + 1) * 1e-3) and gm["R_m"] == pytest.approx(R)


@pytest.mark.parametrize("mech", ["part", "cavity_span"])
@pytest.mark.parametrize("alpha", [0.0, 17.0])
def test_tie_km_is_the_sum_over_the_ties_built(mech, alpha):
    d = make_design(3, ties=TieLayout(per_ring=6, rings=2, diameter_mm=0.6, stagger_deg=10.0),
                    model=ModelOptions(mechanical_length=mech, load_angle_deg=alpha))
    L = (d.length_mm if mech == "part" else d.cavity_span_mm) * 1e-3
    z0 = 0.0 if mech == "part" else d.end_cap_mm
    want = np.zeros(3)
    for tie in d.tie_positions():
        k = 5.5e6 * math.pi * (tie.diameter_mm * 1e-3) ** 2 / (4 * tie.length_mm * 1e-3)
        want[tie.layer - 1] += 4 * k * math.cos(2 * math.radians(tie.angle_deg - alpha)) ** 2 * math.sin(
            math.pi * (tie.z_mm - z0) * 1e-3 / L) ** 2
    got = [la["K_M"] for la in network_elements(d).layers()]
    np.testing.assert_allclose(got, want, rtol=1e-12)


def test_four_ties_per_ring_depend_on_load_angle_eight_do_not():
    def km(per_ring, alpha):
        d = make_design(1, ties=TieLayout(per_ring=per_ring, rings=3, diameter_mm=0.8),
                        model=ModelOptions(load_angle_deg=alpha))
        return network_elements(d).layers()[0]["K_M"]

    assert km(8, 0.0) == pytest.approx(km(8, 22.5), rel=1e-12)
    assert km(4, 22.5) == pytest.approx(0.5 * km(4, 0.0), rel=1e-12)  # cos^2(45 deg) = 1/2


def test_km_from_matrix_or_none():
    d = make_design(2, ties=None, matrix_modulus_pa=50.0)
    lay = network_elements(d).layers()
    for la in lay:
        assert la["K_M"] == pytest.approx(50.0 * la["A_fluid_m2"] / la["H_m"], rel=1e-12)
        assert la["K_M_derivation"].startswith("matrix")
    none = network_elements(make_design(2, ties=None)).layers()
    assert all(la["K_M"] == 0.0 and la["K_M_derivation"].startswith("none") for la in none)


# ---------------------------------------------------------------------------------------
# poles and resonances
# ---------------------------------------------------------------------------------------
@FAST
@given(designs())
def test_poles_are_roots_of_the_held_network(d):
    net = network_elements(d).batch
    m, b, k = (x[0] for x in net_mod.held_matrices(net))
    for p in respond(d).poles_rad_s:
        z = m * p * p + b * p + k
        scale = np.linalg.norm(m, 2) * abs(p) ** 2 + np.linalg.norm(b, 2) * abs(p) + np.linalg.norm(k, 2)
        assert np.linalg.svd(z, compute_uv=False)[-1] <= 1e-8 * scale
        assert p.real <= 1e-9 * abs(p)  # passive network: stable


def test_core_resonance_frequency_and_damping_ratio():
    """Outer lamella held, almost no fluid: the core alone is a mass-spring-damper."""
    core = CoreModel(damping_ratio=0.03)
    d = make_design(1, ties=None, model=ModelOptions(lamella_mass="none", core=core))
    d = dataclasses.replace(d, fluid=Fluid(1e-12, 1100.0))
    c = network_elements(d).core()
    r = respond(d)
    assert len(r.resonances) == 1
    fn = math.sqrt(c["K_pc"] / c["M_c"]) / (2 * math.pi)
    assert r.resonances[0]["f_n_hz"] == pytest.approx(fn, rel=1e-9)
    assert r.resonances[0]["zeta"] == pytest.approx(0.03, rel=1e-6)


def test_peak_between_grid_points_is_found_at_a_sharp_resonance():
    """A light resonance peaks between grid points; the reported peak is refined."""
    core = CoreModel(parallel_stiffness_n_per_m=1e4, mass_kg=1e-3, damping_n_s_per_m=1e-3)
    d = make_design(1, ties=None, model=ModelOptions(lamella_mass="none", core=core))
    coarse = respond(d, frequency_grid(1, 1e5, 30))
    fine = respond(d, frequency_grid(1, 1e5, 20001))
    assert coarse.peak_magnitude == pytest.approx(fine.peak_magnitude, rel=1e-4)
    assert coarse.peak_magnitude >= np.max(fine.magnitude) * (1 - 1e-6)


# ---------------------------------------------------------------------------------------
# batch == single; response object; report sections
# ---------------------------------------------------------------------------------------
@settings(max_examples=10, deadline=None)
@given(st.lists(designs(), min_size=2, max_size=6))
def test_batch_equals_one_at_a_time(ds):
    f = frequency_grid(1, 1e5, 60)
    batch = respond_batch(ds, f)
    for d, rb in zip(ds, batch):
        r1 = respond(d, f)
        np.testing.assert_array_equal(rb.transmittance, r1.transmittance)
        assert rb.corner_hz == r1.corner_hz and rb.upper_corner_hz == r1.upper_corner_hz
        assert rb.resonances == r1.resonances


def test_corner_is_refined_to_tolerance_and_views_are_consistent():
    r = respond(make_design(3))
    assert abs(r.at([r.corner_hz])[0]) == pytest.approx(LEVEL, rel=1e-8)
    assert abs(r.at([r.upper_corner_hz])[0]) == pytest.approx(LEVEL, rel=1e-8)
    assert r.corner_hz < r.peak_hz < r.upper_corner_hz
    np.testing.assert_allclose(r.db, 20 * np.log10(np.abs(r.transmittance)))
    np.testing.assert_allclose(np.exp(1j * np.radians(r.phase_deg)), r.transmittance / np.abs(r.transmittance), atol=1e-12)
    # rising below the corner: |T| < level on the whole grid below it
    assert np.all(r.magnitude[r.freq_hz < r.corner_hz] < LEVEL)


def test_report_sections_have_the_public_keys():
    sec = respond(make_design(2)).report_sections()
    assert set(sec) == {"response", "layers", "core", "model"}
    assert {"corner_hz", "reference", "static_db", "peak_db", "peak_hz", "upper_corner_hz", "resonances"} <= set(sec["response"])
    assert sec["response"]["reference"] == "|T| = 1 (locked-fluid limit); -3 dB = 1/sqrt(2)"
    assert [la["layer"] for la in sec["layers"]] == [1, 2]
    for la in sec["layers"]:
        assert {"K_L", "B", "K_M", "M", "R_m", "A_m2"} <= set(la)
    assert {"K_pc", "B_sc", "M_c", "K_sc", "derivation"} <= set(sec["core"])
    opts = {f.name for f in dataclasses.fields(ModelOptions)}
    assert opts <= set(sec["model"])  # every option reported with its value
    assert {f.name for f in dataclasses.fields(CoreModel)} <= set(sec["model"]["core"])
    from pcprint.io.jsonio import dumps

    dumps(sec)  # serialisable (no NaN / inf / numpy scalars left)


def test_bad_model_option_is_a_spec_error():
    from pcprint.errors import SpecError

    d = dataclasses.replace(make_design(1), model=ModelOptions(lamella_mass="bogus"))
    with pytest.raises(SpecError) as ei:
        respond(d)
    assert str(ei.value) == "<spec>: model.lamella_mass: unknown value 'bogus' (one of series, node, none)"


def test_bad_frequency_grid_is_refused():
    with pytest.raises(ValueError):
        respond(make_design(1), [10.0, 5.0])
    with pytest.raises(ValueError):
        frequency_grid(0, 10, 10)


def test_non_finite_magnitudes_never_become_summary_numbers():
    """On a grid far beyond the CLI's limits the network overflows (|T| is NaN there):
    those points are masked, so no crossing or peak is made of them and nothing is
    reported as inf or NaN (None instead). No floating-point warnings either."""
    import json
    import warnings

    d = make_design(3)
    good = respond(d, frequency_grid(1, 1e5, 121))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        wide = respond(d, frequency_grid(1e-3, 1e200, 50))
        huge = respond(d, frequency_grid(1e-300, 1e300, 5))
        beyond = respond(d, frequency_grid(1e180, 1e200, 5))  # no finite |T| at all
    assert not np.all(np.isfinite(wide.magnitude))
    # the finite part still gives the peak (refined at the resonance), not an overflow point
    assert wide.peak_hz == pytest.approx(good.peak_hz, rel=1e-5)
    assert wide.peak_db == pytest.approx(good.peak_db, abs=1e-6)
    # the corner is the design's, whatever the grid (was inf, then None, on this grid)
    assert huge.corner_hz == pytest.approx(good.corner_hz, rel=1e-8)
    assert huge.upper_corner_hz == pytest.approx(good.upper_corner_hz, rel=1e-8)
    assert beyond.peak_hz is None and beyond.peak_db is None
    assert beyond.corner_hz == pytest.approx(good.corner_hz, rel=1e-8)
    for r in (wide, huge, beyond):
        json.dumps(r.report_sections(), allow_nan=False)  # no inf/NaN anywhere in the report
        for key in ("corner_hz", "upper_corner_hz", "peak_hz", "peak_db", "static_db"):
            x = r.summary()[key]
            assert x is None or math.isfinite(x), (key, x)


def test_cli_grid_limits_are_finite_for_every_preset():
    """Inside 1e-6 Hz .. 1e9 Hz (the limits the CLI enforces) |T| is finite everywhere."""
    from pcprint import api
    from pcprint.physics import GRID_FMAX_LIMIT_HZ, GRID_FMIN_LIMIT_HZ

    grid = frequency_grid(GRID_FMIN_LIMIT_HZ, GRID_FMAX_LIMIT_HZ, 301)
    for name in ("1layer", "3layer", "5layer", "biological", "graded", "minimal"):
        r = respond(api.load(name), grid)
        assert np.all(np.isfinite(r.transmittance)), name
        assert r.corner_hz is not None and r.peak_db is not None, name


def test_sweep_parses_the_spec_once_and_equals_loading_each_value(monkeypatch):
    """`sweep` parses the spec once and validates each value from a copy of the parsed
    tree: the same designs as one full load per value, with 1 parse instead of N."""
    from pcprint import api
    from pcprint.physics.sweep import vary_designs
    from pcprint.spec import loader, yamltree

    calls = []
    real = yamltree.parse_tree

    def counting(text, filename):
        calls.append(filename)
        return real(text, filename)

    monkeypatch.setattr(yamltree, "parse_tree", counting)
    monkeypatch.setattr(loader, "parse_tree", counting)
    values = [str(1 + 0.5 * i) for i in range(20)]
    base = ["layers.0.wall_mm=1.1"]
    ds = vary_designs("3layer", "fluid.viscosity_pa_s", values, overrides=base)
    grid = vary_designs("3layer", ("layers.count", "fluid.viscosity_pa_s"), [(n, "2") for n in (1, 4)])
    assert len(calls) == 2  # one per vary_designs call, whatever the number of values
    monkeypatch.undo()
    assert ds == [api.load("3layer", overrides=[*base, f"fluid.viscosity_pa_s={v}"]) for v in values]
    assert [d.fluid.viscosity_pa_s for d in ds] == [float(v) for v in values]
    assert [len(d.layers) for d in grid] == [1, 4]
    assert grid == [api.load("3layer", overrides=[f"layers.count={n}", "fluid.viscosity_pa_s=2"]) for n in (1, 4)]


def test_physics_path_imports_no_heavy_modules():
    """`pcprint build` pays for the response: it must not run scipy (0.3 s), matplotlib,
    trimesh or the geometry's mesh code (a module imported lazily and never used costs
    nothing)."""
    import subprocess
    import sys

    code = (
        "import sys; sys.path.insert(0, 'tests'); from conftest import make_design; "
        "from pcprint import api; "
        "r = api.respond(make_design(2)); r.report_sections(); "
        "print(sorted(m for m in ('scipy', 'matplotlib', 'trimesh', 'manifold3d', 'pcprint.geometry.build', "
        "'pcprint.geometry.verify', 'pcprint.geometry.meshcheck') "
        "if m in sys.modules))"  # (a module imported lazily and never used is not in sys.modules: not paid)
    )
    from pathlib import Path

    root = Path(__file__).resolve().parent.parent
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=root, check=True)
    assert out.stdout.strip() == "[]"


@FAST
@given(designs())
def test_locked_fluid_limit_is_the_reference_level_one(d):
    """The reference of the -3 dB point: as the fluid locks (mu -> inf) every series
    branch becomes rigid and T -> 1 at any frequency above zero."""
    locked = dataclasses.replace(d, fluid=Fluid(1e12, 1100.0))
    t = respond(locked, frequency_grid(10.0, 1e4, 20)).transmittance
    np.testing.assert_allclose(t, 1.0, atol=1e-3)
