"""The continuum check (docs/model-notes.md): the FE against exact solutions, and
``pcprint validate``. Needs the ``fe`` extra (scikit-fem); skipped without it."""

from __future__ import annotations

import json

import pytest

skfem = pytest.importorskip("skfem")

from pcprint import api  # noqa: E402
from pcprint.continuum import fe, validate  # noqa: E402
from pcprint.physics.elements import sealed_ends_factor, tube_core_stiffness_pa_per_m  # noqa: E402


@pytest.mark.parametrize("b, a", [(4e-3, 1.5e-3), (15e-6, 0.0), (4e-3, 3.6e-3)])
def test_core_fe_agrees_with_michell_to_mesh_accuracy(b, a):
    """The FE's own test: the plane-strain tube (printed), the solid core (biological)
    and a thin tube, against the exact Michell solution; the error falls as h^2."""
    exact = tube_core_stiffness_pa_per_m(b, a, 5.5e6, 0.45)
    e0 = fe.core_stiffness(b, a, 5.5e6, 0.45, refine=0)[0] / exact - 1
    e1 = fe.core_stiffness(b, a, 5.5e6, 0.45, refine=1)[0] / exact - 1
    assert abs(e1) < (4e-3 if a / b > 0.8 else 2e-3)  # the thin tube bends: a harder problem
    assert abs(e1) < abs(e0) / 3  # second order: ~4x per halving


@pytest.mark.parametrize("R", [2e-3, 6.5e-3, 18.5e-3, 60e-3])
def test_squeeze_film_fe_agrees_with_the_sealed_ends_closed_form(R):
    exact = sealed_ends_factor(R, 20e-3, 1e-3, 19e-3)
    assert fe.squeeze_film_factor(R, 20e-3, 1e-3, 19e-3, refine=1)[0] == pytest.approx(exact, rel=2e-4)


def test_validate_reports_every_layer_and_the_core():
    # the paper's radius (lamella_mid), where the film's sealed factor is 1.17 and 1.42; at the
    # default gap_mid it is 1.09 and 1.28 (docs/model-notes.md, Sealed ends)
    rep = validate(api.load("2layer", ["model.radius=lamella_mid"]), refine=0)
    assert [la["layer"] for la in rep["layers"]] == [1, 2]
    for la in rep["layers"]:
        assert la["B_lumped"] == pytest.approx(la["B_open_ends"], rel=1e-12)  # default: open-ends
        assert la["fe_over_sealed_ends"] == pytest.approx(1.0, abs=1e-3)
        assert la["fe_over_lumped"] > 1.1  # the sealed film resists more
        # the thick printed lamellae (T/R 0.1-0.15) are stiffer than the membrane form
        assert la["K_L_fe_clamped_over_lumped"] > 1.5
        assert la["K_L_fe_simply_supported_over_membrane_morley"] > 1.0
    assert rep["core"]["fe_over_michell"] == pytest.approx(1.0, abs=1e-2)
    assert 1.0 < rep["core"]["fe_3d_over_lumped"] < 1.2
    # the printed --set uses it: K_pc = k_c(3D FE) A_c
    path, _, value = rep["core"]["set_fe_core"].partition("=")
    assert path == "model.core.parallel_stiffness_n_per_m"
    k_pc = rep["core"]["k_c_3d_fe_clamped_pa_per_m"] * 2 * 3.141592653589793 * 4e-3 * 20e-3
    assert float(value) == pytest.approx(k_pc, rel=1e-5)
    assert api.load("2layer", overrides=[rep["core"]["set_fe_core"]]).model.core.parallel_stiffness_n_per_m == float(value)
    assert any("ties" in x for x in rep["not_checked"])


def test_validate_cli_json():
    from click.testing import CliRunner

    from pcprint.cli import main

    res = CliRunner().invoke(main, ["validate", "minimal", "--refine", "0", "--json",
                                    "--set", "model.squeeze_film=sealed-ends"])
    assert res.exit_code == 0, res.output
    rep = json.loads(res.stdout)
    assert rep["model"]["squeeze_film"] == "sealed-ends"
    assert rep["layers"][0]["fe_over_lumped"] == pytest.approx(1.0, abs=1e-3)


def test_the_model_never_imports_skfem():
    import subprocess
    import sys

    code = ("import sys; from pcprint import api; api.respond(api.load('3layer')); "
            "import pcprint.cli; print('skfem' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_thin_lamella_fe_tends_to_donnell():
    """The n = 2 elasticity FE, simply supported like Donnell's mode, on a thin wall
    (T/R = 0.01): Donnell's membrane plus bending, E T / (R^2 F^2) + D (lambda^2 + 4)^2 / R^4."""
    import math

    E, nu, R, T, L = 5.5e6, 0.45, 20e-3, 0.2e-3, 20e-3
    lam, F = math.pi * R / L, 1 + 4 * L * L / (math.pi**2 * R * R)
    donnell = E * T / (R * R * F * F) + E * T**3 / (12 * (1 - nu * nu)) * (lam * lam + 4) ** 2 / R**4
    k, _ = fe.lamella_stiffness(R - T / 2, R + T / 2, L, 0.0, L, E, nu, "simply-supported", refine=1)
    assert k == pytest.approx(donnell, rel=1e-2)


def test_long_tube_fe_tends_to_michell():
    """The same FE on the printed core made long (L = 80 b): the plane-strain Michell
    value plus the axial membrane term, converging with the mesh."""
    import math

    E, nu, b, a, L = 5.5e6, 0.45, 4e-3, 1.5e-3, 320e-3
    rm = 0.5 * (a + b)
    exact = tube_core_stiffness_pa_per_m(b, a, E, nu) + E * (b - a) / (rm**2 * (1 + 4 * L * L / (math.pi**2 * rm**2)) ** 2)
    e = [fe.lamella_stiffness(a, b, L, 0.0, L, E, nu, "simply-supported", r, measure="outer")[0] / exact - 1
         for r in (0, 1)]
    assert abs(e[1]) < 1e-2 and abs(e[1]) < abs(e[0])


def test_ties_as_holes_in_the_film():
    """The whole period (periodic by hand, P1): without holes it is the closed form again;
    the printed ties, as no-flow holes at their real positions, lower B by a few 0.1 %."""
    import math

    d = api.load("minimal")
    la = d.layers[0]
    r = la.lamella_mid_radius_mm * 1e-3
    L, z0, z1 = d.length_mm * 1e-3, d.end_cap_mm * 1e-3, (d.length_mm - d.end_cap_mm) * 1e-3
    plain, _ = fe.squeeze_film_factor_with_ties(r, L, z0, z1, [], 0.8e-3, refine=0)
    assert plain == pytest.approx(sealed_ends_factor(r, L, z0, z1), rel=1e-3)
    rep = validate(d, refine=1, ties=True)
    h = rep["layers"][0]["B_fe_ties_over_plain"]
    assert 0.98 < h < 1.0
    ties = [(math.radians(t.angle_deg), t.z_mm * 1e-3) for t in d.tie_positions()]
    assert len(ties) == d.ties.per_ring * d.ties.rings


def test_elasticity_fe_is_the_validated_values_in_the_model():
    """`model.elasticity: fe` puts exactly the continuum check's K_L and core values into the
    network: the corners of docs/model-notes.md's "FE both" column (computed under the paper's
    lamella_mid, named here), and the elements equal `pcprint validate`'s clamped K_L and 3D
    core."""
    from pcprint.physics import network_elements

    for preset, squeeze, corner in (("2layer", "open-ends", 1262.9), ("3layer", "open-ends", 1379.7),
                                    ("3layer", "sealed-ends", 1189.4)):
        d = api.load(preset, [f"model.squeeze_film={squeeze}", "model.elasticity=fe", "model.radius=lamella_mid"],
                     mesh=False)
        r = api.respond(d)
        assert r.corner_hz == pytest.approx(corner, abs=0.06)
        assert r.report_sections()["model"]["elasticity"] == "fe"
    d = api.load("3layer", ["model.elasticity=fe"], mesh=False)
    check = validate(api.load("3layer"), refine=1)
    net = network_elements(d)
    for la, v in zip(net.layers(), check["layers"]):
        assert la["K_L"] == pytest.approx(v["K_L_per_area_fe_clamped_pa_per_m"] * la["A_m2"], rel=1e-9)
    assert net.core()["K_pc"] == pytest.approx(float(check["core"]["set_fe_core"].split("=")[1]), rel=1e-5)
    # the lumped default (gap_mid) is untouched
    assert api.respond(api.load("3layer")).corner_hz == pytest.approx(1631.2, abs=0.06)


def test_validate_says_what_each_difference_does_to_the_corner():
    """The table a reader can decode (named columns with units, a legend) and the -3 dB
    point under each film/elasticity choice, equal to the model run with those --set
    options (the 3-layer preset under the default gap_mid: 1631 Hz open ends, 1543 sealed,
    1650 sealed + FE; under lamella_mid 1270, 1090, 1189)."""
    from click.testing import CliRunner

    from pcprint.cli import main

    res = CliRunner().invoke(main, ["validate", "3layer", "--json"])
    assert res.exit_code == 0, res.stderr
    err = res.stderr.splitlines()
    header = next(ln for ln in err if ln.startswith("layer"))
    assert header.split()[:5] == ["layer", "B", "model", "B", "open"]
    assert any("B [N s/m]" in ln and "K_L/A [Pa/m]" in ln for ln in err)
    assert any(ln.strip().startswith("B model: the model's value (squeeze_film: open-ends)") for ln in err)
    assert any(ln.strip().startswith("wall/R:") for ln in err)
    rep = json.loads(res.stdout)
    by = {c["model"]: c for c in rep["corner_effect"]}
    for label, sets in [("open-ends film, lumped elasticity", []),
                        ("sealed-ends film, lumped elasticity", ["model.squeeze_film=sealed-ends"]),
                        ("sealed-ends film, FE elasticity", ["model.squeeze_film=sealed-ends", "model.elasticity=fe"])]:
        expected = api.respond(api.load("3layer", sets, mesh=False)).corner_hz
        assert by[label]["corner_hz"] == pytest.approx(expected, rel=1e-9)
        assert by[label]["differs"] == sets
    assert [round(by[k]["corner_hz"]) for k in ("open-ends film, lumped elasticity",
                                                 "sealed-ends film, lumped elasticity",
                                                 "sealed-ends film, FE elasticity")] == [1631, 1543, 1650]
    assert by["sealed-ends film, lumped elasticity"]["change_pct"] == pytest.approx(100 * (1543.46 / 1631.22 - 1), abs=0.1)
    line = next(ln for ln in err if ln.strip().startswith("sealed-ends film, lumped elasticity"))
    assert "-5.4 %  --set model.squeeze_film=sealed-ends" in line
