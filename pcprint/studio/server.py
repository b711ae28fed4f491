"""The studio's HTTP server: a Starlette app whose endpoints call :mod:`pcprint.api` - the
same functions, and so the same validation and the same bytes, as the CLI.

Starlette (with uvicorn) is a small, well-kept ASGI toolkit: routing, static files and
streaming bodies, nothing the page does not use; run in a thread pool, the API's
synchronous work never blocks the event loop, so a slow build does not stall the next
response update.

Safety of a server on the user's machine:

* the Host header must name the address the server listens on (an IP literal,
  ``localhost`` or the ``--host`` given): a page of another site that re-points its own
  DNS name at 127.0.0.1 (DNS rebinding) is refused;
* state-changing requests (POST) whose ``Origin`` is not this server, or that a browser
  marks ``Sec-Fetch-Site: cross-site``, are refused (cross-site request forgery);
* request bodies above :data:`MAX_BODY_BYTES` are refused (413), before they are read;
* designs are named, never given as paths: a name is letters, digits, ``-`` and ``_``,
  and the file it names must resolve inside ``--designs DIR``;
* every spec from the page goes through ``api.load``/``api.parse`` (the CLI's validation:
  size and work limits included) before anything is built;
* any error becomes a JSON ``{"error": [one line per problem], "exit_code": N}``; the
  server keeps running.
"""

from __future__ import annotations

import asyncio
import copy
import dataclasses
import errno
import hashlib
import io
import ipaddress
import json
import math
import os
import re
import tempfile
import threading
import unicodedata
import zipfile
from collections import OrderedDict
from importlib import resources
from pathlib import Path
from typing import Any, Sequence

import click
from starlette.applications import Starlette
from starlette.concurrency import run_in_threadpool
from starlette.requests import Request
from starlette.responses import FileResponse, JSONResponse as StarletteJSON, Response
from starlette.routing import Mount, Route
from starlette.staticfiles import StaticFiles

from pcprint.errors import DataError, DataErrors, EXIT_INPUT, EXIT_INTERNAL, PcprintError, SpecError, error_lines, internal_error_line
from pcprint.lazy import load_pending

from pcprint.io import atomic
from pcprint.io import jsonio
from pcprint.io import summaries
from pcprint.studio import spec_text as studio_spec_text

__lazy_modules__ = [
    "pcprint.api", "pcprint.io.calibrated", "pcprint.checks", "pcprint.io.drc_formats", "pcprint.inverse",
    "pcprint.inverse.request", "pcprint.library", "pcprint.spec.loader", "pcprint.io.measurements",
    "pcprint.spec", "pcprint.physics.trust", "pcprint.io.plots", "pcprint.io.section", "pcprint.spec.presets",
    "pcprint.studio.results", "pcprint.calibrate.uncertainty",
]
import pcprint.api as api
import pcprint.io.calibrated as calibrated
import pcprint.checks as checks
import pcprint.io.drc_formats as drc_formats
import pcprint.inverse as inverse
import pcprint.inverse.request as design_request
import pcprint.library as library
import pcprint.spec.loader as loader
import pcprint.io.measurements as measurements
import pcprint.spec as pcprint_spec
import pcprint.physics.trust as physics_trust
import pcprint.io.plots as plots
import pcprint.io.section as io_section
import pcprint.spec.presets as spec_presets
import pcprint.studio.results as studio_results
import pcprint.calibrate.uncertainty as uncertainty

#: the largest request body accepted (a spec is a few kB; the page never sends more than
#: a spec and its changes): 1 MiB
MAX_BODY_BYTES = 1 << 20
#: a saved design's name: the file ``DIR/NAME.yaml`` (no dots, no separators: no way out of DIR)
DESIGN_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_-]{0,63}")
#: the most ``path=value`` changes one request may carry
MAX_OVERRIDES = 500
#: builds kept for downloads (each holds a part and its meshes' bytes)
BUILD_CACHE = 4
#: download kinds: name -> (file suffix, media type)
DOWNLOADS = {"stl": (".stl", "model/stl"), "3mf": (".3mf", "model/3mf"),
             "json": (".json", "application/json"), "yaml": (".yaml", "application/yaml"),
             "spec-json": (".spec.json", "application/json")}
#: seconds a client has to send the body it declared (one that never sends it is answered 408)
BODY_TIMEOUT_S = 10.0
#: the most digits of an integer in a request (a seed is at most 10; Python refuses 4300)
MAX_INT_DIGITS = 40
#: a file name's most bytes (the usual file system limit)
MAX_FILE_NAME_BYTES = 255
#: a fixed time for the batch zip's entries, so the same designs give the same zip bytes
ZIP_TIME = (1980, 1, 1, 0, 0, 0)

STATIC = resources.files("pcprint.studio") / "static"


class Refused(Exception):
    """A request the server will not serve: ``status`` and one line."""

    def __init__(self, status: int, message: str):
        super().__init__(message)
        self.status = status


class Gone(Exception):
    """The client of a long request has gone: its work stops at the next stage."""


def cancel_on(gone: threading.Event | None):
    """An ``on_stage`` callback that stops the work (raises :class:`Gone`) once ``gone`` is set."""
    def stage(_name: str) -> None:
        if gone is not None and gone.is_set():
            raise Gone()

    return stage


class Exists(Refused):
    """A save that would replace a saved design without ``overwrite`` (the page asks first)."""

    def __init__(self, message: str):
        super().__init__(409, message)


def allowed_host(host_header: str, bound_host: str, port: int) -> bool:
    """Whether a request's Host names this server: ``NAME:PORT`` with PORT the bound port and
    NAME an IP literal, ``localhost`` or the ``--host`` value itself. Any other name may be
    a rebinding attacker's domain now resolving to this machine."""
    name, sep, p = host_header.rpartition(":")
    if not sep or p != str(port):
        return False
    name = name.strip("[]").lower()
    if name in ("localhost", bound_host.lower()):
        return True
    try:
        ipaddress.ip_address(name)
    except ValueError:
        return False
    return True


class Guard:
    """ASGI middleware: the Host, Origin and body-size checks of the module docstring."""

    def __init__(self, app, *, host: str, port: int):
        self.app, self.host, self.port = app, host, port

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        headers = {k.decode("latin-1").lower(): v.decode("latin-1") for k, v in scope["headers"]}
        problem = self._problem(scope["method"], headers)
        if problem is not None:
            status, message = problem
            return await JSONResponse({"error": [message], "exit_code": EXIT_INPUT}, status)(scope, receive, send)
        seen = 0

        async def limited():
            nonlocal seen
            msg = await receive()
            if msg["type"] == "http.request":
                seen += len(msg.get("body", b""))
                if seen > MAX_BODY_BYTES:
                    raise Refused(413, f"request body over {MAX_BODY_BYTES} bytes")
            return msg

        await self.app(scope, limited, send)

    def _problem(self, method: str, headers: dict[str, str]) -> tuple[int, str] | None:
        host = headers.get("host", "")
        if not allowed_host(host, self.host, self.port):
            return 421, f"refused: Host {host!r} is not this server (it listens on {self.host}:{self.port})"
        if method not in ("GET", "HEAD", "OPTIONS"):
            origin = headers.get("origin")
            if origin is not None and origin != f"http://{host}":
                return 403, f"refused: a request from {origin!r}, another site"
            if headers.get("sec-fetch-site") == "cross-site":
                return 403, "refused: a cross-site request"
        length = headers.get("content-length")
        if length is not None and (not length.isdigit() or int(length) > MAX_BODY_BYTES):
            return 413, f"refused: request body over {MAX_BODY_BYTES} bytes"
        return None


class JSONResponse(StarletteJSON):
    """Starlette's JSON response, written as ASCII: a message that quotes a request's
    text (a lone surrogate included, which has no UTF-8) is always sent."""

    def render(self, content: Any) -> bytes:
        return json.dumps(content, ensure_ascii=True, allow_nan=False, indent=None, separators=(",", ":")).encode("ascii")


def file_name(name: Any, default: str, field: str) -> str:
    """The base name of a file the page sends (a dropped CSV, an imported spec): what the
    messages name it by and, for a CSV, what it is written as in a private folder. Refused
    (exit 2) unless it is a name a file can have: not ``.`` or ``..``, no control
    character or lone surrogate, at most :data:`MAX_FILE_NAME_BYTES` bytes."""
    if name is None or name == "":
        return default
    if not isinstance(name, str):
        raise DataError(f"{str(name)[:40]!r} is not a string", file=field, expected="a file name")
    base = os.path.basename(name.replace("\\", "/"))
    if not base:
        return default
    bad = [c for c in base if unicodedata.category(c) in ("Cc", "Cs")]
    if base in (".", "..") or bad or len(base.encode("utf-8", "surrogatepass")) > MAX_FILE_NAME_BYTES:
        raise DataError(f"{base[:40]!r}{'...' if len(base) > 40 else ''} is not a file name", file=field,
                        expected=f"a file's base name: at most {MAX_FILE_NAME_BYTES} bytes, no control character")
    return base


def report_spec(text: str, filename: str) -> str | None:
    """The spec inside a JSON report (``pcprint build --report``, ``response --json``), as a
    JSON spec's text; None when ``text`` is not a report. A report without its spec is
    refused with what to import instead."""
    if not text.lstrip().startswith(("{", "[")):
        return None
    try:
        tree = json.loads(text, parse_int=_int, parse_constant=_constant)
    except (ValueError, RecursionError, Refused):
        return None  # not JSON: the spec loader says what is wrong with it
    if isinstance(tree, list) and len(tree) == 1:  # `pcprint response --json` lists one report per spec
        tree = tree[0]
    if not (isinstance(tree, dict) and "pcprint" not in tree and ("response" in tree or "drc" in tree)):
        return None
    spec = tree.get("spec")
    if not isinstance(spec, dict) or "pcprint" not in spec:
        raise SpecError("a pcprint report without its spec", file=filename,
                        expected="a spec to import: the Spec YAML or Spec JSON download, or a report that holds its spec")
    return json.dumps(spec, indent=2, ensure_ascii=False) + "\n"


def _error(exc: BaseException) -> JSONResponse:
    """Any failure as the CLI's lines and exit code (never a traceback, never a stop)."""
    if isinstance(exc, Gone):  # nobody reads it: nginx's "client closed request"
        return JSONResponse({"error": ["the client left; its work was stopped"], "exit_code": EXIT_INPUT}, 499)
    if isinstance(exc, Exists):
        return JSONResponse({"error": [str(exc)], "exit_code": EXIT_INPUT, "exists": True}, exc.status)
    if isinstance(exc, Refused):
        return JSONResponse({"error": [str(exc)], "exit_code": EXIT_INPUT}, exc.status)
    if isinstance(exc, PcprintError):
        paths = [getattr(e, "path", None) for e in getattr(exc, "errors", (exc,))]
        return JSONResponse({"error": error_lines(exc), "paths": paths,
                             "exit_code": exc.exit_code}, 422)
    return JSONResponse({"error": [internal_error_line(exc)], "exit_code": EXIT_INTERNAL}, 500)


def _number(x, spec: str = ".4g", unit: str = "") -> str:
    """A number as the CLI's summary table prints it (``pcprint response``)."""
    return summaries.fmt(x, spec, unit)


@dataclasses.dataclass
class Built:
    """One verified build, kept for the downloads: the make result and its bytes."""

    made: Any
    files: dict[str, bytes]
    passed: bool
    #: the part's cavities as solids (for the cut face), made on first ask
    fluid: Any = None


class Studio:
    """The server's state: where designs live, the spec it started with, the builds kept."""

    def __init__(self, *, designs_dir: str | os.PathLike, initial: str | None = None,
                 preset_dirs: Sequence[str] = ()):
        self.designs_dir = Path(designs_dir)
        self.initial = initial
        self.preset_dirs = tuple(preset_dirs)
        self._builds: OrderedDict[str, Built] = OrderedDict()
        self._build_lock = threading.Lock()
        self._section_lock = threading.Lock()
        self._presets: tuple[Any, list[dict[str, Any]]] | None = None
        self._presets_lock = threading.Lock()
        self._latest: dict[str, int] = {}
        self._latest_lock = threading.Lock()

    # ---- what the page names -> a Design ---------------------------------------------------
    def design_path(self, name: Any) -> Path:
        """``DIR/NAME.yaml`` for a design name; any other name is refused (no traversal)."""
        if not isinstance(name, str) or not DESIGN_NAME.fullmatch(name):
            raise SpecError(f"{str(name)[:80]!r} is not a design name", file="design",
                            expected="letters, digits, '-' and '_' (at most 64), no path")
        try:
            root = self.designs_dir.resolve()
            path = (root / f"{name}.yaml").resolve()
        except (OSError, RuntimeError):  # a symlink loop (RuntimeError before Python 3.13)
            raise SpecError(f"{name!r} is a symlink loop", file="design", expected="a saved design's file") from None
        if path.parent != root:  # a symlink pointing out of DIR
            raise SpecError(f"{name!r} leads outside the designs folder", file="design", expected="a design in " + str(root))
        return path

    def source(self, src: Any) -> tuple[str, str, str | None]:
        """``(kind, ref, text)`` of the page's ``source``: a preset, a saved design, the spec
        ``pcprint studio`` was started with, or a spec's text (``ref`` is then its name)."""
        if not isinstance(src, dict) or len(src) == 0:
            raise SpecError("no source", file="source", expected="{preset: NAME}, {design: NAME}, {initial: true} or {text, filename}")
        if "preset" in src:
            name = src["preset"]
            if name not in spec_presets.preset_names(self.preset_dirs):
                raise SpecError(f"no preset {str(name)[:80]!r}", file="preset", expected="a name from the preset list")
            return "preset", name, None
        if "design" in src:
            path = self.design_path(src["design"])
            if not path.is_file():
                raise SpecError("no such design", file=f"{src['design']}.yaml", expected="a saved design's name")
            return "design", str(path), None
        if "initial" in src:
            if self.initial is None:
                raise SpecError("the studio was started without a spec", file="initial", expected="a preset or a design")
            return "initial", self.initial, None
        if "text" in src:
            text, filename = src.get("text"), src.get("filename") or "studio.yaml"
            if not isinstance(text, str):
                raise SpecError("text must be a string", file="source")
            filename = file_name(filename, "studio.yaml", "filename")
            report = report_spec(text, filename)
            return ("report", filename, report) if report is not None else ("text", filename, text)
        raise SpecError(f"unknown source {sorted(src)!r}", file="source",
                        expected="{preset: NAME}, {design: NAME}, {initial: true} or {text, filename}")

    def load(self, body: dict, *, mesh: bool):
        kind, ref, text = self.source(body.get("source"))
        overrides = body.get("overrides", [])
        if not isinstance(overrides, list) or not all(isinstance(o, str) for o in overrides):
            raise SpecError("overrides must be a list of 'path=value' strings", file="overrides")
        if len(overrides) > MAX_OVERRIDES:
            raise SpecError(f"{len(overrides)} changes", file="overrides", expected=f"at most {MAX_OVERRIDES}")
        if text is not None:
            design = api.parse(text, ref, overrides, mesh=mesh)
        else:
            design = api.load(ref, overrides, self.preset_dirs, mesh=mesh)
        checks.resolve_profile(design)  # an unknown printer is bad input, as every command says
        return design

    def source_text(self, body: dict) -> tuple[str, str]:
        """``(name, text)`` of the spec the page's state starts from."""
        kind, ref, text = self.source(body.get("source"))
        if text is not None:
            return ref, text
        return loader.resolve_spec(ref, self.preset_dirs)

    # ---- the endpoints' work (synchronous, run in the thread pool) -------------------------
    def response(self, body: dict) -> dict[str, Any]:
        """Validation and the frequency response: no mesh is built (``mesh=False``: the
        tessellation rules are skipped, as in ``pcprint response``). A response names a new
        state of its tab (``tab``, ``seq``): an interval of an older state stops
        (:meth:`interval`)."""
        self.announce({"tab": f"{body.get('tab')}:response", "seq": body.get("seq")})
        design = self.load(body, mesh=False)
        resp = api.respond(design)
        rep = api.report(design, response=resp)
        r = rep["response"]
        fluid = rep.get("fluid", {}).get("total_ml")
        kind, ref, _ = self.source(body.get("source"))
        return {
            "name": design.name,
            # what is loaded, for the page's header: a preset, a saved design, the starting
            # spec, an imported file or the spec inside an imported report
            "source": {"kind": kind, "name": Path(ref).stem if kind in ("design", "initial") else ref},
            "summary": {
                "corner": _number(r["corner_hz"], unit=" Hz"),
                "static": _number(r["static_db"], ".1f", " dB"),
                "peak": _number(r["peak_db"], ".2f", " dB"),
                "peak_at": _number(r["peak_hz"], unit=" Hz"),
                "rolloff": _number(r["upper_corner_hz"], unit=" Hz"),
                "fluid": _number(fluid, ".4g", " mL"),
                "reference": r["reference"],
            },
            "corner_hz": r["corner_hz"],
            "curve": {"freq_hz": [float(f) for f in resp.freq_hz], "db": [float(d) for d in resp.db]},
            "band_hz": list(plots.PC_BAND_HZ),
            "findings": findings(api.check(design)),
            "spec": json.loads(json.dumps(dict(design.spec), default=str)),
            "model": rep.get("model"),
            # the lumped model's validity verdict (pcprint.physics.trust), as the report has it,
            # and the line `pcprint response` prints for it
            "trust": rep.get("trust"),
            "trust_line": _trust_line(rep.get("trust")),
            # the operating temperature and the viscosity used at it, and the line `pcprint
            # response` prints for it once the spec has fluid.temperature_c
            "temperature": rep.get("temperature"),
            "temperature_line": summaries.temperature_line(rep),
        }

    def interval(self, body: dict, gone: threading.Event | None = None) -> dict[str, Any]:
        """The -3 dB point's 95 % interval under the resin's stated uncertainty and the
        printer's tolerance (what ``pcprint response --json`` reports as
        ``response.corner_interval``, and its summary line). A Monte Carlo run: the page asks
        for it after the response, so a response update does not wait for it; the run stops
        within one batch of draws (``{"superseded": true}``, nothing remembered) once its
        client has gone (``gone`` set), a newer interval of its tab (``PAGE:interval``) has
        arrived, or a response of a newer state of its page (``PAGE``): the next field
        change's response does not share the two cores with it."""
        design = self.load(body, mesh=False)
        if self.superseded(body):
            return {"superseded": True}
        # the draws follow the page's samples and seed, read as --samples and --seed read them
        given = body.get("options") or {}
        if not isinstance(given, dict):
            raise SpecError("options must be a mapping", file="options", expected="{samples: N, seed: N}")
        given = {**{k: body[k] for k in ("samples", "seed") if k in body}, **given}
        opts = studio_results.read_options({"options": given}, ("samples", "seed", "no_model_form"))
        samples, seed = opts["samples"], opts["seed"]
        page = body.get("tab")
        page = {"tab": f"{page.removesuffix(':interval')}:response", "seq": body.get("seq")} if isinstance(page, str) else {}

        def should_stop() -> bool:
            return (gone is not None and gone.is_set()) or self.superseded(body) or self.superseded(page)

        try:
            ci = self._corner_interval(design, samples=samples, seed=seed, model_form=not opts["no_model_form"],
                                       should_stop=should_stop)
        except uncertainty.Stopped:
            return {"superseded": True}
        return {"corner_interval": json.loads(json.dumps(ci, default=float)), "line": summaries.interval_line(ci),
                "options": opts}

    @staticmethod
    def _corner_interval(design, *, samples: int | None = None, seed: int = 0,
                         model_form: bool = True, should_stop=None) -> dict[str, Any]:
        """``response.corner_interval`` as ``pcprint response`` and ``pcprint build
        --report`` compute it (remembered per design by
        :func:`pcprint.calibrate.uncertainty.corner_interval`: asked again, it is not drawn again)."""
        return uncertainty.corner_interval(design, samples=samples, seed=seed,
                                           nominal_corner_hz=api.respond(design).corner_hz, model_form=model_form,
                                           should_stop=should_stop)

    def _key(self, body: dict) -> str:
        src = body.get("source")
        return hashlib.sha256(json.dumps([src, body.get("overrides", [])], sort_keys=True).encode()).hexdigest()[:24]

    def superseded(self, body: dict) -> bool:
        """Whether a newer build of the same tab has arrived (``tab``, ``seq`` in the body)."""
        tab, seq = body.get("tab"), body.get("seq")
        if not isinstance(tab, str) or not isinstance(seq, int):
            return False
        with self._latest_lock:
            return seq < self._latest.get(tab, seq)

    def announce(self, body: dict) -> None:
        tab, seq = body.get("tab"), body.get("seq")
        if isinstance(tab, str) and isinstance(seq, int) and len(tab) <= 64:
            with self._latest_lock:
                if len(self._latest) > 1000:
                    self._latest.clear()
                self._latest[tab] = max(seq, self._latest.get(tab, seq))

    def build(self, body: dict, gone: threading.Event | None = None) -> dict[str, Any]:
        """The verified part (``api.make``: spec rules, build, mesh rules, response, report,
        each mesh's bytes verified as read back), its findings and a key for its files. One
        build at a time (two cores); a build whose tab has asked for a newer state since is
        dropped before it starts, and one whose client has gone (``gone`` set) stops at its
        next stage. The report file (which carries the -3 dB point's interval, a Monte
        Carlo run the view does not wait for) is made when it is downloaded
        (:meth:`_report_file`)."""
        design = self.load(body, mesh=True)  # bad input fails here, before the queue
        key = self._key(body)
        with self._build_lock:
            if self.superseded(body):
                return {"superseded": True}
            built = self._builds.get(key)
            if built is None:
                # the part `pcprint build SPEC -o NAME.stl` writes; the trapped fluid for the view
                stem = design.name
                made = api.make(design, outputs=[(f"{stem}.stl", "part")], force=True, on_stage=cancel_on(gone))
                files = {"part.stl": dict(made.files)[f"{stem}.stl"],
                         "fluid.stl": api.mesh_file(made.part, ".stl", fluid=True)}
                built = Built(made, files, passed=made.findings_check.passed)
                self._builds[key] = built
                while len(self._builds) > BUILD_CACHE:
                    self._builds.popitem(last=False)
            self._builds.move_to_end(key)
        made = built.made
        g = made.report.get("geometry", {})
        return {"key": key, "name": design.name, "passed": built.passed, "findings": findings(made.findings_check),
                "geometry": {k: g.get(k) for k in ("bodies", "cavities", "triangles", "resin_ml")},
                "summary": {"corner": _number(made.report["response"]["corner_hz"], unit=" Hz")},
                "report_bytes": len(jsonio.dumps(made.report))}

    def section(self, key: str) -> bytes:
        """The section of a kept build as ``pcprint render SPEC -o NAME.png`` draws it (the
        same bytes): cured resin and trapped fluid as filled regions, through the axis at
        the first tie of layer 1, with its dimensions. Drawn once per build, on first ask."""
        built = self._builds.get(key)
        if built is None:
            raise Refused(404, "that build is no longer kept; rebuild")
        with self._section_lock:
            if "section.png" not in built.files:
                made = built.made
                cut = io_section.section_of_part(made.design, made.part, None)
                built.files["section.png"] = io_section.section_bytes(made.design, cut, f"{made.design.name}.png")
        return built.files["section.png"]

    def cap(self, key: str, offset_mm: Any) -> dict[str, Any]:
        """The cut face of a kept build by the 3D view's section plane y = ``offset_mm``
        (:func:`pcprint.io.section.cap`): cured resin and trapped fluid as triangles over
        (x, z) points [mm], in the colours ``pcprint render`` fills them with, and their
        areas. Sliced from the built solid, so the face shows what the STL holds."""
        built = self._builds.get(key)
        if built is None:
            raise Refused(404, "that build is no longer kept; rebuild")
        try:
            y = _finite(offset_mm, "y_mm")
        except SpecError:
            raise SpecError(f"{str(offset_mm)[:40]!r} is not a finite number", file="y_mm",
                            expected="the section plane's distance from the axis in mm") from None
        with self._section_lock:
            if built.fluid is None:
                built.fluid = built.made.part.fluid_manifold()
        face = io_section.cap(built.made.part.manifold, built.fluid, y)

        def region(xz, tris) -> dict[str, list]:
            return {"xz": xz.round(6).ravel().tolist(), "triangles": tris.ravel().tolist()}

        return {"key": key, "y_mm": y, "resin": region(face.resin_xz, face.resin_triangles),
                "fluid": region(face.fluid_xz, face.fluid_triangles),
                "resin_area_mm2": face.resin_area_mm2, "fluid_area_mm2": face.fluid_area_mm2,
                "colours": {"resin": io_section.RESIN_COLOR, "fluid": io_section.FLUID_COLOR}}

    def mesh(self, key: str, which: str) -> bytes:
        built = self._builds.get(key)
        if built is None:
            raise Refused(404, "that build is no longer kept; rebuild")
        return built.files["fluid.stl" if which == "fluid" else "part.stl"]

    def download(self, body: dict, kind: str) -> tuple[str, bytes]:
        """``(file name, bytes)`` of one output, as ``pcprint build`` writes it for the same
        spec and changes (``-o NAME.stl``/``.3mf``; the report as ``-o NAME.stl --report
        NAME.json`` writes it, naming NAME.stl as the part it belongs with); the YAML is the
        spec with the changes written in (:func:`spec_text`). Refused, as the CLI does
        without ``--force``, when the design has rule errors."""
        if kind not in DOWNLOADS:
            raise Refused(404, f"unknown download {kind!r} (one of {', '.join(DOWNLOADS)})")
        suffix = DOWNLOADS[kind][0]
        if kind == "yaml":
            design, text = self.spec_text(body)
            return f"{design.name}{suffix}", text.encode("utf-8")
        if kind == "spec-json":
            design, text = self.spec_json(body)
            return f"{design.name}{suffix}", text.encode("utf-8")
        design = self.load(body, mesh=True)
        built = self._builds.get(self._key(body))
        if built is None:
            self.announce({})
            self.build(body)
            built = self._builds[self._key(body)]
        if not built.passed:
            # the count the CLI gives: it stops at the spec rules when they find errors
            made = built.made
            n = len(made.spec_check.errors) if not made.spec_check.passed else len(made.findings_check.errors)
            raise SpecError(f"{n} design-rule error(s); nothing written (pcprint build --force writes anyway)",
                            file=design.name)
        if kind == "stl":
            data = built.files["part.stl"]
        elif kind == "json":
            data = self._report_file(built)
        else:
            if "part.3mf" not in built.files:
                built.files["part.3mf"] = api.mesh_file(built.made.part, ".3mf")
            data = built.files["part.3mf"]
        return f"{design.name}{suffix}", data

    def _report_file(self, built: Built) -> bytes:
        """The report ``pcprint build SPEC -o NAME.stl --report NAME.json`` writes for a kept
        build (the same bytes: it names and hashes NAME.stl and carries the -3 dB point's
        interval), made on first ask: the chain again with the report, its interval the
        one the page asked for already (remembered per design: not drawn again)."""
        if "report.json" not in built.files:
            design, stem = built.made.design, built.made.design.name
            made = api.make(design, outputs=[(f"{stem}.stl", "part"), (f"{stem}.json", "report")], force=True,
                            interval=True)
            got = dict(made.files)
            if got[f"{stem}.stl"] != built.files["part.stl"]:
                raise RuntimeError("the part built again differs from the kept one")
            built.files["report.json"] = got[f"{stem}.json"]
        return built.files["report.json"]

    def spec_text(self, body: dict, *, name: str | None = None):
        """``(design, text)``: the state as a spec file, checked to load back to the same
        design (a change the text cannot carry is an error, never a silent difference)."""
        design = self.load(body, mesh=False)
        src_name, src_text = self.source_text(body)
        overrides = body.get("overrides", [])
        text = studio_spec_text.spec_with_overrides(src_text, src_name, overrides, name=name)
        back = api.parse(text, src_name, mesh=False)
        want = dataclasses.replace(design, name=name) if name is not None else design
        if back != want:
            raise SpecError("the changes cannot be written into the spec's text", file=src_name,
                            expected="a change the spec file can hold")
        return want, text

    def spec_json(self, body: dict):
        """``(design, text)``: the state as a JSON spec file (the parameter-set file a page
        exports and imports): the spec text's tree, changes written in and ``name:`` set,
        as JSON; checked, as :meth:`spec_text` is, to load back to the same design. JSON is
        YAML, so every pcprint command reads it as a spec."""
        design = self.load(body, mesh=False)
        _, text = self.spec_text(body, name=design.name)
        tree = calibrated._yaml().load(text)
        out = json.dumps(_plain(tree), indent=2, ensure_ascii=False) + "\n"
        src_name, _ = self.source_text(body)
        if api.parse(out, src_name, mesh=False) != design:
            raise SpecError("the design cannot be written as JSON", file=src_name, expected="a spec JSON can hold")
        return design, out

    def save(self, body: dict) -> dict[str, Any]:
        """Write the state as ``DIR/NAME.yaml``. An existing design of that name is replaced
        only with ``overwrite: true`` in the request (409 otherwise: the page asks first)."""
        name = body.get("name")
        path = self.design_path(name)
        overwrite = body.get("overwrite") is True
        exists = Exists(f"Error: {path.name}: a saved design of that name exists; not overwritten "
                        "(save with overwrite to replace it)")
        if path.exists() and not overwrite:
            raise exists
        # the text loads back to this design (spec_text checks it), printer included (load
        # resolves it): what is saved is a file every command reads
        _, text = self.spec_text(body, name=name)
        try:
            self.designs_dir.mkdir(parents=True, exist_ok=True)
            if overwrite:
                atomic.atomic_write(path, text)
            else:
                self._create(path, text, exists)
        except OSError as exc:
            raise SpecError(f"cannot write {path.name}: {exc.strerror or exc}", file="design",
                            expected="a designs folder this server can write") from None
        return {"saved": name, "file": path.name}

    @staticmethod
    def _create(path: Path, text: str, exists: Exists) -> None:
        """Write ``path`` only if no file has that name, atomically: the text goes to a
        temporary file beside it, which is then hard-linked as ``path`` (a link fails if the
        name exists, so of two saves of one new name one wins and the other gets 409). On a
        file system without hard links, an exclusive create of ``path`` itself."""
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}.", suffix=".tmp")
        try:
            os.fchmod(fd, 0o644)
            with os.fdopen(fd, "w", encoding="utf-8", newline="") as f:
                f.write(text)
                f.flush()
                os.fsync(f.fileno())
            try:
                os.link(tmp, path)
            except FileExistsError:
                raise exists from None
            except OSError as exc:
                if exc.errno not in (errno.EPERM, errno.EOPNOTSUPP, errno.EXDEV, errno.EMLINK):
                    raise
                try:
                    with open(path, "x", encoding="utf-8", newline="") as f:
                        f.write(text)
                except FileExistsError:
                    raise exists from None
        finally:
            os.unlink(tmp)

    def batch(self, body: dict) -> tuple[str, bytes]:
        """``(file name, zip bytes)``: every library preset and every saved design built as
        ``pcprint build NAME -o NAME.stl --report NAME.json`` writes them (the same bytes;
        run in the folder the files go to, so the report names ``NAME.stl``),
        under ``presets/`` and ``designs/``. A design the CLI would refuse (rule errors,
        a spec that does not load) gets no files; its error lines go in ``errors.txt``.
        Entries have a fixed time, so the same designs give the same zip."""
        entries: list[tuple[str, bytes]] = []
        errors: list[str] = []
        sources = [("presets", {"preset": p["name"]}) for p in self.presets()]
        sources += [("designs", {"design": d["name"]}) for d in self.designs()]
        for folder, src in sources:
            name = src.get("preset") or src.get("design")
            one = {"source": src, "overrides": []}
            try:
                _, stl = self.download(one, "stl")
                _, report = self.download(one, "json")
            except PcprintError as exc:
                errors += [f"{folder}/{name}: Error: {line}" for line in exc.lines()]
                continue
            except Exception as exc:  # one design's internal error does not lose the others
                errors.append(f"{folder}/{name}: {internal_error_line(exc)}")
                continue
            entries += [(f"{folder}/{name}.stl", stl), (f"{folder}/{name}.json", report)]
        if errors:
            entries.append(("errors.txt", ("\n".join(errors) + "\n").encode("utf-8")))
        buf = io.BytesIO()
        with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
            for arc, data in entries:
                info = zipfile.ZipInfo(arc, date_time=ZIP_TIME)
                info.compress_type = zipfile.ZIP_DEFLATED
                info.external_attr = 0o644 << 16
                zf.writestr(info, data)
        return "pcprint-designs.zip", buf.getvalue()

    def designs(self) -> list[dict[str, Any]]:
        if not self.designs_dir.is_dir():
            return []
        # (is_file: a broken link or a symlink loop is no design)
        return [{"name": p.stem} for p in sorted(self.designs_dir.glob("*.yaml")) if DESIGN_NAME.fullmatch(p.stem) and p.is_file()]

    def presets(self) -> list[dict[str, Any]]:
        """:func:`pcprint.library.list_presets` (a summary of every preset: its response and
        rules), remembered until a preset file is added, removed or changed."""
        stamps = []
        for path in spec_presets.list_preset_paths(self.preset_dirs):
            try:
                st = path.stat()
                stamps.append((str(path), st.st_mtime_ns, st.st_size))
            except OSError:
                stamps.append((str(path), None, None))
        stamps = tuple(stamps)
        with self._presets_lock:  # a second ask while the list is made (the warm-up's) waits for it
            kept = self._presets
            if kept is None or kept[0] != stamps:
                kept = self._presets = (stamps, library.list_presets(self.preset_dirs, broken="row"))
        return copy.deepcopy(kept[1])

    def design_for_target(self, body: dict, gone: threading.Event | None = None) -> dict[str, Any]:
        """``pcprint design``'s search (``api.design``) from the page's options: the request
        is :class:`pcprint.inverse.DesignRequest` made from them (each value read and
        bounded as the CLI's option is, from the same option table, before any work; an
        option that names a file on this machine is not taken). It starts from ``from_spec``
        (a preset name) or else from the page's current design, whatever its source (a
        preset as it is, or the state's spec text). The result is a spec's text, which the
        page loads as its new source. Once ``gone`` is set (the page has left) the search
        stops before its next batch of the model, the checks of its winner at their next
        stage."""
        opts = body.get("options") or {}
        if not isinstance(opts, dict):
            raise SpecError("options must be a mapping", file="options")
        for k in opts:
            option = design_request.OPTION.get(design_request.ALIASES.get(k, k)) if isinstance(k, str) else None
            if option is not None and not option.page:
                raise SpecError(f"{option.flag} names a file on this machine", file=option.flag,
                                expected="the command line for it: pcprint design " + option.flag)
        opts = dict(opts)
        with tempfile.TemporaryDirectory(prefix="pcprint-studio-") as folder:
            if opts.get("from_spec") not in (None, ""):
                self.source({"preset": opts["from_spec"]})  # a preset name, never a path
            elif "source" in body:
                opts["from_spec"] = self._current_spec(body, folder)
            req = inverse.DesignRequest.from_options(opts, output="designed.yaml", preset_dirs=self.preset_dirs)
            try:
                result = api.design(req, on_stage=cancel_on(gone), should_stop=None if gone is None else gone.is_set)
            except inverse.SearchStopped:  # mid-stage, within one batch of the model
                raise Gone() from None
            text = result.spec_text.replace(folder + os.sep, "")  # the current design by its own name
        out = json.loads(json.dumps(result.to_dict(), default=str).replace(json.dumps(folder + os.sep)[1:-1], ""))
        return {"text": text, "filename": "designed.yaml", "result": out,
                "lines": _design_lines(out, req.max_peak_db)}

    def _current_spec(self, body: dict, folder: str) -> str:
        """The page's current design as ``pcprint design --from`` takes it: a preset's name
        when it is one unchanged, else its spec text written as ``NAME.yaml`` in ``folder``."""
        kind, ref, _ = self.source(body.get("source"))
        if kind == "preset" and not body.get("overrides"):
            return ref
        design, text = self.spec_text(body)
        path = Path(folder) / f"{design.name}.yaml"
        path.write_text(text, encoding="utf-8")
        return str(path)

    def design_options(self) -> list[dict[str, Any]]:
        """The options of ``pcprint design`` the page offers, from the table the command's
        flags are made from (:data:`pcprint.inverse.request.OPTIONS`): a new option there
        appears on the page."""
        return [o.to_dict() for o in design_request.OPTIONS if o.page]


def _stopbands(value, flag: str) -> list[str]:
    """``--stopband`` texts from the page: a list of ``HZ=DB`` (or ``none``), or one text of
    them separated by commas or spaces."""
    if isinstance(value, list) and all(isinstance(v, str) for v in value) and len(value) <= MAX_OVERRIDES:
        return value
    if isinstance(value, str):
        return [t for t in re.split(r"[,\s]+", value) if t]
    raise SpecError(f"{str(value)[:40]!r}", file=flag, expected="HZ=DB texts, e.g. 60=15")


def _integer(lo: int, hi: int):
    """An option read as ``click.IntRange(lo, hi)`` reads it (the CLI's bounds and words);
    a number with a fraction, a bool or an infinity is refused, never rounded."""
    kind = click.IntRange(lo, hi)

    def read(value, flag: str) -> int:
        if isinstance(value, bool) or (isinstance(value, float) and not value.is_integer()):
            raise SpecError(f"{value!r} is not a valid integer", file=flag, expected=f"an integer from {lo} to {hi}")
        try:
            return kind.convert(value, None, None)
        except (click.BadParameter, OverflowError) as exc:
            raise SpecError(str(getattr(exc, "message", exc)).rstrip("."), file=flag,
                            expected=f"an integer from {lo} to {hi}") from None

    return read


def _finite(value, flag: str) -> float:
    """A finite number (the CLI's ``FiniteFloat``): an infinity or NaN is refused before work."""
    try:
        x = float(value) if not isinstance(value, bool) else math.nan
    except (TypeError, ValueError, OverflowError):
        x = math.nan
    if not math.isfinite(x):
        raise SpecError(f"{str(value)[:40]!r} is not a finite number", file=flag, expected="a finite number")
    return x


def _text(value, flag: str) -> str:
    if not isinstance(value, str) or len(value) > 200:
        raise SpecError(f"{str(value)[:40]!r} is not a name", file=flag, expected="a name, at most 200 characters")
    return value




def _design_lines(out: dict, max_peak_db: float | None) -> list[str]:
    """The summary's curve line of ``pcprint design`` (its stop bands, peak and static level
    against the constraints), its binding line and its margin line (what the margin costs,
    when the winner sits on a limit of it) from the result's JSON, worded as the CLI words it."""
    cv = out.get("curve") or {}
    if not cv:
        return []
    peak_max = inverse.DEFAULT_MAX_PEAK_DB if max_peak_db is None else max_peak_db
    stops = ", ".join(f"{sb['attenuation_db']:.1f} dB at {sb['freq_hz']:.4g} Hz (>= {sb['min_attenuation_db']:g})"
                      for sb in cv["stopbands"] if sb["attenuation_db"] is not None) or "no stop band"
    kind = "match" if out.get("target", {}).get("kind") == "match" else "corner"
    return [f"curve: {stops}; peak {cv['peak_db']:+.2f} dB (<= {peak_max:+g}); static {cv['static_db']:+.2f} dB",
            f"binding: {', '.join(map(inverse.rule_text, out['binding'])) or 'none'}"
            + (f"; at a range end: {', '.join(out['at_range_end'])}" if out.get("at_range_end") else ""),
            *inverse.margin_lines(out.get("margin_cost"), kind, out["objective"]["name"], out["objective"]["unit"])]


def _trust_line(trust) -> str | None:
    return physics_trust.summary_line(trust) if trust else None


def _plain(tree):
    """A ruamel tree as plain dicts, lists and scalars (for ``json.dumps``)."""
    if isinstance(tree, dict):
        return {str(k): _plain(v) for k, v in tree.items()}
    if isinstance(tree, list):
        return [_plain(v) for v in tree]
    if isinstance(tree, bool) or tree is None or isinstance(tree, str):
        return tree
    if isinstance(tree, int):
        return int(tree)
    if isinstance(tree, float):
        return float(tree)
    return str(tree)


def _renamed(exc, path: str, name: str):
    """``exc`` (a DataError or DataErrors) with ``path`` named ``name`` in every line."""
    def one(e):
        return type(e)(e.message, file=name if e.file == path else e.file, line=e.line, col=e.col, path=e.path,
                       expected=e.expected)

    if isinstance(exc, DataErrors):
        return DataErrors([one(e) for e in exc.errors], more=exc.more)
    return one(exc) if isinstance(exc, DataError) else exc


def _compare(studio: "Studio", body: dict) -> dict[str, Any]:
    """``pcprint compare SPEC FILE.csv [--amp-gain G]`` for a dropped CSV: the measured points,
    the measured -3 dB point with its bootstrap 95 % interval and the CLI's summary lines.
    The file is written to a private folder under its own base name, and messages name it as
    the CLI run in its folder does (``FILE.csv:LINE: column: ...``)."""
    text = body.get("csv")
    if not isinstance(text, str):
        raise DataError("csv must be a string", file="csv", expected="the CSV file's text")
    filename = file_name(body.get("filename"), "measured.csv", "filename")
    gain = body.get("amp_gain")
    try:
        gain = None if gain in (None, "") else float(gain)
    except (TypeError, ValueError):
        raise DataError(f"{gain!r} is not a number", file="--amp-gain", expected="a gain in V/C > 0, e.g. 1e9") from None
    opts = {k: COMPARE_OPTIONS[k](v, "--" + k.replace("_", "-")) for k, v in (body.get("options") or {}).items()
            if _known(k, COMPARE_OPTIONS, "compare") and v not in (None, "")}
    mains = opts.get("mains")
    if opts.get("max_rms_db", 0) < 0:
        raise DataError(f"{opts['max_rms_db']:g} dB is negative", file="--max-rms-db", expected="a level in dB >= 0")
    design = studio.load(body, mesh=False)
    with tempfile.TemporaryDirectory(prefix="pcprint-studio-") as folder:
        path = Path(folder) / filename
        path.write_text(text, encoding="utf-8")
        try:
            meas = api.load_measurements(str(path), design, amp_gain_v_per_c=gain,
                                         mains_hz=None if mains is None else float(mains),
                                         mains_width_hz=opts.get("mains_width_hz"), normalise=opts.get("normalise"),
                                         default_normalise=measurements.COMPARE_NORMALISE)
        except DataError as exc:  # name the file as the user does: by its base name
            raise _renamed(exc, str(path), filename) from None
        res = api.compare(design, meas, max_rms_db=opts.get("max_rms_db"), seed=opts.get("seed", 0),
                          resamples=opts.get("resamples", 1000), bootstrap_over=opts.get("bootstrap", "auto"))
    out = res.to_dict()
    lines = [line.replace(str(path), filename) for line in summaries.compare_lines(out)]
    # the CLI's warning when the deviations spike at the mains frequency's multiples (without --mains)
    spikes = None
    if mains is None:
        spikes = measurements.mains_spikes(meas.freq_hz, res.deviation_db, specimen=meas.specimen)
        if spikes is not None:
            lines.append(measurements.mains_warning(spikes))
    # (the points within the mains bands are already left out: masked_rows names their lines)
    return {"measured": {"freq_hz": [float(f) for f in meas.freq_hz], "db": [float(d) for d in meas.transmittance_db]},
            "measured_corner": out["measured_corner_hz"], "model_corner_hz": out["model_corner_hz"],
            "rms_db": out["rms_db"], "max_db": out["max_db"], "gate": out["gate"], "mains_spikes": spikes,
            "options": opts, "lines": lines}


def _known(key, table: dict, what: str) -> bool:
    if key not in table:
        raise SpecError(f"unknown option {str(key)[:40]!r}", file=what, expected=", ".join(table))
    return True


def _choice(*choices: str):
    def read(value, flag: str) -> str:
        if value not in choices:
            raise SpecError(f"{str(value)[:40]!r} is not one of {', '.join(choices)}", file=flag,
                            expected="one of " + ", ".join(choices))
        return value

    return read


#: the page's options of ``pcprint compare`` -> their reader (the CLI's choices and bounds)
COMPARE_OPTIONS: dict[str, Any] = {
    "mains": _choice("50", "60"), "mains_width_hz": _finite, "normalise": _text, "seed": _integer(0, 2**63 - 1),
    "resamples": _integer(10, 100_000), "bootstrap": _choice("auto", "specimens", "points"), "max_rms_db": _finite,
}


def findings(check_result) -> list[dict[str, Any]]:
    """Each finding with the CLI's line (``severity rule: message [path] (...)``) and the
    rule's source."""
    out = []
    for f in check_result.findings:
        rule = checks.RULES.get(f.rule_id)
        out.append({"rule": f.rule_id, "severity": f.severity, "path": f.path, "message": f.message,
                    "line": f"{f.severity} {f.rule_id}: {f.message}{drc_formats._suffix(f)}",
                    "source": rule.source if rule is not None else None,
                    # the rule's limit (print.layer_height: the nearest allowed height) and its data
                    # (print.layer_height: allowed_mm), for the page's one-click fixes
                    "limit": f.limit, "data": json.loads(json.dumps(f.data, default=str)) if f.data else None})
    return out


def _int(text: str) -> int:
    if len(text.lstrip("-")) > MAX_INT_DIGITS:
        raise Refused(400, f"the request holds an integer of {len(text.lstrip('-'))} digits (at most {MAX_INT_DIGITS})")
    return int(text)


def _constant(text: str):
    raise Refused(400, f"the request holds {text}, which is not JSON (a number must be finite)")


async def _read(request: Request) -> bytes:
    raw = b""
    async for chunk in request.stream():
        raw += chunk
        if len(raw) > MAX_BODY_BYTES:
            raise Refused(413, f"request body over {MAX_BODY_BYTES} bytes")
    return raw


async def _body(request: Request) -> dict:
    """The request's JSON object: its body must arrive within :data:`BODY_TIMEOUT_S` (408
    otherwise), be at most :data:`MAX_BODY_BYTES` (413), and be JSON whose integers have at
    most :data:`MAX_INT_DIGITS` digits, with no NaN or Infinity and no nesting deeper than
    the parser's recursion limit (400)."""
    try:
        raw = await asyncio.wait_for(_read(request), BODY_TIMEOUT_S)
    except asyncio.TimeoutError:
        raise Refused(408, f"the request's body did not arrive within {BODY_TIMEOUT_S:g} s") from None
    try:
        body = json.loads(raw.decode("utf-8"), parse_int=_int, parse_constant=_constant) if raw else {}
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise Refused(400, f"the request is not JSON: {exc}") from None
    except RecursionError:
        raise Refused(400, "the request's JSON is nested too deeply") from None
    if not isinstance(body, dict):
        raise Refused(400, "the request is not a JSON object")
    return body


async def _watch_disconnect(request: Request, gone: threading.Event) -> None:
    """Set ``gone`` when the client of ``request`` disconnects (its body already read: the
    next message is the disconnect)."""
    while True:
        message = await request.receive()
        if message["type"] == "http.disconnect":
            gone.set()
            return


def _answered(respond):
    """The endpoint ``await respond(request)``, every failure answered as a message (the
    server goes on)."""
    async def endpoint(request: Request):
        try:
            return await respond(request)
        except Exception as exc:
            return _error(exc)

    return endpoint


def create_app(studio: Studio, *, host: str, port: int, initial_state: dict | None = None) -> Any:
    """The ASGI app (wrapped in :class:`Guard`) for ``studio`` listening on ``host:port``."""

    def json_endpoint(work, *, announce: bool = False, cancellable: bool = False):
        """An endpoint running ``work(body)`` in the thread pool; ``cancellable``: as
        ``work(body, gone)``, with ``gone`` set when the client disconnects (the work
        stops at its next stage)."""
        async def endpoint(request: Request):
            try:
                body = await _body(request) if request.method == "POST" else dict(request.query_params)
                if announce:
                    studio.announce(body)
                if not cancellable:
                    return JSONResponse(await run_in_threadpool(work, body))
                gone = threading.Event()
                watch = asyncio.ensure_future(_watch_disconnect(request, gone))
                try:
                    return JSONResponse(await run_in_threadpool(work, body, gone))
                finally:
                    watch.cancel()
            except Exception as exc:  # every failure is a message; the server goes on
                return _error(exc)

        return endpoint

    async def index(request: Request):
        return FileResponse(str(STATIC / "index.html"), headers={"Cache-Control": "no-store"})

    async def config(request: Request):
        return JSONResponse({"initial": initial_state, "designs_dir": str(studio.designs_dir),
                             "max_body_bytes": MAX_BODY_BYTES})

    async def mesh(request: Request):
        data = await run_in_threadpool(studio.mesh, request.path_params["key"], request.path_params["which"])
        return Response(data, media_type="model/stl")

    async def section(request: Request):
        data = await run_in_threadpool(studio.section, request.path_params["key"])
        return Response(data, media_type="image/png", headers={"Cache-Control": "no-store"})

    async def cap(request: Request):
        return JSONResponse(await run_in_threadpool(studio.cap, request.path_params["key"],
                                                    request.query_params.get("y_mm", "0")),
                            headers={"Cache-Control": "no-store"})

    async def download(request: Request):
        body = await _body(request)
        name, data = await run_in_threadpool(studio.download, body, request.path_params["kind"])
        return Response(data, media_type=DOWNLOADS[request.path_params["kind"]][1],
                        headers={"Content-Disposition": f'attachment; filename="{name}"'})

    async def batch(request: Request):
        await _body(request)
        name, data = await run_in_threadpool(studio.batch, {})
        return Response(data, media_type="application/zip",
                        headers={"Content-Disposition": f'attachment; filename="{name}"'})

    def schema(_body):
        return pcprint_spec.json_schema()

    def resins(_body):
        return api.resins()

    routes = [
        Route("/", index),
        Route("/favicon.ico", lambda request: Response(status_code=204)),
        Route("/api/config", config),
        Route("/api/presets", json_endpoint(lambda b: studio.presets())),
        Route("/api/schema", json_endpoint(schema)),
        Route("/api/resins", json_endpoint(resins)),
        Route("/api/designs", json_endpoint(lambda b: studio.designs())),
        Route("/api/response", json_endpoint(studio.response), methods=["POST"]),
        Route("/api/build", json_endpoint(studio.build, announce=True, cancellable=True), methods=["POST"]),
        Route("/api/interval", json_endpoint(studio.interval, announce=True, cancellable=True), methods=["POST"]),
        Route("/api/mesh/{key:str}/{which:str}", _answered(mesh)),
        Route("/api/section/{key:str}", _answered(section)),
        Route("/api/cap/{key:str}", _answered(cap)),
        Route("/api/download/{kind:str}", _answered(download), methods=["POST"]),
        Route("/api/save", json_endpoint(studio.save), methods=["POST"]),
        Route("/api/batch", _answered(batch), methods=["POST"]),
        Route("/api/design", json_endpoint(studio.design_for_target, cancellable=True), methods=["POST"]),
        Route("/api/design-options", json_endpoint(lambda b: studio.design_options())),
        *studio_results.routes(studio, json_endpoint, cancel_on=cancel_on, gone=Gone),
        Route("/api/compare", json_endpoint(lambda b: _compare(studio, b)), methods=["POST"]),
        Route("/api/spec", json_endpoint(lambda b: {"text": studio.spec_text(b)[1]}), methods=["POST"]),
        Mount("/static", app=StaticFiles(directory=str(STATIC)), name="static"),
    ]
    app = Starlette(routes=routes)
    return Guard(app, host=host, port=port)


def finish_loading() -> None:
    """Load now what this module imports lazily, and in turn what those modules import
    lazily, until no module is left to load on first use (the import lock makes a request
    that needs a module being loaded wait for it, never load it twice)."""
    load_pending("pcprint")


def warm_up(studio: Studio, initial_state: dict) -> None:
    """What the page's first load asks for, done before it asks (:func:`pcprint.studio.run.serve`
    runs this in a thread once the socket listens, so the server starts no later for it):
    every lazy import loaded, then the response of the state the page opens with (its spec
    parsed and kept, the resin data read, the model's first run), the results side's options
    (the whole-part solver's finite elements imported), then the preset list (each preset's
    response and rules, remembered). A failure here is left for the page's own request to
    report."""
    finish_loading()
    for first in (lambda: studio.response({"source": initial_state, "overrides": []}), studio_results.options):
        try:
            first()
        except Exception:  # noqa: BLE001  (the page's request says what is wrong, as a message)
            pass
    try:
        studio.presets()
    except Exception:  # noqa: BLE001
        pass
