"""Check several specs in one run (what ``pcprint check SPEC...`` does), without printing.

Each spec is loaded, optionally built (for the mesh rules; nothing is written) and
checked. A spec that cannot be loaded or built is recorded with its error and exit
code, and the others are still checked. The overall exit code is the worst one:
0 clean < 1 rule errors < 2 bad input < 3 could not finish < 4 internal error.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Sequence

from pcprint.errors import EXIT_INTERNAL, PcprintError, SpecError, internal_error_line


@dataclass(frozen=True)
class SpecCheck:
    """The outcome for one SPEC argument: a CheckResult, or the error that stopped it."""

    spec: str  # the argument as given (file path or preset name)
    file: str | None  # the file shown in messages (relative to the working folder if inside it)
    name: str | None
    result: object | None  # CheckResult
    error: PcprintError | None
    exit_code: int


def display_path(path: str | None) -> str | None:
    """``path`` relative to the working folder when it lies inside it (as CI annotations
    want), else unchanged."""
    if not path:
        return path
    try:
        rel = os.path.relpath(path)
    except ValueError:  # another drive (Windows)
        return path
    return path if rel.startswith("..") else rel


def check_one(
    spec_ref: str,
    *,
    overrides: Sequence[str] = (),
    preset_dirs: Sequence[str] = (),
    printer: str | None = None,
    mesh: bool = True,
    warnings_as_errors: bool = False,
) -> SpecCheck:
    from pcprint import api
    from pcprint.checks import run_checks

    design = None
    try:
        design = api.load(spec_ref, overrides=overrides, preset_dirs=preset_dirs)
        # unverified: a defective solid is reported as mesh-rule findings (exit 1, with
        # where), not as the build's stop at the first failed stage (exit 3)
        part = api.build(design, verify=False) if mesh else None
        result = run_checks(design, part=part, printer=printer)
    except PcprintError as exc:
        file = display_path(getattr(exc, "file", None) or (design.source if design else None)) or spec_ref
        return SpecCheck(spec_ref, file, design.name if design else None, None, exc, exc.exit_code)
    except Exception as exc:  # never a traceback; this file could not be finished
        if os.environ.get("PCPRINT_DEBUG"):
            raise
        err = PcprintError(internal_error_line(exc))
        file = display_path(design.source if design else None) or spec_ref
        return SpecCheck(spec_ref, file, design.name if design else None, None, err, EXIT_INTERNAL)
    if warnings_as_errors:
        result = result.as_strict()
    return SpecCheck(spec_ref, display_path(design.source) or spec_ref, design.name, result, None, result.exit_code)


def check_many(spec_refs: Sequence[str], **kw) -> list[SpecCheck]:
    """Check every spec, in the order given."""
    return [check_one(ref, **kw) for ref in spec_refs]


def worst_exit_code(checks: Sequence[SpecCheck]) -> int:
    return max((c.exit_code for c in checks), default=0)


def error_fields(err: PcprintError) -> dict:
    """The parts of an error a report needs (file/line/col/path when it is a SpecError)."""
    out = {
        "message": err.one_line(),
        "detail": err.one_line(),  # the message without its FILE:LINE:COL prefix
        "exit_code": err.exit_code,
        "file": None,
        "line": None,
        "col": None,
        "path": None,
    }
    if isinstance(err, SpecError):
        detail = (f"{err.path}: " if err.path else "") + err.message + (f" ({err.expected})" if err.expected else "")
        out.update(
            file=display_path(err.file), line=err.line, col=err.col, path=err.path, detail=" ".join(detail.split())
        )
    return out
