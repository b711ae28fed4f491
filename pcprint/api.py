"""The whole chain as functions returning result objects: no printing, no files.

Data flows one way::

    spec (YAML) -> Design -> geometry (Part) -> checks (findings) -> physics (response) -> outputs

Heavy modules are imported lazily (:mod:`pcprint.lazy`: bound here, loaded on first use),
so that a command pays only for what it runs (``import trimesh`` alone costs more than a build).
"""

from __future__ import annotations

import dataclasses
import hashlib
import importlib
import math
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Sequence

# imported, not bound lazily: their __init__ imports their modules, and an import of one of
# those (pcprint.checks.registry) while the package is still lazy would load it a second time
from pcprint import checks, spec
from pcprint.design import Design
from pcprint.errors import SpecError
from pcprint.lazy import load_now
from pcprint.spec import loader
from pcprint.spec.yamltree import read_text

from pcprint import geometry  # its build and verify modules with it (pcprint.geometry binds them)
from pcprint.io import jsonio
from pcprint.io import report as io_report
from pcprint import physics
from pcprint import resins as pcprint_resins
from pcprint import versions
from pcprint.io import designed_spec

__lazy_modules__ = [
    "pcprint.calibrate.compare", "pcprint.calibrate.fit", "pcprint.calibrate.lab",
    "pcprint.calibrate.sensitivity", "pcprint.calibrate.uncertainty", "pcprint.io.calibrated",
    "pcprint.io.layers", "pcprint.io.measurements", "pcprint.io.stl", "pcprint.io.target_csv",
    "pcprint.io.threemf", "pcprint.physics.trust", "pcprint.printers", "pcprint.inverse", "numpy",
    "pcprint.slicing", "pcprint.slicing.as_printed", "pcprint.slicing.bounds", "pcprint.continuum",
    "pcprint.continuum.study",
]
import pcprint.calibrate.compare as calibrate_compare
import pcprint.calibrate.fit as calibrate_fit
import pcprint.calibrate.lab as calibrate_lab
import pcprint.calibrate.sensitivity as calibrate_sensitivity
import pcprint.calibrate.uncertainty as calibrate_uncertainty
import pcprint.io.calibrated as calibrated
import pcprint.io.layers as layers
import pcprint.io.measurements as io_measurements
import pcprint.io.stl as stl
import pcprint.io.target_csv as target_csv
import pcprint.io.threemf as threemf
import pcprint.physics.trust as physics_trust
import pcprint.printers as printers
import pcprint.inverse as srch
import numpy as np
import pcprint.slicing as slicing
import pcprint.slicing.as_printed as slicing_as_printed
import pcprint.slicing.bounds as slicing_bounds
import pcprint.continuum as continuum
import pcprint.continuum.study as continuum_study


def load(spec_ref: str, overrides: Sequence[str] = (), preset_dirs: Sequence[str] = (), *,
         mesh: bool = True) -> Design:
    """A spec file path or preset name (plus ``path=value`` overrides) -> Design.

    ``mesh=False`` for work that builds no mesh (the frequency model): the tessellation
    feasibility rules are skipped, so a physics-only design (0.1 um walls) loads.
    Raises :class:`pcprint.errors.SpecError` (exit 2) on bad input."""
    return _with_fe_solver(spec.load_design(spec_ref, overrides=overrides, preset_dirs=preset_dirs, mesh=mesh))


def _with_fe_solver(design: Design, *, wanted: bool = False) -> Design:
    """Hand the finite-element solver down to the model (:mod:`pcprint.continuum` does so
    when imported) for a design with ``model.elasticity: fe``, or when ``wanted`` (the trust
    region's finite-element check) and the optional extra is installed."""
    if design.model.elasticity == "fe":
        load_now(continuum)  # (without the extra: the one-line install hint)
    elif wanted:
        try:
            load_now(continuum)
        except ImportError:  # the extra is optional: the trust check then says it was not run
            pass
    return design


def parse(text: str, filename: str, overrides: Sequence[str] = (), *, mesh: bool = True) -> Design:
    """An in-memory spec (``filename`` names it in messages and gives the default name), with
    exactly :func:`load`'s validation (the studio page sends specs this way)."""
    return _with_fe_solver(spec.parse_design(text, filename, overrides, mesh=mesh))


def build(design: Design, *, verify: bool = True):
    """Design -> :class:`pcprint.geometry.Part` (manifold solid + its measurements).

    Raises SpecError (exit 2) for geometry that cannot exist or exceeds the mesh
    budget, GeometryError (exit 3) when the built solid fails verification. With
    ``verify=False`` the part is returned unverified: the design-rule check measures it
    itself and reports each defect as a finding (``pcprint check``), rather than stopping
    at the first one."""
    part = geometry.build_part(design)
    if verify:
        geometry.verify_part(design, part)
    return part


def check(design: Design, part=None, *, printer: str | None = None):
    """Design-rule check on the spec and, when ``part`` is given, on its mesh (against the
    design's printer, or ``printer``)."""
    return checks.run_checks(design, part=part, printer=printer)


def whole(design: Design, *, load: str = "oval", refine: int = 1, freqs_hz=None):
    """The whole part as a continuum under ``load`` (``oval`` | ``point``) beside the lumped
    model: :func:`pcprint.continuum.whole.solve_whole` (needs the ``fe`` extra; tens of
    seconds). Raises SpecError (exit 2) for a solve above the memory budget."""
    load_now(continuum)
    return continuum.whole.solve_whole(design, load=load, refine=refine, freqs_hz=freqs_hz)


def respond(design: Design, freq_hz=None):
    """Frequency response of the design's lumped network (docs/model.md)."""
    return physics.respond(design, freq_hz=freq_hz)


def whole_solver():
    """The whole-part solver (``pcprint.continuum.whole.solve_whole``), or SpecError (exit 2:
    "the whole-part model is not available in this build") when this build has none."""
    return continuum_study.whole_solver()


def study(fn: Callable, args: Sequence[tuple], *, kwargs: dict | None = None, workers: int | None = None,
          scheduler: str | None = None, on_progress: Callable[[int, int], None] | None = None) -> list:
    """``[fn(*a, **kwargs) for a in args]`` on Dask: local worker processes (``workers``,
    default the machine's cores; 0 = in this process) or an existing cluster
    (``scheduler``); the serial run's results, in order (:mod:`pcprint.continuum.study`)."""
    return continuum_study.run(fn, args, kwargs=kwargs, workers=workers, scheduler=scheduler,
                               on_progress=on_progress)


#: the most designs one study of whole-part solves takes (``sweep --model whole``): a solve
#: takes seconds to a minute, so 100 designs are up to about 1.7 hours of one worker's time
#: (docs/model-notes.md, "Work bounds")
MAX_WHOLE_DESIGNS = 100


def check_whole_count(n_designs: int) -> None:
    """Refuse (exit 2, naming ``--vary``) a study of more than :data:`MAX_WHOLE_DESIGNS`
    whole-part solves, before any is made."""
    if n_designs > MAX_WHOLE_DESIGNS:
        raise SpecError(f"{n_designs} designs, each a whole-part solve of seconds to a minute", file="--vary",
                        expected=f"at most {MAX_WHOLE_DESIGNS} designs with --model whole; the lumped model takes "
                        f"up to {physics.sweep.MAX_DESIGNS}")


def respond_whole(designs: Sequence[Design], *, load: str = "oval", refine: int = 1, freq_hz=None,
                  workers: int | None = None, scheduler: str | None = None,
                  on_progress: Callable[[int, int], None] | None = None,
                  should_stop: Callable[[], bool] | None = None) -> dict[str, Any]:
    """The whole-part solve of every design (``solve_whole``), as a study on Dask; returns
    ``results`` (one per design, in order), ``corner_hz`` (each one's, None = none), ``load``,
    ``refine`` and where the solves ran (``engine``, ``workers``, ``scheduler``).
    ``should_stop`` (solves in this process only: ``workers=0``) is asked before every LU;
    once it answers true the study raises :class:`pcprint.continuum.study.Stopped`."""
    solve = continuum_study.whole_solver()
    designs = list(designs)
    check_whole_count(len(designs))
    check_study = getattr(importlib.import_module(solve.__module__), "check_study", None)
    if check_study is not None:  # each design's finest mesh before the first solve: no partial study
        check_study(designs, refine)
    kw = {"load": load, "refine": refine, "freqs_hz": freq_hz}
    if should_stop is not None:
        if workers != 0 or scheduler is not None:
            raise ValueError("should_stop is asked in this process: a study with it runs with workers=0")
        kw["should_stop"] = should_stop
    results = continuum_study.run(solve, [(d,) for d in designs], kwargs=kw, workers=workers,
                                  scheduler=scheduler, on_progress=on_progress)
    return {"results": results, "corner_hz": [r.corner_hz for r in results], "load": load, "refine": refine,
            **continuum_study.describe(workers, scheduler, len(designs))}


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
    design = part.design
    vertices, faces = part.fluid_arrays() if fluid else part.mesh_arrays()
    if ext == ".stl":
        data = stl.stl_bytes(vertices, faces)
        read_back = stl.read_stl(data)
    elif ext == ".3mf":
        name = f"{design.name}-fluid" if fluid else design.name
        data = threemf.threemf_bytes(vertices, faces, name=name, description=design.description, spec=dict(design.spec))
        read_back = threemf.read_mesh(data)
    else:
        raise ValueError(f"unsupported mesh format {ext!r} (expected one of {', '.join(MESH_FORMATS)})")
    what = f"the {'fluid ' if fluid else ''}{MESH_FORMATS[ext]} as read back from its bytes"
    geometry.verify.verify_written(design, *read_back, fluid=fluid, what=what)
    return data


def lab_used(design: Design) -> dict[str, Any]:
    """The lab data folders in use and the lab entries ``design`` reads (resin, printer
    profile) with their SHA-256 and date; empty without ``--data-dir`` (docs/coupons.md)."""
    return calibrate_lab.provenance(design)


def report(design: Design, *, part=None, response=None, check_result=None) -> dict[str, Any]:
    """The JSON report (stable keys) for whatever stages were run. With lab data folders in
    use (``--data-dir``), ``lab`` names them and the lab entries the design used, with
    their SHA-256 (docs/coupons.md)."""
    out = io_report.build_report(design, part=part, response=response, check_result=check_result)
    used = calibrate_lab.provenance(design)
    if used:
        out["lab"] = used
    return out


# ---- the one pipeline ------------------------------------------------------------------------
#: what an output holds: the printable part, its trapped fluid as solids, or the JSON report
OUTPUT_KINDS = ("part", "fluid", "report")
#: the stages of :func:`make`, in order ("outputs": rendering and verifying the files' bytes)
STAGES = ("spec rules", "build", "mesh rules", "response", "report", "outputs")


@dataclass
class MakeResult:
    """Everything :func:`make` ran, stage by stage (a stage not reached is None).

    ``stopped_at`` names the design-rule stage whose errors stopped the chain ("spec" or
    "mesh"; never with ``force``); then nothing was rendered. ``files`` holds the bytes of
    every requested output, each mesh verified as read back from its own bytes."""

    design: Design
    spec_check: Any
    part: Any = None
    check: Any = None
    response: Any = None
    report: dict[str, Any] | None = None
    files: list[tuple[str, bytes]] = field(default_factory=list)
    stopped_at: str | None = None
    uncertainty: Any = None  # the Monte Carlo result, with ``make(uncertainty=...)``

    @property
    def findings_check(self):
        """The most complete design-rule result: spec and mesh rules when the part was built."""
        return self.check if self.check is not None else self.spec_check


def make(design: Design, *, outputs: Sequence[tuple[str, str]] = (), force: bool = False, mesh: bool = True,
         verify: bool = True, response: bool = True, printer: str | None = None,
         on_stage: Callable[[str], None] | None = None, uncertainty: Sequence[str] = (),
         samples: int = 1000, seed: int = 0, interval: bool = False, interval_samples: int | None = None) -> MakeResult:
    """The whole chain for one design: spec rules -> build -> mesh rules -> response ->
    report -> the bytes of each output. Every command that needs more than one stage
    (build, check, the gallery, the preset library) calls this and only formats or writes.

    ``outputs``: ``(path, kind)`` pairs, ``kind`` one of :data:`OUTPUT_KINDS`; a mesh's
    format comes from the path's extension (``.stl``, ``.3mf``; ``-`` is an STL). Design-rule
    errors stop the chain after the stage that found them unless ``force``. ``mesh=False``
    builds nothing (spec rules and the response only); ``verify=False`` keeps an unverified
    part, so the mesh rules report each defect as a finding (``pcprint check``);
    ``response=False`` stops after the rules (no report); ``printer`` checks against another
    printer's profile than the design's. ``on_stage(name)`` is called as each stage starts
    (the CLI shows progress and timings with it; :data:`STAGES` names them).
    ``uncertainty`` (``PATH=20%`` texts): a Monte Carlo run of ``samples`` draws (``seed``)
    after the response; the report's ``response`` gets ``corner_hz_ci95`` and
    ``uncertainty`` (bad texts raise SpecError before anything is built). ``interval``: the
    report's ``response.corner_interval`` too (the corner under the resin's and the
    printer's uncertainty, ``interval_samples`` draws, ``seed``; as ``pcprint response``)."""
    spreads = _refuse_before_making(design, uncertainty, samples, seed, response=response, mesh=mesh)
    stage = on_stage or (lambda _name: None)
    stage("spec rules")
    result = MakeResult(design=design, spec_check=check(design, printer=printer))
    if not force and not result.spec_check.passed:
        result.stopped_at = "spec"
        return result
    if mesh:
        stage("build")
        result.part = build(design, verify=verify)
        stage("mesh rules")
        result.check = check(design, part=result.part, printer=printer)
        if not force and not result.check.passed:
            result.stopped_at = "mesh"
            return result
    if not response:
        return result
    stage("response")
    result.response = respond(design)
    stage("report")
    result.report = report(design, part=result.part if mesh and verify else None, response=result.response,
                           check_result=result.findings_check)
    if interval:
        result.report["response"]["corner_interval"] = calibrate_uncertainty.corner_interval(
            design, samples=interval_samples, seed=seed, nominal_corner_hz=result.response.corner_hz)
    if uncertainty:
        result.uncertainty = calibrate_uncertainty.monte_carlo(design, spreads, samples=samples, seed=seed,
                                         nominal_corner_hz=result.response.corner_hz)
        add_uncertainty(result.report, result.uncertainty)
    if outputs:
        stage("outputs")
    _render_outputs(result, outputs)
    return result


def _refuse_before_making(design: Design, uncertainty: Sequence[str], samples: int, seed: int, *, response: bool,
                          mesh: bool) -> list:
    """:func:`make`'s checks before anything runs (bad ``--uncertainty`` texts, a repeated
    path, a bad sample count, work or a mesh too large): the parsed spreads."""
    spreads = []
    if uncertainty:
        spreads = [calibrate_uncertainty.parse_uncertainty(text, design) for text in uncertainty]
        # refuse a repeated path or a bad sample count now, before anything is built
        calibrate_uncertainty.sample_designs(
            design, spreads, samples if not 1 <= samples <= calibrate_uncertainty.MAX_SAMPLES else 1, seed)
        calibrate_uncertainty.check_size(samples, physics.DEFAULT_POINTS)
        if 1 <= samples <= calibrate_uncertainty.MAX_SAMPLES:
            physics.check_draws(design, samples, physics.DEFAULT_POINTS)
    if response:
        physics.check_work([design], stages=True)  # the report's stage corners: refused before anything runs
    if mesh:
        geometry.build.check_triangle_budget(design)  # a mesh too large to hold: refused before building
    return spreads


def _render_outputs(result: "MakeResult", outputs: Sequence[tuple[str, str]]) -> None:
    """The bytes of each ``(path, kind)`` output into ``result.files``: the meshes first (the
    report records their SHA-256), then the report."""
    rendered: dict[int, bytes] = {}
    for i, (path, kind) in enumerate(outputs):
        if kind in ("part", "fluid"):
            ext = ".stl" if path == "-" else Path(path).suffix.lower()
            rendered[i] = mesh_file(result.part, ext, fluid=kind == "fluid")
        elif kind != "report":
            raise ValueError(f"unknown output kind {kind!r} (one of {', '.join(OUTPUT_KINDS)})")
    if rendered and any(kind == "report" for _, kind in outputs):
        # which bytes belong to this report: a set of files written together can be
        # checked for a mix of runs (README, "Checking a set of outputs")
        result.report["outputs"] = [{"kind": outputs[i][1], "path": outputs[i][0],
                                     "sha256": hashlib.sha256(raw).hexdigest(), "bytes": len(raw)}
                                    for i, raw in rendered.items()]
    for i, (path, kind) in enumerate(outputs):
        result.files.append((path, rendered[i] if i in rendered else jsonio.dumps(result.report).encode("utf-8")))


# ---- measured data: compare a printed batch with its model (docs/measurements.md) ------------
def load_measurements(path, design: Design | None = None, *, amp_gain_v_per_c: float | None = None,
                      mains_hz: float | None = None, mains_width_hz: float | None = None,
                      normalise: str | None = None, default_normalise: str | None = None):
    """A measured-response CSV -> :class:`pcprint.io.measurements.Measurements`.

    ``normalise`` (raw channels only): ``model`` (each specimen's least-squares dB offset
    from the design's model over all its points), ``highest`` (0 dB at each specimen's
    highest frequency), ``factor:K`` or ``model:HZ``; ``model`` and ``model:HZ`` need
    ``design``. When None: ``default_normalise``, itself ``highest`` when None
    (``pcprint compare`` passes ``model``, docs/measurements.md section 3). Raises
    DataError (exit 2) on bad data."""
    model = None if design is None else calibrate_compare.model_magnitude(design)
    return io_measurements.read_measurements(
        path, amp_gain_v_per_c=amp_gain_v_per_c, mains_hz=mains_hz,
        mains_width_hz=io_measurements.DEFAULT_MAINS_WIDTH_HZ if mains_width_hz is None else mains_width_hz,
        normalise=normalise, model=model,
        default_normalise=io_measurements.DEFAULT_NORMALISE if default_normalise is None else default_normalise)


def compare(design: Design, measurements, *, max_rms_db: float | None = None, seed: int = 0,
            resamples: int | None = None, bootstrap_over: str = "auto") -> "CompareResult":
    """Compare measured points with the design's model (docs/measurements.md section 5):
    :func:`pcprint.calibrate.compare.compare_measured` (the deviation at every measured
    frequency, rms and maximum over the batch and per specimen, the measured -3 dB point with
    a 95 % bootstrap interval of ``resamples``, ``seed``, ``bootstrap_over``; with
    ``max_rms_db`` a gate). Returns its :class:`CompareResult`."""
    return calibrate_compare.compare_measured(design, measurements, max_rms_db=max_rms_db, seed=seed, resamples=resamples,
                            bootstrap_over=bootstrap_over)


def __getattr__(name: str):
    """The comparison's result type and constants, computed in :mod:`pcprint.calibrate.compare`,
    are still importable from here (``from pcprint.api import CompareResult``)."""
    if name in _FROM_COMPARE:
        return getattr(calibrate_compare, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


#: the names :mod:`pcprint.calibrate.compare` holds that this module answers for
_FROM_COMPARE = ("CompareResult", "COMPARE_CURVE_MARGIN", "COMPARE_CURVE_POINTS", "OUTLIER_DB")


# ---- the resin library ----------------------------------------------------------------


def resins(printer: str | None = None, layer_height_mm: float | None = None) -> list[dict[str, Any]]:
    """One summary row per resin library entry (:mod:`pcprint.resins`), sorted by name:
    ``name, title, code, family``, the five material values (``modulus_pa``,
    ``viscosity_pa_s``, ``lamella_density_kg_m3``, ``fluid_density_kg_m3``,
    ``poisson_ratio``), ``e_over_mu_per_s`` (E/mu: the corner rises with it),
    ``confidence`` (value key -> P/S/I/U) and ``printers`` (profile -> layer heights, mm).
    With ``printer`` (a profile name; unknown -> SpecError at ``printer``), only the
    resins it runs, at ``layer_height_mm`` if given."""
    if printer is not None:
        printers.load_profile(printer)  # an unknown printer is bad input, not an empty list
        keep = set(pcprint_resins.accepted_by(printer, layer_height_mm))
    else:
        keep = set(pcprint_resins.names())
    rows = []
    for r in pcprint_resins.all_resins():
        if r.name not in keep:
            continue
        row: dict[str, Any] = {"name": r.name, "title": r.title, "code": r.code, "family": r.family}
        row.update({k: v.value for k, v in r.values.items()})
        row["e_over_mu_per_s"] = r.e_over_mu
        row["confidence"] = {k: v.confidence for k, v in r.values.items()}
        row["printers"] = {p: list(h) for p, h in sorted(r.printers.items())}
        rows.append(row)
    return rows


def resin(name: str) -> dict[str, Any]:
    """One resin library entry with every value's unit, state, sources, confidence and
    note, its printers and its source list (unknown name -> SpecError at ``resin``); ``lab``
    (file, sha256, date, specimens) when the entry is a lab's (docs/coupons.md)."""
    out = pcprint_resins.get(name).to_dict()
    lab_entry = calibrate_lab.entry_provenance("resins", name)
    if lab_entry is not None:  # a lab's own entry (--data-dir): which file, its hash and date
        out["lab"] = lab_entry
    return out


# ---- calibration and uncertainty (docs/calibration.md) ---------------------------------------
def fit(design: Design, free: Sequence[str], freq_hz, measured_db, weights=None, *,
        weights_label: str | None = None, offsets_by=None):
    """Fit the ``free`` spec values (``PATH`` or ``PATH=LO..HI``) of ``design`` to a measured
    transmittance in dB at ``freq_hz``: weighted least squares in dB, within bounds.
    ``offsets_by`` (a specimen label per point, e.g. ``Measurements.specimen``): fit each
    specimen's dB level too (data of unknown absolute scale, raw channels); reported as
    ``offsets_db``. Returns :class:`pcprint.calibrate.fit.FitResult` (values, standard
    errors, correlation, ``identifiable``). Bad ``free`` texts raise SpecError (exit 2)."""
    frees = [calibrate_fit.parse_free(text, design) for text in free]
    return calibrate_fit.fit_design(design, frees, freq_hz, measured_db, weights, weights_label=weights_label,
                           offsets_by=offsets_by)


def calibrated_spec(design: Design, result, *, data: str | None = None, output: str | None = None) -> str:
    """The text of the calibrated spec: ``design``'s spec file round-tripped (comments kept)
    with its ``--set`` overrides and the fitted values of ``result`` in place, each commented
    with its standard error, its ``expect:`` block dropped (computed for the uncalibrated
    design); with ``output`` (the file it goes to), named after that file's stem. It loads
    back (:func:`load`) to the fitted design (with that name)."""
    return calibrated.calibrated_spec_for(read_text(design.source or "<spec>"), design, result, data=data, output=output)


def sensitivity(design: Design, *, ranges: Sequence[str] = (), samples: int = 256, seed: int = 0):
    """Elasticities d ln f_c / d ln p (and of the static level) of every numeric field the
    model reads, sorted by size (:class:`pcprint.calibrate.sensitivity.Sensitivity`). With
    ``ranges`` (``PATH=LO..HI``), also Sobol indices over them (needs SALib: the
    ``sensitivity`` extra; ImportError without it)."""
    parsed = [calibrate_sensitivity.parse_range(text, design) for text in ranges]
    result = calibrate_sensitivity.elasticities(design)
    if parsed:
        result.global_ = calibrate_sensitivity.sobol(design, parsed, samples=samples, seed=seed)
    return result


def uncertainty(design: Design, spreads: Sequence[str], freq_hz=None, *, samples: int = 1000, seed: int = 0,
                nominal_corner_hz: float | None = None):
    """Monte Carlo spread of the response for ``spreads`` (``PATH=20%``, ``PATH=±20%``):
    :class:`pcprint.calibrate.uncertainty.Uncertainty` (the corner's 95 % interval, the
    band of |T| in dB). Bad texts raise SpecError (exit 2)."""
    parsed = [calibrate_uncertainty.parse_uncertainty(text, design) for text in spreads]
    return calibrate_uncertainty.monte_carlo(design, parsed, freq_hz, samples=samples, seed=seed,
                            nominal_corner_hz=nominal_corner_hz)


def add_uncertainty(report_dict: dict[str, Any], result) -> dict[str, Any]:
    """Put a Monte Carlo result into a report's ``response`` section (only adds keys:
    ``corner_hz_ci95`` and ``uncertainty``)."""
    summary = result.summary()
    report_dict["response"]["corner_hz_ci95"] = summary["corner_hz_ci95"]
    report_dict["response"]["uncertainty"] = summary
    return report_dict


# ---- inverse design ----------------------------------------------------------------------------
#: the keys of ``DesignResult.to_dict()["as_printed"]``: the full slice of the winner
#: (:func:`as_printed`) and, searched on the printed part, the closed form's corner beside it
AS_PRINTED_KEYS = ("cad_corner_hz", "corner_hz", "moved_pct", "fluid_ml", "fast_corner_hz", "fast_vs_slice_pct",
                   "exposure")


@dataclass
class DesignResult:
    """What :func:`design` found: the verified spec (its text, its Design, the whole
    :class:`MakeResult` of its build) and what the search measured.

    ``to_dict()`` is the ``--json`` object: ``target``, ``achieved`` (``corner_hz``,
    ``rms_db`` for a match, ``error_pct`` for a corner), ``objective`` (``name``, ``value``,
    ``unit``), ``spec_path``, ``binding`` (rule ids at their limit), ``margin_pct`` (the
    margin every free size keeps from every rule), ``binding_margins`` (each binding rule:
    the least change of one free size that breaks it, ``margin_pct``, ``field``,
    ``direction``), ``margin_cost`` (what the margin costs the winner,
    :func:`pcprint.inverse.margin_cost_dict`: the search at ``--margin-pct 0`` when the winner
    sits on a limit of the margin; None at margin 0), ``at_range_end``
    (free fields at an end of their range), ``evaluated`` (designs run through the model),
    ``rules_checked``, ``seconds``, ``free``, ``top`` (the best distinct candidates),
    ``curve`` (the static level, the highest level, each stop band's attenuation, and
    the margin on each constraint, in dB; the constraints are in ``target.constraints``)
    ``rejected_by_mesh`` (candidates the mesh rules refused before the winner),
    ``rejected_by_trust`` (under ``trust="inside"``: those the finite-element trust check,
    run on the winner only, found outside the region before the winner), ``trust``
    (the winner's trust verdict, :func:`pcprint.physics.trust.assess`), ``trust_mode`` (the
    search's ``trust``), ``corner_interval`` (its corner's 95 % interval under the resin's
    and the printer's uncertainty) and ``max_spread_pct`` (the search's ceiling on the
    printer's part of that interval, ``parts.printer.spread_pct``; None: none) and ``robust``
    (whether the narrowest such interval among the candidates on target won);
    ``layer_height_mm`` (the winner's: a free resin's own); with a free resin, ``resins``
    (``searched``: each resin's ``name`` and ``layer_height_mm``, ``own_layer_height``
    where the --from spec's ``from_layer_height_mm`` is not one it runs at; ``left_out``:
    each library resin not searched, ``name`` and ``reason``)."""

    spec_path: str
    spec_text: str
    design: Design
    made: MakeResult
    search: Any
    winner: Any
    binding: list[str]
    at_range_end: list[str]
    rejected_by_mesh: list[dict[str, Any]]
    seconds: float
    command: str | None = None
    trust: dict[str, Any] | None = None  # the winner's trust verdict (finite elements included when installed)
    corner_interval: dict[str, Any] | None = None  # its corner's 95 % interval (resin and printer)
    trust_mode: str = "inside"  # the search's --trust
    #: with ``design(as_printed=True)``: :func:`as_printed` of the winner
    as_printed: dict[str, Any] | None = None
    max_spread_pct: float | None = None  # the search's --max-spread-pct (None: no such constraint)
    rejected_by_trust: list[dict[str, Any]] = field(default_factory=list)  # --trust inside: the FE check refused
    robust: bool = False  # the search's --robust (the narrowest printer interval among the candidates won)

    def to_dict(self) -> dict[str, Any]:
        s, w = self.search, self.winner
        cad = self.made.response.corner_hz
        printed = self.as_printed
        on_printed = self.geometry == "printed" and printed is not None
        achieved: dict[str, Any] = {"corner_hz": printed["corner_hz"] if on_printed else cad}
        if on_printed:
            achieved["cad_corner_hz"] = cad
        if s.target.kind == "match":
            achieved["rms_db"] = w.rms_db
        else:
            achieved["error_pct"] = 100.0 * (achieved["corner_hz"] / s.target.corner_hz - 1.0)
        return {
            "target": s.target.to_dict(),
            "achieved": achieved,
            "objective": {"name": s.objective, "value": round(w.objective, 9), "unit": srch.OBJECTIVES[s.objective]},
            "spec_path": self.spec_path,
            "printer": self.design.printer,
            "binding": self.binding,
            "margin_pct": self.margin_pct,
            "binding_margins": self.binding_margins,
            "at_range_end": self.at_range_end,
            "limits_at_edge": srch.limits_at_edge(self.binding, self.at_range_end, w.curve),
            "margin_cost": srch.margin_cost_dict(s.margin_cost, w, s.rules, s.target.kind, s.objective),
            "evaluated": s.evaluated,
            "rules_checked": s.rules_checked,
            "seconds": self.seconds,
            "free": [f.label() for f in s.space.frees],
            "values": w.to_dict(s.objective)["values"],
            "layer_height_mm": self.design.print.layer_height_mm,
            **({"resins": s.space.resin_report()} if s.space.resin_report() is not None else {}),
            "curve": w.curve,
            "top": [{**c.to_dict(s.objective), "rank_reason": why} for c, why in
                    zip(s.candidates[: max(1, self._top)], srch.rank_reasons(s.candidates[: max(1, self._top)],
                                                                             s.objective, robust=self.robust))],
            "rejected_by_mesh": self.rejected_by_mesh,
            "rejected_by_trust": self.rejected_by_trust,
            "command": self.command,
            "trust": self.trust,
            "trust_mode": self.trust_mode,
            "corner_interval": self.corner_interval,
            "max_spread_pct": self.max_spread_pct,
            "robust": self.robust,
            "tool": versions.versions(),
            **({"as_printed": {k: printed[k] for k in AS_PRINTED_KEYS if k in printed}} if printed is not None else {}),
            "geometry": self.geometry,
        }

    _top: int = 1
    geometry: str = "cad"  # what the search held the target on: "printed" or "cad" (--geometry)
    binding_margins: list[dict[str, Any]] = field(default_factory=list)
    margin_pct: float = 0.0


def design(request: "srch.DesignRequest | None" = None, /, *, on_stage: Callable[[str], None] | None = None,
           should_stop: Callable[[], bool] | None = None, **options: Any) -> DesignResult:
    """Inverse design: the printable spec that reaches a target (a -3 dB point
    ``corner_hz`` within ``tolerance_pct``, or the response of ``match`` - a spec or a CSV
    of ``freq_hz, transmittance_db`` - over ``band``) with the least ``minimize``
    (diameter, resin, fluid or length), searching the ``free`` fields (``PATH=LO..HI``;
    default: layer count, gap, wall, core radius, length, tie diameter) of ``from_spec``
    plus ``overrides`` on ``printer`` (default: the spec's).

    ``request`` is a :class:`pcprint.inverse.DesignRequest` (every option of ``pcprint
    design``, validated when made); without one, the keyword ``options`` make it (the same
    names: ``output=``, ``corner_hz=``, ...).

    Constraints on the whole curve: ``stopband`` (``HZ=DB`` texts: at least DB of
    attenuation at HZ; none given and a corner target: at least 20 dB at a tenth of it;
    ``["none"]``: none), ``max_peak_db`` (default 1 dB: no level above it), and no peak
    or static level within 0.5 dB of -3.01 dB (a curve that only grazes it).

    The search (:mod:`pcprint.inverse`) ranks printable candidates with the vectorised
    model and the spec rules; each, best first, is written as a spec (text), loaded back,
    and made (:func:`make`: spec rules, build, mesh rules, response, verified bytes) until
    one passes every rule; ``trust="inside"`` (the default) admits only candidates inside the
    lumped model's trust region (:mod:`pcprint.physics.trust`), ``"any"`` every one; ``max_spread_pct``
    admits only candidates whose corner's 95 % interval under the printer's dimensional
    tolerance is at most that wide (% of the corner), ``robust`` makes the narrowest of the
    candidates on target win; nothing is written to disk (``result.spec_text`` and
    ``result.made`` hold it). Raises SpecError (exit 2) for bad input and
    :class:`pcprint.inverse.TargetError` (exit 1) for a target out of reach.

    ``on_stage(name)`` is called as each stage starts; ``should_stop()`` is asked before
    every batch of the search's model, and true stops it mid-stage
    (:class:`pcprint.inverse.SearchStopped`)."""
    t0 = time.perf_counter()
    stage = on_stage or (lambda _name: None)
    stage("search")
    if request is not None and options:
        raise TypeError("design() takes a request or keyword options, not both")
    req = request if request is not None else srch.DesignRequest.of(**options)
    source_path, source_text = loader.resolve_spec(req.from_spec, req.preset_dirs)
    base = loader.parse_design(source_text, source_path, req.all_overrides, mesh=False)
    frees = req.frees(base)
    target = req.target(lambda ref: _match_reference(ref, req))
    result = srch.search(base, frees, target, objective=req.minimize, seed=req.seed, allow_warnings=req.allow_warnings,
                         top=req.top, samples=req.draws, margin_pct=req.margin_pct, trust=req.trust,
                         max_spread_pct=req.max_spread_pct, robust=req.robust, spread=_printer_spread(),
                         geometry=req.geometry, should_stop=should_stop)
    with shared_slices():  # the winner's slices (as printed, its interval's) cut its layers once
        found = srch.verify_candidates(result, req, source=(source_path, source_text), steps=_design_steps(req.seed),
                                       stage=stage)
    return DesignResult(req.output, found.text, found.design, found.made, result, found.candidate, found.binding,
                        found.at_range_end, found.rejected_by_mesh, time.perf_counter() - t0, req.command, _top=req.top,
                        binding_margins=found.margins, margin_pct=req.margin_pct, trust=found.trust,
                        corner_interval=found.corner_interval, trust_mode=req.trust,
                        max_spread_pct=req.max_spread_pct, robust=req.robust,
                        rejected_by_trust=found.rejected_by_trust, as_printed=found.as_printed, geometry=req.geometry)


def _match_reference(ref: str, req) -> tuple[Any, Any]:
    """``--match``'s target curve over its band: a CSV's points, or a spec's response."""
    lo_hi = req.band_hz
    if Path(ref).suffix.lower() == ".csv":
        return target_csv.read_target_csv(ref, lo_hi)
    design_ = load(ref, preset_dirs=req.preset_dirs, mesh=False)
    f_hz = np.logspace(math.log10(lo_hi[0]), math.log10(lo_hi[1]), srch.MATCH_POINTS)
    return f_hz, respond(design_, f_hz).db


def _design_steps(seed: int = 0):
    """What the candidate loop of :func:`pcprint.inverse.verify_candidates` calls above the
    kernel: the spec writer, the make chain, the trust verdict, the slice and the interval."""
    return srch.Steps(
        header=designed_spec.header_lines, spec_text=designed_spec.spec_text,
        parse=loader.parse_design, make=lambda d: make(d, outputs=(), on_stage=None),
        trust=lambda d, corner: physics_trust.assess(_with_fe_solver(d, wanted=True), fe=True, corner_hz=corner),
        as_printed=lambda d, part: as_printed(d, part=part),
        interval=lambda d, corner: calibrate_uncertainty.corner_interval(d, seed=seed, nominal_corner_hz=corner),
        printed_interval=lambda d, printed, part: printed_interval(d, printed, part=part, seed=seed))


def _printer_spread():
    """The printer's part of the corner interval, for the search's --max-spread-pct/--robust."""

    return srch.Spread(spread_pct=calibrate_uncertainty.printer_spread_pct,
                       printed_sizes=calibrate_uncertainty.printed_sizes,
                       exposure_spreads=calibrate_uncertainty.exposure_spreads)


# ---- the part as printed: slice and expose (docs/printing.md) ---------------------------------
#: a layer image is refused above this many pixels (the raster, not the part, sets the work)
@dataclass
class SliceRun:
    """What :func:`slice_design` ran: the make stages (``made``; its ``check`` holds the slice
    rules' findings too), the :class:`pcprint.slicing.SliceResult` (``sliced``, None when
    the table rules stopped it) and the profile."""

    made: MakeResult
    sliced: Any = None
    profile: Any = None

    @property
    def stopped_at(self) -> str | None:
        return self.made.stopped_at

    def to_dict(self) -> dict[str, Any]:
        check = self.made.findings_check
        out: dict[str, Any] = {"name": self.made.design.name, "printer": self.profile.name if self.profile else None}
        if self.sliced is not None:
            out.update(self.sliced.to_dict())
        out["design_rules"] = check.to_dict() if check is not None else None
        used = calibrate_lab.provenance(self.made.design)  # the lab entries the exposure model read
        if used:
            out["lab"] = used
        out["tool"] = versions.versions()
        return out


def exposure(design: Design, *, printer: str | None = None, resin: str | None = None,
             layer_height_mm: float | None = None, pixel_mm: float | None = None):
    """The :class:`pcprint.slicing.ExposureModel` for ``design`` (on ``printer``, in ``resin``)."""

    return slicing.exposure_model(design, checks.resolve_profile(design, printer), resin=resin, layer_height_mm=layer_height_mm,
                          pixel_mm=pixel_mm)


def refuse_unsliceable(design: Design) -> None:
    """SpecError at ``print.orientation`` for a part laid with its axis horizontal: the
    slicer measures every cavity and wall as a band of radii about the build axis, which
    holds only for a vertical axis (a horizontal part's layers cut its annuli lengthwise),
    so slicing it as if vertical would report another part's numbers."""
    if design.print.orientation != "axis-vertical":
        raise design.spec_error("print.orientation",
                                f"{design.print.orientation} cannot be sliced",
                                "axis-vertical: pcprint slices a part standing on its axis")


def slice_part(part, model, profile, *, keep_images: bool = False, on_layer: Callable[[int, int], None] | None = None):
    """Slice and expose a built ``part`` with ``model`` (:func:`exposure`); refuses work over
    the bounds of :mod:`pcprint.slicing.bounds` (SpecError at the option that set it)."""

    d = part.design
    refuse_unsliceable(d)
    slicing_bounds.refuse_slice_work(d, model, keep_images=keep_images)
    return slicing.slice_part(part, model, z_overcure_allowance_mm=profile.value("z_overcure_allowance"),
                  keep_images=keep_images, on_layer=on_layer)


def slice_design(design: Design, *, printer: str | None = None, resin: str | None = None,
                 layer_height_mm: float | None = None, pixel_mm: float | None = None, force: bool = False,
                 keep_images: bool = False, on_stage: Callable[[str], None] | None = None,
                 on_layer: Callable[[int, int], None] | None = None, image_option: str = "-o") -> SliceRun:
    """Spec rules -> build (verified) -> mesh rules -> slice and expose -> every rule again
    with the slice rules. Table-rule errors stop before slicing unless ``force`` (as
    ``build`` does: slicing a design the table refuses is how a rule is tested). The work is
    counted first (:mod:`pcprint.slicing.bounds`; ``image_option`` names the option that
    asked for ``keep_images`` in its message)."""
    stage = on_stage or (lambda _name: None)
    refuse_unsliceable(design)  # before the build: nothing to wait for
    profile = checks.resolve_profile(design, printer)
    model = exposure(design, printer=printer, resin=resin, layer_height_mm=layer_height_mm, pixel_mm=pixel_mm)
    slicing_bounds.refuse_slice_work(design, model, keep_images=keep_images, image_option=image_option,
                                     layer_option=None if layer_height_mm is None else "--layer-height")
    if layer_height_mm is not None:
        # the layers sliced are the layers checked: the table's layer-height rule (and the
        # layer grid) see the height the part is cut at, not the spec's
        design = dataclasses.replace(design, print=dataclasses.replace(design.print, layer_height_mm=layer_height_mm),
                                     overridden={**design.overridden,
                                                 "print.layer_height_mm": f"--layer-height {layer_height_mm:g}"})
    made = make(design, force=force, response=False, printer=printer, on_stage=stage)
    run = SliceRun(made=made, profile=profile)
    if made.stopped_at is not None:
        return run
    stage("slice")
    run.sliced = slice_part(made.part, model, profile, keep_images=keep_images, on_layer=on_layer)
    stage("slice rules")
    made.check = check_sliced(design, made.part, run.sliced, printer=printer)
    return run


def check_sliced(design: Design, part, sliced, *, printer: str | None = None):
    """Every rule (spec, mesh and the slice rules on ``sliced``)."""
    return checks.run_checks(design, part=part, printer=printer, sliced=sliced)


def layer_files(run: SliceRun, *, zip_path: str | None = None, png_dir: str | None = None) -> list[tuple[str, bytes]]:
    """The bytes of the layer images: one zip (``config.ini``, ``slice.json``, one PNG per
    layer named by its number and z) or one PNG per layer in ``png_dir``."""
    s = run.sliced
    names = [(layers.layer_name(j, z), layers.png_bytes(s.images[j])) for j, z in enumerate(s.z_mm)]
    if png_dir is not None:
        return [(os.path.join(png_dir, n), data) for n, data in names]
    config = layers.config_ini(name=run.made.design.name, layer_height_mm=s.model.layer_height_mm, layers=len(s.z_mm),
                               pixel_mm=s.grid.pixel_mm, width_px=s.grid.nx, height_px=s.grid.ny,
                               printer=s.model.printer, resin=s.model.resin)
    return [(zip_path, layers.archive_bytes(names, config, jsonio.dumps(run.to_dict()).encode("utf-8")))]


def shared_slices():
    """A context in which the slices of one built part at one layer height (its
    :func:`as_printed` slice and the two of its :func:`printed_interval`) cut, rasterise and
    blur its layers once (:func:`pcprint.slicing.shared_layers`); each slice's numbers are
    those it has alone. What it keeps (at most ``pcprint.slicing.slicer.SHARED_BYTES``) is
    dropped on leaving it."""
    return slicing.shared_layers()


def printed_interval(design: Design, as_printed_result: dict[str, Any], *, part=None, printer: str | None = None,
                     samples: int | None = None, seed: int = 0) -> dict[str, Any]:
    """The 95 % interval of the printed part's -3 dB point (``as_printed_result`` is
    :func:`as_printed`'s): centred on it, its printer part carrying the exposure
    constants, each moved by one more slice (:func:`pcprint.calibrate.uncertainty.corner_interval`)."""

    corner = as_printed_result.get("corner_hz")
    elasticities = None
    if corner is not None:
        part = part if part is not None else build(design)
        profile = checks.resolve_profile(design, printer)
        with shared_slices():  # the slices with each constant moved cut the part's layers once
            elasticities = calibrate_uncertainty.exposure_elasticities(design, part, exposure(design, printer=printer),
                                                                       profile, corner)
    return calibrate_uncertainty.corner_interval(
        design, samples=samples, seed=seed, profile=printer, nominal_corner_hz=respond(design).corner_hz,
        as_printed={"corner_hz": corner, "exposure_elasticities": elasticities} if corner is not None else None)


def as_printed(design: Design, *, printer: str | None = None, resin: str | None = None,
               pixel_mm: float | None = None, freq_hz=None, sliced=None, part=None) -> dict[str, Any]:
    """The frequency model of the part the printer makes next to the CAD's
    (docs/printing.md section 7): the design is built and sliced (unless ``sliced`` is
    given), each cavity's as-printed liquid becomes the model's gap and span, and both
    -3 dB points are returned with how far it moved, and the as-printed curve (``curve``:
    ``freq_hz``, ``magnitude``, ``db``, ``phase_deg``; the stop band can be read on it).
    ``corner_hz`` is None, with a ``reason``, when a cavity cures shut."""
    return as_printed_response(design, printer=printer, resin=resin, pixel_mm=pixel_mm, freq_hz=freq_hz,
                               sliced=sliced, part=part)[0]


def as_printed_response(design: Design, *, printer: str | None = None, resin: str | None = None,
                        pixel_mm: float | None = None, freq_hz=None, sliced=None, part=None):
    """:func:`as_printed` and the as-printed :class:`pcprint.physics.Response` (None when a
    cavity cures shut), named ``NAME_as_printed``."""
    if sliced is None:
        refuse_unsliceable(design)
        part = part if part is not None else build(design)
        sliced = slice_part(part, exposure(design, printer=printer, resin=resin, pixel_mm=pixel_mm),
                            checks.resolve_profile(design, printer))
    printed, info = slicing_as_printed.as_printed_design(design, sliced)
    cad = respond(design, freq_hz=freq_hz).corner_hz
    out: dict[str, Any] = {"cad_corner_hz": cad, "corner_hz": None, "moved_pct": None, **info}
    resp = None
    if printed is not None:
        resp = respond(dataclasses.replace(printed, name=f"{design.name}_as_printed"), freq_hz=freq_hz)
        out["corner_hz"] = resp.corner_hz
        if resp.corner_hz is not None and cad:
            out["moved_pct"] = 100.0 * (resp.corner_hz / cad - 1.0)
        out["curve"] = {"freq_hz": resp.freq_hz.tolist(), "magnitude": resp.magnitude.tolist(), "db": resp.db.tolist(),
                        "phase_deg": resp.phase_deg.tolist()}
    out["fluid_ml"] = {"designed": sum(c.designed_volume_mm3 for c in sliced.cavities) / 1000.0,
                       "as_printed": sum(c.as_printed_volume_mm3 for c in sliced.cavities) / 1000.0}
    out["exposure"] = sliced.model.to_dict()
    return out, resp


# ---- a lab's own constants (docs/coupons.md) ------------------------------------------------
def calibrate(sheet_paths: Sequence[str], *, date: str | None = None) -> tuple[list[tuple[str, bytes]], dict[str, Any]]:
    """Filled coupon sheets -> the lab data folder's files (relative path, bytes) and its
    manifest (``fits``: every constant with its 95 % interval). SpecError (exit 2) for a bad
    sheet; nothing is written here."""
    sheets = calibrate_lab.read_sheets(sheet_paths)
    fits = calibrate_lab.fit_sheets(sheets, exposure_prior=calibrate_uncertainty.exposure_spreads)
    when = date if date is not None else time.strftime("%Y-%m-%d", time.gmtime())
    return calibrate_lab.folder_files(sheets, fits, date=when, version=versions.versions()["pcprint"])


def open_lab(folders: Sequence[str], option: str = "--data-dir") -> tuple[Path, ...]:
    """Check lab data folders (SpecError, exit 2, naming the file and key) and return them in
    order, for :func:`pcprint.datapath.using`."""
    return calibrate_lab.open_folders(folders, option)
