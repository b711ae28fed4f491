"""The candidate loop of inverse design: the search's candidates, best first, each written
as a spec, loaded back, made (build, mesh rules, response) and judged (the trust region's
finite-element check, the slice when asked) until one passes; the winner gets its
corner's interval.

The steps that live above this room (the spec writer in :mod:`pcprint.io`, the make chain
and the slicer behind :mod:`pcprint.api`, the interval in :mod:`pcprint.calibrate`) are
handed down as :class:`Steps` (a kernel never reaches up): :func:`pcprint.api.design`
passes its own."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any, Callable

from pcprint.design import Design
from pcprint.inverse.request import DesignRequest
from pcprint.inverse.solve import SearchResult
from pcprint.inverse.target import TargetError

from pcprint.spec import loader


@dataclass(frozen=True)
class Steps:
    """What the loop calls for each candidate: ``header(result, cand, binding, at_end, *,
    source_path, command, margins)`` and ``spec_text(source_text, source_path, design, values,
    frees, *, overrides, header, name, description)`` write it, ``parse(text, filename)``
    loads it back, ``make(design)`` builds and checks it (a ``MakeResult``),
    ``trust(design, corner_hz)`` is its trust verdict, ``as_printed(design, part)`` slices it,
    ``interval(design, corner_hz)`` is its corner's 95 % interval and
    ``printed_interval(design, as_printed, part)`` the printed part's (centred on it, with
    the exposure constants), used when the search targets the printed part."""

    header: Callable[..., list[str]]
    spec_text: Callable[..., str]
    parse: Callable[[str, str], Design]
    make: Callable[[Design], Any]
    trust: Callable[[Design, float], dict[str, Any]]
    as_printed: Callable[[Design, Any], dict[str, Any]]
    interval: Callable[[Design, float], dict[str, Any]]
    printed_interval: Callable[[Design, dict[str, Any], Any], dict[str, Any]] | None = None


@dataclass
class Verified:
    """The winner of :func:`verify_candidates` and what was refused before it."""

    candidate: Any
    text: str
    design: Design
    made: Any
    binding: list[str]
    at_range_end: list[str]
    margins: list[dict[str, Any]]
    trust: dict[str, Any]
    corner_interval: dict[str, Any] | None
    as_printed: dict[str, Any] | None = None
    rejected_by_mesh: list[dict[str, Any]] = field(default_factory=list)
    rejected_by_trust: list[dict[str, Any]] = field(default_factory=list)


def _refused_rules(made, allow_warnings: bool) -> list[str]:
    return sorted({f.rule_id for f in made.findings_check.findings
                   if f.severity == "error" or (f.severity == "warning" and not allow_warnings)})


def written_candidate(result: SearchResult, cand, req: DesignRequest, source: tuple[str, str], steps: Steps,
                      printed: dict[str, Any] | None = None, limits: tuple | None = None):
    """The candidate as the spec text ``pcprint design`` writes, loaded back (and checked to
    be the design searched): ``(text, design, binding, at_end, margins)``; ``printed`` (its
    full slice) goes into the header; ``limits`` (binding, at_end, margins) of an earlier
    call for the same candidate are not worked out again."""
    source_path, source_text = source
    name = loader.default_name(req.output)
    cand_design = result.space.design(cand.row, name=name)
    if limits is None:
        binding = result.binding(cand)
        # (a free resin is a choice among names, not a range: none of them is an end)
        at_end = [f.path for f, j in zip(result.space.frees, cand.row)
                  if f.size > 1 and not f.names and j in (0, f.size - 1)]
        margins = result.rules.margins(cand.row, binding)
    else:
        binding, at_end, margins = limits
    header = steps.header(result, cand, binding, at_end, source_path=req.from_spec, command=req.command,
                          margins=margins, printed=printed)
    about = f"Designed by pcprint design for {result.target.describe()} (from {req.from_spec})"
    text = steps.spec_text(source_text, source_path, cand_design, cand.values, result.space.frees,
                           overrides=req.all_overrides, header=header, name=name, description=about)
    cand_design = dataclasses.replace(cand_design, description=about)
    written = steps.parse(text, req.output)
    if written != cand_design:
        raise RuntimeError(f"the written spec is not the design searched (candidate {cand.values})")
    return text, written, binding, at_end, margins


def verify_candidates(result: SearchResult, req: DesignRequest, *, source: tuple[str, str], steps: Steps,
                      stage: Callable[[str], None] = lambda _name: None) -> Verified:
    """The first of ``result.candidates`` (best first) that passes every rule on its built
    mesh, the trust region's finite-element check (``req.trust == "inside"``) and, with
    ``req.as_printed``, keeps every cavity open when sliced. Raises :class:`TargetError`
    (exit 1) when every candidate is refused, naming the rules that refused them."""
    minimize = req.minimize
    rejected: list[dict[str, Any]] = []
    untrusted: list[dict[str, Any]] = []
    for cand in result.candidates:
        stage("write spec")
        text, written, binding, at_end, margins = written_candidate(result, cand, req, source, steps)
        stage("make")
        made = steps.make(written)
        warnings = made.findings_check.warnings if made.stopped_at is None and not req.allow_warnings else ()
        if made.stopped_at is not None or warnings:
            rejected.append({"values": cand.to_dict(minimize)["values"], "rules": _refused_rules(made, req.allow_warnings)})
            continue
        stage("trust")
        # the winner's trust verdict with the finite-element core when the extra is installed
        verdict = steps.trust(written, made.response.corner_hz)
        if req.trust == "inside" and verdict["verdict"] == "outside":
            # the search filters on the cheap checks; the finite-element one (when the
            # extra is installed) is run on the winner only: outside, the next candidate
            untrusted.append({"values": cand.to_dict(minimize)["values"],
                              "rules": [f"trust:{k}" for k in verdict["failed"]]})
            continue
        printed = None
        if req.as_printed or req.geometry == "printed":
            # the part as printed (docs/printing.md section 7), after the cheaper checks: a
            # winner whose cavity cures shut is refused like a mesh-rule failure. Searched on
            # the printed part, this is the check of the search's closed form (section 9)
            stage("as printed")
            printed = steps.as_printed(written, made.part)
            if printed["corner_hz"] is None:
                rejected.append({"values": cand.to_dict(minimize)["values"], "rules": ["slice.cavity_open"]})
                continue
            printed["geometry"] = req.geometry
            if req.geometry == "printed" and cand.corner_hz:
                printed["fast_corner_hz"] = cand.corner_hz
                printed["fast_vs_slice_pct"] = 100.0 * (cand.corner_hz / printed["corner_hz"] - 1.0)
            text = written_candidate(result, cand, req, source, steps, printed, limits=(binding, at_end, margins))[0]
        if req.geometry == "printed" and printed is not None and steps.printed_interval is not None:
            # the target is the printed part: so is the interval the summary states
            interval = steps.printed_interval(written, printed, made.part)
        else:
            interval = steps.interval(written, made.response.corner_hz)
        return Verified(cand, text, written, made, binding, at_end, margins, verdict, interval, printed,
                        rejected, untrusted)
    raise TargetError(f"every candidate on target was refused by the mesh rules or the trust region's "
                      f"finite-element check "
                      f"({'; '.join(', '.join(r['rules']) for r in rejected + untrusted)})")
