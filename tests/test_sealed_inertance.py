"""The fluid inertance under sealed ends follows the same pressure field as B.

The film's kinetic energy (Poiseuille profile: (6/5) rho_f H u_mean^2 / 2 per area) and its
dissipation (12 mu u_mean^2 / H per area) are both integrals of |grad p|^2 over the gap, so
the sealed-ends M_f over the open-ends M_f is the ratio of those integrals for the two
pressure fields. Here that ratio comes from an independent solve of the separated Reynolds
problem (scipy's collocation BVP solver, no-flux ends) and the energy integral, not the
Galerkin projection the model's B factor uses."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from pcprint import api
from pcprint.physics.elements import network_elements


def energy_ratio(R, L, z0, z1):
    """int (k^2 q^2 + q'^2) dz of the sealed solution over [z0, z1] against the open-ends
    solution q = sin(m z)/(k^2 + m^2) over [0, L] (the theta average is common)."""
    from scipy.integrate import quad, solve_bvp

    k, m = 2.0 / R, math.pi / L

    def f(z, y):
        return np.vstack([y[1], k * k * y[0] - np.sin(m * z)])

    def bc(ya, yb):
        return np.array([ya[1], yb[1]])  # no flux through either end cap

    z = np.linspace(z0, z1, 400)
    sol = solve_bvp(f, bc, z, np.zeros((2, z.size)), tol=1e-10, max_nodes=200000)
    assert sol.success
    sealed = quad(lambda s: k * k * sol.sol(s)[0] ** 2 + sol.sol(s)[1] ** 2, z0, z1, limit=200)[0]
    open_ = L / (2.0 * (k * k + m * m))
    return sealed / open_


def _design(ref, *sets):
    return api.load(ref, ["model.fluid_inertance=true", *sets], mesh=False)


@pytest.mark.parametrize("ref, sets", [
    ("3layer", ()),
    ("minimal", ()),
    ("5layer", ("model.radius=gap_mid",)),
    ("2layer", ("model.mechanical_length=cavity_span",)),
])
def test_sealed_inertance_matches_an_independent_energy_solve(ref, sets):
    opened = _design(ref, *sets)
    sealed = _design(ref, *sets, "model.squeeze_film=sealed-ends")
    lo, ls = network_elements(opened).layers(), network_elements(sealed).layers()
    L = opened.length_mm * 1e-3 if opened.model.mechanical_length == "part" else opened.cavity_span_mm * 1e-3
    z0 = opened.end_cap_mm * 1e-3 if opened.model.mechanical_length == "part" else 0.0
    z1 = z0 + opened.cavity_span_mm * 1e-3
    for a, b in zip(lo, ls):
        want = energy_ratio(b["R_fluid_m"], L, z0, z1)
        assert b["M_f"] / a["M_f"] == pytest.approx(want, rel=1e-5)
        # and the B it shares its pressure field with
        assert b["B"] / a["B"] == pytest.approx(want, rel=1e-5)
    # the correction matters: the outer gaps of these parts are strongly affected
    assert max(b["M_f"] / a["M_f"] for a, b in zip(lo, ls)) > 1.1


def test_inertance_over_resistance_is_the_poiseuille_ratio_in_both_fields():
    for sq in ("open-ends", "sealed-ends"):
        d = _design("3layer", f"model.squeeze_film={sq}")
        for row in network_elements(d).layers():
            ratio = d.fluid.density_kg_m3 * row["H_m"] ** 2 / (10.0 * d.fluid.viscosity_pa_s)
            assert row["M_f"] / row["B"] == pytest.approx(ratio, rel=1e-12)


def test_sealed_inertance_lowers_the_corner_against_open_inertance():
    """With sealed ends and fluid inertance the corner of 3layer is 759.1 Hz (it was
    806.8 Hz while only B followed the sealed field)."""
    r = api.respond(_design("3layer", "model.squeeze_film=sealed-ends", "model.radius=lamella_mid"))
    assert r.corner_hz == pytest.approx(759.1, rel=2e-4)  # under lamella_mid, where it was recorded


def test_inertance_radius_follows_gap_mid():
    """``radius: gap_mid`` moves M_f to the gap's mid radius: M_f(gap_mid)/M_f(lamella_mid)
    is the area ratio R_g/R_l over the F ratio (the film's own 1/H is the same)."""
    lam = _design("3layer", "model.radius=lamella_mid")
    gap = dataclasses.replace(lam, model=dataclasses.replace(lam.model, radius="gap_mid"))
    for la, a, b in zip(lam.layers, network_elements(lam).layers(), network_elements(gap).layers()):
        L = lam.length_mm * 1e-3
        R_l, R_g = la.lamella_mid_radius_mm * 1e-3, la.gap_mid_radius_mm * 1e-3
        assert b["R_fluid_m"] == pytest.approx(R_g, rel=1e-12)
        F = lambda R: 1.0 + 4.0 * L**2 / (math.pi**2 * R**2)  # noqa: E731
        assert b["M_f"] / a["M_f"] == pytest.approx((R_g / R_l) / (F(R_g) / F(R_l)), rel=1e-12)
