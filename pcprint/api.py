"""The whole chain as functions returning result objects: no printing, no files.

Data flows one way::

    spec (YAML) -> Design -> geometry (Part) -> checks (findings) -> physics (response) -> outputs

Heavy modules are imported inside the functions that use them, so that a command
pays only for what it runs (``import trimesh`` alone costs more than a build).
"""

from __future__ import annotations

from typing import Any, Sequence

from pcprint.design import Design


def load(spec_ref: str, overrides: Sequence[str] = (), preset_dirs: Sequence[str] = ()) -> Design:
    """A spec file path or preset name (plus ``path=value`` overrides) -> Design.

    Raises :class:`pcprint.errors.SpecError` (exit 2) on bad input."""
    from pcprint import spec

    return spec.load_design(spec_ref, overrides=overrides, preset_dirs=preset_dirs)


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
    """Frequency response of the design's lumped network (model.md)."""
    from pcprint import physics

    return physics.respond(design, freq_hz=freq_hz)


def report(design: Design, *, part=None, response=None, check_result=None) -> dict[str, Any]:
    """The JSON report (stable keys) for whatever stages were run."""
    from pcprint.io.report import build_report

    return build_report(design, part=part, response=response, check_result=check_result)
