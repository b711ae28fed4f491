"""The human summaries both front-ends print: the tables and lines of ``pcprint response``
and ``pcprint compare`` (stderr) and the studio's page (the same text), from the reports'
JSON. Plain text formatting: no computing, no I/O, so every room above the kernel can use it."""

from __future__ import annotations

import math


def plain_decimals(x: float, decimals: int) -> str:
    """``x`` rounded to ``decimals`` places (negative: to tens, hundreds...), no exponent."""
    if decimals >= 0:
        return f"{x:.{decimals}f}"
    return f"{round(x, decimals):.0f}"


def format_g(x: float | None, sig: int = 4) -> str:
    """``x`` to ``sig`` significant digits for a human summary, as ``:.4g`` but without
    exponent notation for magnitudes in 1e-3..1e6 (12345 Hz -> "12340", not "1.234e+04")."""
    if x is None:
        return "none"
    if x == 0 or not math.isfinite(x) or not 1e-3 <= abs(x) < 1e6:
        return f"{x:.{sig}g}"
    places = sig - 1 - math.floor(math.log10(abs(x)))
    text = plain_decimals(round(x, places), max(places, 0))
    return text.rstrip("0").rstrip(".") if "." in text else text


def fmt(x, spec: str = ".4g", unit: str = "") -> str:
    """``x`` in ``spec`` with ``unit``; ``-`` for None (no crossing)."""
    return "-" if x is None else f"{x:{spec}}{unit}"


def interval_line(ci: dict) -> str:
    """The corner's 95 % interval under the resin's and the printer's uncertainty, one line."""
    c = ci["corner_hz_ci95"]
    what = "printed part" if ci.get("centre") == "as-printed" else "resin and printer"
    if ci.get("reason"):
        return f"-3 dB point 95 % interval: none ({ci['reason']})"
    if c is None:
        return f"-3 dB point 95 % interval ({what}): none (no draw has a -3 dB point)"
    parts = ci["parts"]

    def pct(name):
        w = parts.get(name, {}).get("spread_pct")
        return "-" if w is None else f"{w:.0f} %"

    src = ci["sources"]
    printer = f"{src['printer']} tolerance" if src["printable"] else f"not printable on {src['printer']}: no tolerance"
    if "exposure" in parts:
        printer += " and exposure constants"
    # some draws can have a corner when the design itself has none (it peaks just below the level)
    width = ("the design itself has none" if ci["spread_pct"] is None
             else f"width {ci['spread_pct']:.0f} % of the corner")
    err = ci.get("ends_mc_error_pct")
    draws = f"{ci['samples']} draws, seed {ci['seed']}"
    if err:
        draws += f", ends' Monte Carlo error {max(err):.1f} %"
    centre = (f"; centred on the as-printed {format_g(ci['corner_hz_nominal'])} Hz (CAD {format_g(ci['cad_corner_hz'])} Hz)"
              if ci.get("centre") == "as-printed" else "")
    exposure = f", exposure alone {pct('exposure')}" if "exposure" in parts else ""
    form = parts.get("model_form")
    with_form = form is not None and form.get("corner_hz_ci95") is not None
    what_form = " and the model form" if with_form else ""
    return (f"-3 dB point 95 % interval (resin {src['resin'] or 'unknown'} and {printer}{what_form}): "
            f"{format_g(c[0])}-{format_g(c[1])} Hz, {width} "
            f"(resin alone {pct('resin')}, printer alone {pct('printer')}{exposure}; {draws}){centre}"
            + (model_form_words(ci) if form is not None else ""))


def model_form_words(ci: dict) -> str:
    """The end of the interval's line: the model-form part (the whole part's corner against
    the lumped one, from the arbiter sample), or why there is none."""
    form = ci["parts"]["model_form"]
    if form.get("corner_hz_ci95") is None:
        return f"; model form: none, {form['reason']}"
    lo, hi = form["factor"]
    without = ci.get("without_model_form", {}).get("corner_hz_ci95")
    alone = f", {format_g(without[0])}-{format_g(without[1])} Hz without it" if without else ""
    return (f"; model form: the whole part's corner (oval load) {lo:.2f}-{hi:.2f} x the lumped one over "
            f"{form['designs']} sampled designs{alone}")


def temperature_line(rep: dict) -> str | None:
    """The operating temperature and the viscosity used at it, when the spec gives one."""
    t = rep.get("temperature")
    if not t or not t["given"]:
        return None
    src = {"default": "the generic acrylate value, confidence U", "spec": "the spec's"}.get(
        t["activation_energy_source"], t["activation_energy_source"])
    return (f"fluid at {t['temperature_c']:g} degC: viscosity {format_g(t['viscosity_pa_s'])} Pa s used "
            f"({format_g(t['viscosity_reference_pa_s'])} Pa s at {t['reference_temperature_c']:g} degC; Arrhenius, "
            f"Ea {t['activation_energy_j_mol'] / 1000:.4g} kJ/mol from {src}; moduli not temperature-dependent)")


def response_lines(reports: list[dict]) -> list[str]:
    """The human table (stderr): one row per spec."""
    head = f"{'name':<14} {'-3 dB [Hz]':>11} {'static [dB]':>11} {'peak [dB]':>9} {'at [Hz]':>9} {'upper -3 dB [Hz]':>16} {'fluid [mL]':>10}"
    rows = [head]
    for rep in reports:
        r = rep["response"]
        fluid = rep.get("fluid", {}).get("total_ml")
        rows.append(
            f"{rep['name']:<14} {fmt(r['corner_hz']):>11} {fmt(r['static_db'], '.1f'):>11} "
            f"{fmt(r['peak_db'], '.2f'):>9} {fmt(r['peak_hz']):>9} {fmt(r['upper_corner_hz']):>16} "
            f"{fmt(fluid, '.4g'):>10}"
        )
        for res in r["resonances"]:
            rows.append(f"{'':<14} resonance {res['f_n_hz']:.4g} Hz, zeta {res['zeta']:.3g}")
        if rep.get("model", {}).get("formulas") == "paper":
            rows.append(f"{'':<14} NOTE: the paper's printed formulas (R, H for R^2, H^3): "
                        "dimensionally inconsistent, comparison only")
    rows.append(f"reference: {reports[0]['response']['reference']}" if reports else "")
    return rows


def signed_db(x: float) -> str:
    """A signed level to 0.01 dB, never "-0.00" (a least-squares mean is 0 to rounding)."""
    return f"{round(x, 2) + 0.0:+.2f}"


def compare_lines(res: dict) -> list[str]:
    """``pcprint compare``'s human summary (stderr) of its JSON result."""
    d = res["data"]
    norm = d["normalisation"]
    masked = (f" ({len(d['masked_rows'])} masked: {d['mains_hz']:g} Hz and harmonics ± {d['mains_width_hz']:g} Hz)"
              if d["mains_hz"] else "")
    n_spec = len(d["specimens"])
    lines = [f"{res['name']} vs {d['source']}: {d['kind']} data, {n_spec} specimen{'s' if n_spec != 1 else ''}, "
             f"{res['points']} point{'s' if res['points'] != 1 else ''}, "
             f"{d['freq_range_hz'][0]:.4g}-{d['freq_range_hz'][1]:.4g} Hz{masked}"]
    if norm:
        how = {"model_fit": "model", "highest": "highest", "model": f"model:{norm.get('frequency_hz', 0):g}",
               "factor": f"factor:{norm.get('factor', 0):g}"}[norm["method"]]
        lines.append(f"normalised ({how}): {norm['assumes']}")
    else:
        lines.append("normalised: no (the file's transmittance is |X0/XN| as given)")
    mc = res["measured_corner_hz"]
    bs = mc["bootstrap"]
    ci = mc["ci95"]
    ci_text = f"95 % CI {ci[0]:.4g}-{ci[1]:.4g} Hz" if ci else (
        mc.get("note") or f"no interval: {bs['no_crossing']} of {bs['resamples']} resamples gave no crossing")
    model = f"model {fmt(res['model_corner_hz'])} Hz" if res["model_corner_hz"] is not None else "model none"
    if mc["value"] is None:
        lines.append(f"-3 dB point: {model}, measured none ({mc['note']})")
    else:
        lines.append(f"-3 dB point: {model}, measured {mc['value']:.4g} Hz "
                     f"({ci_text}; bootstrap over {bs['over']}, {bs['resamples']} resamples, seed {bs['seed']})")
        if bs["no_crossing"] and ci:
            lines.append(f"  {bs['no_crossing']} of {bs['resamples']} resamples gave no crossing (left out of the "
                         "interval)")
    lines.append(f"deviation from the model: rms {res['rms_db']:.2f} dB, max {res['max_db']:.2f} dB at "
                 f"{res['max_at_hz']:.4g} Hz, mean {signed_db(res['mean_db'])} dB")
    lines.append(f"{'specimen':<12} {'points':>6} {'rms [dB]':>9} {'max [dB]':>9} {'mean [dB]':>9} {'-3 dB [Hz]':>11}"
                 + ("  model where normalised" if norm and norm["method"] in ("highest", "model") else "")
                 + ("  cable [C/m]" if norm and norm["method"] == "model_fit" else ""))
    # model: the fitted scale is the cable's sensitivity estimate, ratio / |T| = 10^(-scale_db / 20)
    fitted = {r["specimen"]: r["scale_db"] for r in norm.get("per_specimen", [])} if norm.get("method") == \
        "model_fit" else {}
    for p in res["per_specimen"]:
        row = (f"{p['specimen'] or '-':<12} {p['points']:>6} {p['rms_db']:>9.2f} {p['max_db']:>9.2f} "
               f"{signed_db(p['mean_db']):>9} {fmt(p['measured_corner_hz']):>11}")
        if "model_db_there" in p:
            row += f"  {p['model_db_there']:+.2f} dB at {p['normalised_at_hz']:.4g} Hz"
        if p["specimen"] in fitted:
            row += f"  {10 ** (-fitted[p['specimen']] / 20):>11.2e}"
        lines.append(row)
    for o in res.get("outliers", []):
        what = "mean deviation" if o["statistic"] == "mean_db" else "rms deviation"
        lines.append(f"warning: specimen {o['specimen']}: {what} {signed_db(o['value_db'])} dB, more than "
                     f"{o['limit_db']:g} dB from the specimens' median {signed_db(o['median_db'])} dB (check its "
                     "mounting, cable and data)")
    gate = res["gate"]
    if gate is not None:
        verdict = "pass" if gate["passed"] else "FAIL"
        op = "<=" if gate["passed"] else ">"
        lines.append(f"gate: rms {res['rms_db']:.2f} dB {op} --max-rms-db {gate['max_rms_db']:g}: {verdict}")
    return lines


def as_printed_lines(rep: dict) -> list[str]:
    """The human lines of ``pcprint response --as-printed``: the printed part's -3 dB point
    beside the CAD's, then its interval (``rep``: one report with ``as_printed``)."""
    a, name = rep["as_printed"], rep["name"]
    if a["corner_hz"] is None:
        lines = [f"{name}: as printed: no -3 dB point ({a.get('reason', 'none in the band')}); "
                 f"CAD {format_g(a['cad_corner_hz'])} Hz"]
    else:
        lines = [f"{name}: -3 dB point as printed {format_g(a['corner_hz'])} Hz, CAD {format_g(a['cad_corner_hz'])} Hz "
                 f"(moved {a['moved_pct']:+.2f} %); fluid {a['fluid_ml']['as_printed']:.4g} mL as printed of "
                 f"{a['fluid_ml']['designed']:.4g} mL"]
    if "corner_interval" in a:  # the printed part's interval, after its corner
        lines.append(f"{name}: as printed: " + interval_line(a["corner_interval"]))
    return lines


def whole_line(name: str, result) -> str:
    """The human line of ``pcprint response --model whole``: the whole part's -3 dB point
    beside the lumped one, or why it has none (``result``: a
    :class:`pcprint.continuum.whole.WholeResult`)."""
    r = result
    lumped = "none" if r.lumped_corner_hz is None else f"{format_g(r.lumped_corner_hz)} Hz"
    head = f"{name}: whole part, {r.load} load (refine {r.refine}): "
    if r.corner_hz is None:
        return head + f"no -3 dB point ({r.no_corner}); lumped model {lumped}"
    diff = "" if r.difference_pct is None else f" (lumped {r.difference_pct:+.1f} % of the whole part's)"
    note = f"; note: {r.remark}" if r.remark else ""
    return head + f"-3 dB point {format_g(r.corner_hz)} Hz; lumped model {lumped}{diff}{note}"


def cavity_verdict(c: dict) -> str:
    """One cavity's verdict of ``pcprint slice`` (a ``cavities`` row of its JSON): "cured
    shut" (the gap fuses in every layer: no liquid layer), "closes in places" (open, but
    cured across in the layers ``closes_at_z_mm`` names), "open" (a liquid layer in every
    layer), or "not measured" (no layer's middle lies in its span)."""
    if c["cured_shut"]:
        return "cured shut"
    if c["min_open_z_mm"] is None:
        return "not measured"
    return "closes in places" if c["closes_at_z_mm"] else "open"


def cavity_line(c: dict) -> str:
    """``pcprint slice``'s line for one cavity (a ``cavities`` row of its JSON)."""
    verdict = cavity_verdict(c)
    width = ("cured shut" if verdict == "cured shut" else "open width not measured (no layer's middle in its span)"
             if verdict == "not measured" else f"open {c['min_open_width_mm']:.3g} mm at narrowest")
    dose = f"dose up to {c['max_dose_over_ec']:.3g} x Ec" if c["max_dose_z_mm"] is not None else "dose not measured"
    shut = c["closes_at_z_mm"]
    closes = (f", closes at z = {', '.join(f'{z:.4g}' for z in shut[:3])}" + (" ..." if len(shut) > 3 else "") + " mm"
              if shut else "")
    return (f"  cavity {c['layer']}: {width}{closes}; {dose}; "
            f"{c['as_printed_volume_mm3'] / 1000:.4g} mL as printed of {c['designed_volume_mm3'] / 1000:.4g} mL")


def slice_lines(run: dict) -> list[str]:
    """``pcprint slice``'s summary (stderr) of its JSON report (``SliceRun.to_dict()``): the
    layers and exposure model, one line per cavity, the rules' verdict. Its findings' lines
    come before it, as the command prints them."""
    m, g = run["model"], run["grid"]
    rules = run["design_rules"]
    state = "passed" if rules["passed"] else "FAILED"
    tags = m.get("confidence", {})

    def tag(key: str) -> str:
        return f" [{tags[key]}]" if key in tags else ""

    # Ec is only the unit of the doses (the exposure is set from the cure depth per layer): the
    # verdicts move with Dp and the cure-depth ratio
    guessed = [n for k, n in (("penetration_depth_mm", "Dp"), ("cure_depth_ratio", "the cure-depth ratio"))
               if tags.get(k) == "U"]
    return ([f"{run['name']}: {run['layers']} layers of {m['layer_height_mm']:g} mm on {m['printer']} "
             f"({m['resin']}: Dp {m['penetration_depth_mm']:g} mm{tag('penetration_depth_mm')}, "
             f"Ec {m['critical_exposure_mj_cm2']:g} mJ/cm^2{tag('critical_exposure_mj_cm2')}), "
             f"{g['width_px']} x {g['height_px']} pixels of {g['pixel_mm']:g} mm"]
            + ([f"  {' and '.join(guessed)} {'is a placeholder' if len(guessed) == 1 else 'are placeholders'} "
                "[U]: the widths, doses and volumes below move with "
                f"{'it' if len(guessed) == 1 else 'them'} (docs/printing.md section 4); pcprint coupons and "
                f"pcprint calibrate measure {'it' if len(guessed) == 1 else 'them'} (docs/coupons.md)"]
               if guessed else [])
            + [cavity_line(c) for c in run["cavities"]]
            + [f"design rules (with the slice rules): {state}, {rules['counts']['error']} error(s), "
               f"{rules['counts']['warning']} warning(s)"])
