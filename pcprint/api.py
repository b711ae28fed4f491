"""The whole chain as functions returning result objects: no printing, no files.

Data flows one way::

    spec (YAML) -> Design -> geometry (Part) -> checks (findings) -> physics (response) -> outputs

Heavy modules are imported inside the functions that use them, so that a command
pays only for what it runs (``import trimesh`` alone costs more than a build).
"""

from __future__ import annotations

from typing import Any, Sequence

from pcprint.design import Design


def load(spec_ref: str, overrides: Sequence[str] = (), preset_dirs: Sequence[str] = (), *,
         mesh: bool = True) -> Design:
    """A spec file path or preset name (plus ``path=value`` overrides) -> Design.

    ``mesh=False`` for work that builds no mesh (the frequency model): the tessellation
    feasibility rules are skipped, so a physics-only design (0.1 um walls) loads.
    Raises :class:`pcprint.errors.SpecError` (exit 2) on bad input."""
    from pcprint import spec

    return spec.load_design(spec_ref, overrides=overrides, preset_dirs=preset_dirs, mesh=mesh)


def build(design: Design, *, verify: bool = True):
    """Design -> :class:`pcprint.geometry.Part` (manifold solid + its measurements).

    Raises SpecError (exit 2) for geometry that cannot exist or exceeds the mesh
    budget, GeometryError (exit 3) when the built solid fails verification. With
    ``verify=False`` the part is returned unverified: the design-rule check measures it
    itself and reports each defect as a finding (``pcprint check``), rather than stopping
    at the first one."""
    from pcprint import geometry

    part = geometry.build_part(design)
    if verify:
        geometry.verify_part(design, part)
    return part


def check(design: Design, part=None):
    """Design-rule check on the spec and, when ``part`` is given, on its mesh."""
    from pcprint import checks

    return checks.run_checks(design, part=part)


def respond(design: Design, freq_hz=None):
    """Frequency response of the design's lumped network (docs/model.md)."""
    from pcprint import physics

    return physics.respond(design, freq_hz=freq_hz)


#: output file types: extension -> format name
MESH_FORMATS = {".stl": "STL", ".3mf": "3MF"}


def mesh_file(part, ext: str, *, fluid: bool = False) -> bytes:
    """The bytes of the part (or, with ``fluid``, of its trapped fluid as solids) in the
    format of ``ext`` (``.stl`` or ``.3mf``), verified as a client reads them.

    The bytes are parsed back (STL as float32, 3MF from its decimal text), welded by exact
    position and checked like the kernel's mesh: a closed oriented 2-manifold with no
    degenerate facets or coincident vertices, one body (none for the fluid) and one sealed
    cavity per layer, genus and volumes within the bound. Raises GeometryError (exit 3)
    when they fail: such bytes must never reach a file."""
    from pcprint.geometry.verify import verify_written

    design = part.design
    vertices, faces = part.fluid_arrays() if fluid else part.mesh_arrays()
    if ext == ".stl":
        from pcprint.io.stl import read_stl, stl_bytes

        data = stl_bytes(vertices, faces)
        read_back = read_stl(data)
    elif ext == ".3mf":
        from pcprint.io.threemf import read_mesh, threemf_bytes

        name = f"{design.name}-fluid" if fluid else design.name
        data = threemf_bytes(vertices, faces, name=name, description=design.description, spec=dict(design.spec))
        read_back = read_mesh(data)
    else:
        raise ValueError(f"unsupported mesh format {ext!r} (expected one of {', '.join(MESH_FORMATS)})")
    what = f"the {'fluid ' if fluid else ''}{MESH_FORMATS[ext]} as read back from its bytes"
    verify_written(design, *read_back, fluid=fluid, what=what)
    return data


def report(design: Design, *, part=None, response=None, check_result=None) -> dict[str, Any]:
    """The JSON report (stable keys) for whatever stages were run."""
    from pcprint.io.report import build_report

    return build_report(design, part=part, response=response, check_result=check_result)
