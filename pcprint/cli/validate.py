"""``pcprint validate SPEC``: the lumped elements against finite-element solutions."""

from __future__ import annotations

import click

from pcprint.cli.common import EXIT_CODES_HELP, guard, info, load_design, spec_options


def _lines(rep: dict) -> list[str]:
    c = rep["core"]
    rows = [
        f"{rep['name']}: continuum check (refine {rep['refine']}; squeeze_film: {rep['model']['squeeze_film']})",
        f"core k_c [Pa/m]  Michell {c['k_c_michell_pa_per_m']:.6g}  FE {c['k_c_fe_pa_per_m']:.6g}  "
        f"FE/Michell {c['fe_over_michell']:.5f}  (+ axial membrane {c['k_c_axial_pa_per_m']:.4g}, lumped only)",
    ]
    if c["k_c_3d_fe_clamped_pa_per_m"] is not None:
        rows.append(f"core k_c 3D FE, clamped to the caps {c['k_c_3d_fe_clamped_pa_per_m']:.6g}  "
                    f"FE/lumped {c['fe_3d_over_lumped']:.4f}  (to use it: --set {c['set_fe_core']}, or --set "
                    "model.elasticity=fe for the FE core and lamellae)")
    rows.append(f"{'layer':>5} {'B lumped':>11} {'B open':>11} {'B sealed':>11} {'B FE':>11} {'FE/lumped':>9} "
                f"{'FE/sealed':>9} {'T/R':>6} {'K_L/A memb.':>11} {'FE clamped':>11} {'FE/lumped':>9} {'FE ss/m+M':>9}")
    for la in rep["layers"]:
        rows.append(
            f"{la['layer']:>5} {la['B_lumped']:>11.5g} {la['B_open_ends']:>11.5g} {la['B_sealed_ends']:>11.5g} "
            f"{la['B_fe']:>11.5g} {la['fe_over_lumped']:>9.4f} {la['fe_over_sealed_ends']:>9.5f} "
            f"{la['T_over_R']:>6.3f} {la['K_L_per_area_membrane_pa_per_m']:>11.5g} "
            f"{la['K_L_per_area_fe_clamped_pa_per_m']:>11.5g} {la['K_L_fe_clamped_over_lumped']:>9.3f} "
            f"{la['K_L_fe_simply_supported_over_membrane_morley']:>9.3f}"
        )
    holes = [la["B_fe_ties_over_plain"] for la in rep["layers"]]
    if any(h is not None for h in holes):
        rows.append("B with the ties as holes / plain film: " + ", ".join("-" if h is None else f"{h:.4f}" for h in holes))
    rows += [f"not checked: {x}" for x in rep["not_checked"]]
    return rows


@click.command("validate", epilog=EXIT_CODES_HELP)
@click.argument("spec_ref", metavar="SPEC")
@click.option("--refine", type=click.IntRange(0, 4), default=1, show_default=True,
              help="Mesh refinement: each step halves the element size.")
@click.option("--json", "json_out", is_flag=True, help="Print the comparison as JSON on stdout.")
@click.option("--ties", "with_ties", is_flag=True,
              help="Also solve each film with the ties as no-flow holes at their real positions (slower).")
@spec_options
@guard
def command(spec_ref, refine, json_out, with_ties, overrides, preset_dirs) -> None:
    """Check SPEC's lumped elements against the continuum by finite elements (scikit-fem:
    pip install "pcprint[fe]"): the core's stiffness against the exact Michell solution and
    as a 3D tube clamped to the caps; each gap's squeeze-film resistance B against the
    open- and sealed-ends closed forms; each lamella's K_L (3D elasticity, clamped to the
    caps, and simply supported) against the membrane form and the Morley bending term.
    Per layer: the lumped value, the continuum value and their ratio. The table goes to
    stderr; --json prints the numbers on stdout."""
    from pcprint.continuum import validate
    from pcprint.io.jsonio import dumps

    rep = validate(load_design(spec_ref, overrides, preset_dirs), refine=refine, ties=with_ties)
    for line in _lines(rep):
        info(line)
    if json_out:
        click.echo(dumps(rep), nl=False)
