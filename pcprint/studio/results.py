"""The results side of the command line on the studio's page: what ``pcprint response``
(``--as-printed``, ``--model whole``, ``--temperature``, ``--samples``, ``--seed``) and
``pcprint slice`` report for the page's current design, through :mod:`pcprint.api` and the
CLI's own summary lines (:mod:`pcprint.io.summaries`).

One source of truth: the page's controls are made from the table the command's click
options are made from (:data:`pcprint.io.response_options.OPTIONS`): their flags, help,
choices, bounds and defaults; a value from the page is read by the same click type the
command's option has (its bounds, its words) before any work. Every other option of both
commands is named with the reason the page has no control for it (:data:`RESPONSE_OFF_PAGE`,
:data:`SLICE_OFF_PAGE`), so a new option of either command fails the studio's tests until
it is placed.
"""

from __future__ import annotations

import json
import math
import threading
from collections import OrderedDict
from typing import Any, Callable

import click
from starlette.routing import Route

from pcprint.errors import SpecError, require

__lazy_modules__ = [
    "pcprint.api", "pcprint.continuum.study", "pcprint.io.drc_formats", "pcprint.io.response_options",
    "pcprint.io.summaries",
]
import pcprint.api as api
import pcprint.continuum.study as continuum_study
import pcprint.io.drc_formats as drc_formats
import pcprint.io.response_options as response_options
import pcprint.io.summaries as summaries

#: the options of ``pcprint response`` the page has no control for, and why
RESPONSE_OFF_PAGE = {
    "spec_refs": "the page's design is the SPEC",
    "overrides": "the page's fields are the --set changes",
    "preset_dirs": "the server's own --preset-dir",
    "command_data_dirs": "the server's own lab data folders (pcprint --data-dir, $PCPRINT_DATA_DIR)",
    "csv_path": "writes a file on this machine (the page's outputs are downloads)",
    "plot_path": "writes a file on this machine (the page draws the plot)",
    "phase": "an option of --plot",
    "json_out": "the JSON report download",
    "fmin_hz": "the page plots the command's default grid",
    "fmax_hz": "the page plots the command's default grid",
    "points": "the page plots the command's default grid",
    "uncertainty": "a spread given by hand: command line only (the page shows the resin's and printer's interval)",
    "quiet": "terminal output",
    "verbose": "terminal output",
}
#: the options of ``pcprint slice`` the page has no control for, and why (the page slices
#: the current design with its own printer, resin and layer height)
SLICE_OFF_PAGE = {
    "spec_ref": "the page's design is the SPEC",
    "overrides": "the page's fields are the --set changes",
    "preset_dirs": "the server's own --preset-dir",
    "command_data_dirs": "the server's own lab data folders (pcprint --data-dir, $PCPRINT_DATA_DIR)",
    "output": "writes layer images on this machine",
    "png_dir": "writes layer images on this machine",
    "printer": "the design's printer field",
    "resin": "the design's resin (its print.resin code picks the working curve)",
    "layer_height_mm": "the design's print.layer_height_mm field (the resin control offers the allowed one)",
    "pixel_mm": "the printer's own slice pixel, the command's default",
    "json_out": "the page shows the report",
    "force": "the page slices whatever the table rules say, as --force does, and states their verdict",
    "quiet": "terminal output",
    "verbose": "terminal output",
}
#: as-printed results kept (each a slice's summary: a few kB)
PRINTED_CACHE = 8


def _click_type(opt: response_options.Option) -> click.ParamType:
    """The click type of the command's option made from ``opt``
    (:func:`pcprint.cli.common.table_option` makes the same)."""
    if opt.kind == "int":
        return click.IntRange(opt.lo, opt.hi)
    if opt.kind == "float":
        return click.FloatRange(opt.lo, opt.hi)
    return click.Choice(opt.choices)


def options() -> dict[str, Any]:
    """``GET /api/response-options``: the page's controls of ``pcprint response``, from the
    table its click options are made from, and whether this build has the whole-part
    model (the ``fe`` extra)."""
    try:
        api.whole_solver()
        # the solve's own finite elements (the fe extra): asked for when it runs, so the page asks first
        require("skfem", "scikit-fem", "fe", "the whole-part continuum solve", file="--model whole")
        whole = {"available": True, "message": None}
    except SpecError as exc:
        whole = {"available": False, "message": "; ".join(f"Error: {line}" for line in exc.lines())}
    return {"options": [o.to_dict() for o in response_options.OPTIONS], "whole": whole}


def read(value: Any, name: str) -> Any:
    """A page value for the option ``name`` of ``pcprint response``, read by the click type
    of the command's option (its bounds and choices, its words); a bool for a number, a
    number with a fraction for an integer, an infinity or NaN is refused, never rounded.
    SpecError (exit 2) names the flag."""
    opt = response_options.OPTION[name]
    if opt.kind == "flag":
        if not isinstance(value, bool):
            raise SpecError(f"{str(value)[:40]!r} is not true or false", file=opt.flag, expected=opt.expected())
        return value
    if isinstance(value, bool) or (opt.kind == "int" and isinstance(value, float) and not value.is_integer()):
        raise SpecError(f"{str(value)[:40]!r} is not {opt.expected()}", file=opt.flag, expected=opt.expected())
    try:
        got = _click_type(opt).convert(value, None, None)
    except (click.BadParameter, OverflowError, ValueError) as exc:
        raise SpecError(str(getattr(exc, "message", exc)).rstrip("."), file=opt.flag, expected=opt.expected()) from None
    if isinstance(got, float) and not math.isfinite(got):
        raise SpecError(f"{str(value)[:40]!r} is not a finite number", file=opt.flag, expected=opt.expected())
    return got


def read_options(body: dict, names: tuple[str, ...]) -> dict[str, Any]:
    """The page's ``options`` of ``pcprint response`` among ``names`` (an empty value: the
    command's default), each read as :func:`read` reads it; an option the request may not
    carry is refused with the ones it may."""
    opts = body.get("options") or {}
    if not isinstance(opts, dict):
        raise SpecError("options must be a mapping", file="options", expected="{name: value}")
    out = {}
    for k, v in opts.items():
        if k not in names:
            raise SpecError(f"unknown option {str(k)[:40]!r}", file="options", expected=", ".join(names))
        if v not in (None, ""):
            out[k] = read(v, k)
    return {n: out.get(n, response_options.OPTION[n].default) for n in names}


class Results:
    """The page's as-printed runs and whole-part solves: one of each at a time (two cores),
    a request superseded by a newer one of its tab dropped before it starts, as-printed
    results kept for a state seen again."""

    def __init__(self, studio, *, cancel_on: Callable, gone: type[Exception]):
        """``studio``: the server's :class:`pcprint.studio.server.Studio`; ``cancel_on(event)``:
        an ``on_stage`` callback that raises ``gone`` once the event is set."""
        self.studio, self.cancel_on, self.gone = studio, cancel_on, gone
        self._printed_lock = threading.Lock()
        self._whole_lock = threading.Lock()
        self._printed: OrderedDict[str, dict] = OrderedDict()

    def printed(self, body: dict, gone: threading.Event | None = None) -> dict[str, Any]:
        """``pcprint slice`` and ``pcprint response --as-printed`` for the page's design: the
        part built, sliced and exposed (the slice's work bounds counted first), each
        cavity's verdict and its printed gap, the as-printed -3 dB point and its shift, its
        95 % interval (``samples``, ``seed``), and the commands' own summary lines. Stops
        at its next stage once ``gone`` is set (the page has left)."""
        opts = read_options(body, ("samples", "seed"))
        design = self.studio.load(body, mesh=True)  # bad input fails here, before the queue
        key = self.studio._key(body) + json.dumps(opts, sort_keys=True)
        stage = self.cancel_on(gone)
        with self._printed_lock:
            if self.studio.superseded(body):
                return {"superseded": True}
            if key in self._printed:
                self._printed.move_to_end(key)
                return self._printed[key]
            run = api.slice_design(design, force=True, on_stage=stage)
            stage("as printed")
            rep: dict[str, Any] = {"name": design.name}
            rep["as_printed"], _ = api.as_printed_response(design, sliced=run.sliced, part=run.made.part)
            stage("as-printed interval")
            rep["as_printed"]["corner_interval"] = api.printed_interval(
                design, rep["as_printed"], part=run.made.part, samples=opts["samples"], seed=opts["seed"])
            out = _printed_answer(run, rep)
            self._printed[key] = out
            while len(self._printed) > PRINTED_CACHE:
                self._printed.popitem(last=False)
        if gone is not None and gone.is_set():
            raise self.gone()
        return out

    def whole(self, body: dict, gone: threading.Event | None = None) -> dict[str, Any]:
        """``pcprint response --model whole [--load L] [--refine N]`` for the page's design:
        refused (exit 2) before any work when this build has no whole-part model or the
        mesh is over the solver's memory bound, as the command refuses it. One solve at a
        time (seconds to a minute); it stops (``{"superseded": true}``, nothing kept) within
        one sparse LU once its client has gone (``gone`` set), a newer solve of its tab
        (``PAGE:whole``) has arrived, or a response of a newer state of its page (``PAGE``):
        a solve the page no longer shows does not hold the cores or the next solve."""
        opts = read_options(body, ("model", "load", "refine"))
        if opts["model"] != "whole":
            raise SpecError(f"{opts['model']!r}", file="--model", expected="whole (the lumped model is the page's curve)")
        api.whole_solver()  # the CLI's refusal when this build has none
        require("skfem", "scikit-fem", "fe", "the whole-part continuum solve", file="--model whole")
        design = self.studio.load(body, mesh=False)
        tab = body.get("tab")
        page = {"tab": f"{tab.removesuffix(':whole')}:response", "seq": body.get("seq")} if isinstance(tab, str) else {}

        def should_stop() -> bool:
            return (gone is not None and gone.is_set()) or self.studio.superseded(body) or self.studio.superseded(page)

        with self._whole_lock:
            if should_stop():
                return {"superseded": True}
            try:
                result = api.respond_whole([design], load=opts["load"], refine=opts["refine"], workers=0,
                                           should_stop=should_stop)["results"][0]
            except continuum_study.Stopped:
                return {"superseded": True}
        return {"whole": json.loads(json.dumps(result.to_dict(), default=float)),
                "line": summaries.whole_line(design.name, result), "options": opts}


def _printed_answer(run, rep: dict) -> dict[str, Any]:
    """The page's answer of an as-printed run: the as-printed report (as ``response --json``
    has it), its lines, and the slice's report with a verdict and printed gap per cavity."""
    report = json.loads(json.dumps(run.to_dict(), default=float))
    a = json.loads(json.dumps(rep["as_printed"], default=float))
    printed_gap = {row["layer"]: row["gap_mm"][1] for row in a.get("layers", [])}
    cavities = [{**c, "verdict": summaries.cavity_verdict(c), "gap_mm_as_printed": printed_gap.get(c["layer"])}
                for c in report["cavities"]]
    check = run.made.findings_check
    return {"name": rep["name"], "as_printed": a, "lines": summaries.as_printed_lines(rep),
            "slice": {"cavities": cavities, "passed": report["design_rules"]["passed"],
                      "lines": drc_formats.finding_lines(check) + summaries.slice_lines(report)}}



def routes(studio, json_endpoint: Callable, *, cancel_on: Callable, gone: type[Exception]) -> list[Route]:
    """The server's routes of the results side: ``GET /api/response-options``, ``POST
    /api/printed`` and ``POST /api/whole`` (``json_endpoint``: the server's wrapper of a
    work function; the two POSTs announce their state and are cancelled when the page leaves)."""
    results = Results(studio, cancel_on=cancel_on, gone=gone)
    return [Route("/api/response-options", json_endpoint(lambda _body: options())),
            Route("/api/printed", json_endpoint(results.printed, announce=True, cancellable=True), methods=["POST"]),
            Route("/api/whole", json_endpoint(results.whole, announce=True, cancellable=True), methods=["POST"])]
