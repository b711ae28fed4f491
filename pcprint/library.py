"""The preset library as data: one summary row per preset, for browsing.

A summary is cheap on purpose - no mesh: the fluid volume is the exact analytic one
(:func:`pcprint.geometry.analytic.fluid_summary`), the rules are the design-rule check
on the spec only (``run_checks(design, part=None)``), and the -3 dB point comes from
the frequency model. The mesh-based numbers are what ``pcprint build`` reports.

Preset lookup (built-in folder, ``--preset-dir``, ``$PCPRINT_PRESET_PATH``, shadowing)
belongs to :mod:`pcprint.spec.presets`; this module only summarises what it finds.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Sequence

from pcprint.design import Design
from pcprint.errors import PcprintError, SpecError

__lazy_modules__ = ["pcprint.geometry.analytic", "pcprint.api", "pcprint.spec.presets"]
import pcprint.geometry.analytic as analytic
import pcprint.api as api
import pcprint.spec.presets as presets

#: Keys of every summary row (``presets list --json``), in display order.
SUMMARY_KEYS = (
    "name",
    "design_name",
    "title",
    "layers",
    "outer_diameter_mm",
    "length_mm",
    "size",
    "fluid_ml",
    "corner_hz",
    "trust",
    "rules",
    "rule_errors",
    "rule_warnings",
    "failed_rules",
    "tags",
    "description",
    "source",
    "path",
    "error",
)


def _fmt(v: float) -> str:
    return f"{float(f'{v:.4g}'):g}"


def size_text(design: Design) -> str:
    """``outer diameter x length`` in mm, e.g. ``26 x 20 mm``."""
    return f"{_fmt(2.0 * design.outer_radius_mm)} x {_fmt(design.length_mm)} mm"


def design_summary(
    design: Design, path: str | os.PathLike | None = None, *, name: str | None = None
) -> dict[str, Any]:
    """The summary row of one design (see :data:`SUMMARY_KEYS`).

    ``name`` is the name the row is listed under (for a preset: its file stem, the name
    you type); default the design's own ``name``, which is always ``design_name``."""
    meta = dict(design.meta or {})
    fluid = analytic.fluid_summary(design, None)  # analytic: no mesh
    made = api.make(design, mesh=False, force=True)  # spec rules and the response: no mesh
    response, checked = made.response, made.spec_check
    tags = meta.get("tags") or []
    return {
        "name": design.name if name is None else name,
        "design_name": design.name,
        "title": str(meta.get("title", "")),
        "layers": len(design.layers),
        "outer_diameter_mm": 2.0 * design.outer_radius_mm,
        "length_mm": design.length_mm,
        "size": size_text(design),
        "fluid_ml": fluid["total_ml"],
        "corner_hz": response.corner_hz,
        # the -3 dB point's standing: the model's trust region verdict (pcprint response's)
        "trust": {"verdict": made.report["trust"]["verdict"], "failed": list(made.report["trust"]["failed"])},
        "rules": "pass" if checked.passed else "fail",
        "rule_errors": len(checked.errors),
        "rule_warnings": len(checked.warnings),
        "failed_rules": sorted({f.rule_id for f in checked.errors}),
        "tags": [str(t) for t in tags],
        "description": str(meta.get("description", design.description or "")),
        "source": str(meta.get("source", "")),
        "path": str(path if path is not None else (design.source or "")),
        "error": None,
    }


def error_summary(path: str | os.PathLike, exc: Exception) -> dict[str, Any]:
    """The summary row of a preset file that does not load: ``rules`` is ``"error"``,
    ``error`` its one-line message, the numbers are None."""
    one_line = exc.one_line() if hasattr(exc, "one_line") else " ".join(str(exc).split())
    row: dict[str, Any] = {k: None for k in SUMMARY_KEYS}
    row.update(
        name=Path(path).stem,
        design_name=None,
        title="",
        rules="error",
        failed_rules=[],
        tags=[],
        description="",
        source="",
        path=str(path),
        error=one_line,
    )
    return row


def preset_summary(path_or_name: str | os.PathLike, preset_dirs: Sequence[str] = ()) -> dict[str, Any]:
    """Summary of one preset, given its name (looked up) or a spec file path.

    The row's ``name`` is the preset name - the file stem, what ``pcprint build NAME``
    looks up - even when the spec's own ``name:`` differs (that is ``design_name``).
    Raises :class:`pcprint.errors.SpecError` (exit 2) for an unknown name or bad spec."""
    design = api.load(str(path_or_name), preset_dirs=tuple(preset_dirs))
    stem = Path(design.source).stem if design.source else design.name
    return design_summary(design, path=design.source, name=stem)


def list_presets(preset_dirs: Sequence[str] = (), *, broken: str = "raise") -> list[dict[str, Any]]:
    """One summary per visible preset, sorted by name (a preset in an extra folder
    shadows a built-in one of the same name: only the visible one is listed).

    A preset file that does not load (a :class:`pcprint.errors.PcprintError`) raises
    (``broken="raise"``), or becomes an :func:`error_summary` row (``broken="row"``) so
    that one bad file in a preset folder does not hide the others."""
    if broken not in ("raise", "row"):
        raise ValueError(f"broken must be 'raise' or 'row', not {broken!r}")
    rows = []
    for p in presets.list_preset_paths(tuple(preset_dirs)):
        try:
            rows.append(preset_summary(str(p), preset_dirs))
        except PcprintError as exc:
            if broken == "raise":
                raise
            rows.append(error_summary(p, exc))
    rows.sort(key=lambda r: r["name"])
    return rows


def preset_path(name: str, preset_dirs: Sequence[str] = ()) -> Path:
    """The file a preset name resolves to (exit 2 with a did-you-mean when unknown)."""
    found = presets.find_preset(name, tuple(preset_dirs))
    if found is None:  # the loader's own did-you-mean
        raise SpecError("not a preset", file=name, expected=presets.preset_hint(name, tuple(preset_dirs)))
    return Path(found)
