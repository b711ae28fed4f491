"""Shared fixtures. ``make_design`` builds a Design in Python (no YAML), with the
paper's printed-design values as defaults, so geometry/physics/check tests do not
depend on the spec loader."""

from __future__ import annotations

import pytest

from pcprint.design import Design, Fluid, Material, MeshSettings, TieLayout, make_layers


def make_design(
    n_layers: int = 3,
    gap_mm: float | list[float] = 2.0,
    wall_mm: float | list[float] = 1.0,
    *,
    core_radius_mm: float = 4.0,
    bore_diameter_mm: float = 3.0,
    length_mm: float = 20.0,
    end_cap_mm: float = 1.0,
    ties: TieLayout | None = TieLayout(per_ring=8, rings=3, diameter_mm=0.8),
    matrix_modulus_pa: float | None = None,
    chord_tolerance_mm: float = 0.005,
    name: str = "test",
    **kw,
) -> Design:
    gaps = gap_mm if isinstance(gap_mm, list) else [gap_mm] * n_layers
    walls = wall_mm if isinstance(wall_mm, list) else [wall_mm] * n_layers
    return Design(
        name=name,
        length_mm=length_mm,
        end_cap_mm=end_cap_mm,
        core_radius_mm=core_radius_mm,
        bore_diameter_mm=bore_diameter_mm,
        layers=make_layers(core_radius_mm, list(zip(gaps, walls))),
        lamella=Material(modulus_pa=5.5e6, density_kg_m3=1150.0, poisson_ratio=0.45),
        fluid=Fluid(viscosity_pa_s=4.5, density_kg_m3=1100.0),
        ties=ties,
        matrix_modulus_pa=matrix_modulus_pa,
        mesh=MeshSettings(chord_tolerance_mm=chord_tolerance_mm),
        **kw,
    )


@pytest.fixture
def design_factory():
    return make_design


def paper_spec(tmp_path, preset: str) -> str:
    """The preset as a spec file in ``tmp_path`` under the paper's radius convention
    (``model.radius: lamella_mid``, the default before ``gap_mid``), for the tests whose
    targets, ranges and bounds were measured under it; its path."""
    from pathlib import Path

    text = (Path(__file__).resolve().parents[1] / "presets" / f"{preset}.yaml").read_text(encoding="utf-8")
    path = tmp_path / f"{preset}-lamella-mid.yaml"
    path.write_text(text + "\nmodel:\n  radius: lamella_mid\n", encoding="utf-8")
    return str(path)


def cli_in(cwd, *args):
    """Run ``pcprint ARGS...`` in-process (click's CliRunner) with ``cwd`` as the working folder."""
    import os

    from click.testing import CliRunner

    from pcprint.cli import main

    old = os.getcwd()
    os.chdir(cwd)
    try:
        return CliRunner().invoke(main, list(args), prog_name="pcprint")
    finally:
        os.chdir(old)


_BUILT: dict[int, object] = {}


@pytest.fixture(scope="session")
def built_part():
    """``built_part(n)``: the built, verified part of ``make_design(n)`` (the paper's
    printed values), built once per test session and shared: a test that only reads a part
    (its mesh, its files, its report) takes it from here instead of building its own. A
    Part is not changed by reading it (its mesh and facts are caches of the same solid)."""
    from pcprint import api

    def get(n_layers: int):
        if n_layers not in _BUILT:
            _BUILT[n_layers] = api.build(make_design(n_layers))
        return _BUILT[n_layers]

    return get


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(config, items):
    """Under pytest-xdist's ``--dist loadgroup`` (the default run's, pyproject.toml), the
    tests of a module that use a module-scoped fixture (a design search, a built set of
    files, a server) go to one worker, so the fixture is made once, not once per worker;
    every other test goes to whichever worker is free. A test's own ``xdist_group`` mark
    wins. (First, before xdist reads the marks; ``loadgroup`` is xdist's own flag on a worker.)"""
    if not getattr(config.option, "loadgroup", False):
        return
    for item in items:
        if item.get_closest_marker("xdist_group") is not None:
            continue
        defs = getattr(item, "_fixtureinfo", None)
        scopes = {d.scope for name in getattr(defs, "names_closure", ())
                  for d in (defs.name2fixturedefs.get(name) or ())}
        if "module" in scopes:
            item.add_marker(pytest.mark.xdist_group(item.nodeid.split("::", 1)[0].rsplit("/", 1)[-1]))
