"""The results side of the command line on the studio's page, in Chromium (the fixtures and
helpers of tests/test_studio_browser.py): the as-printed corner and the slice verdicts,
the corner interval with its parts, the operating temperature, the resin's allowed layer
height one click away, the whole-part solve as an explicit action, and the controls made
from the commands' own click options."""

from __future__ import annotations

import json
import time

import pytest

from test_studio_browser import (SLOW_MS, browser, cli_json, open_page, responses, server, shots,  # noqa: F401
                                 wait_response)

#: every test here drives Chromium over a server that computes (tens of seconds each on 2
#: cores), as tests/test_studio_browser.py does: slow, so the default run leaves them out; CI
#: runs them (.ci/run, with PCPRINT_REQUIRE_BROWSER=1)
pytestmark = pytest.mark.slow


def text(page, selector) -> str:
    return page.text_content(selector) or ""


def test_controls_are_the_commands_click_options(browser, server, monkeypatch):
    from pcprint.cli import response
    from pcprint.io import response_options

    url, _ = server
    page = open_page(browser, url)
    params = {p.name: p for p in response.command.params}
    flags = page.eval_on_selector_all("#cli-options label", "els => els.map(e => e.dataset.flag)")
    assert flags == [max(params[o.name].opts, key=len) for o in response_options.OPTIONS]
    assert page.get_attribute('#cli-options label[data-flag="--samples"]', "title") == "--samples: " + params["samples"].help
    assert (page.get_attribute("#cli-seed", "min"), page.get_attribute("#cli-seed", "max")) == ("0", "4294967295")
    assert (page.get_attribute("#cli-temperature_c", "min"), page.get_attribute("#cli-temperature_c", "max")) == ("0", "100")
    assert page.eval_on_selector_all("#cli-load option", "els => els.map(e => e.value)") == ["oval", "point"]
    assert page.get_attribute("#cli-refine", "max") == "6"
    # a new row of the table appears on the page, with its help and bounds
    new = response_options.Option("wobble_hz", "--wobble-hz", "float", "A new option.", default=3.0, lo=0.0, hi=10.0)
    monkeypatch.setattr(response_options, "OPTIONS", (*response_options.OPTIONS, new))
    page = open_page(browser, url)
    assert page.get_attribute('#cli-options label[data-flag="--wobble-hz"]', "title") == "--wobble-hz: A new option."
    assert (page.get_attribute("#cli-wobble_hz", "max"), page.get_attribute("#cli-wobble_hz", "placeholder")) == ("10", "3")
    assert page.errors == []


def test_interval_parts_and_samples_seed_are_the_clis(browser, server, shots):
    url, _ = server
    page = open_page(browser, url)
    page.wait_for_selector("#interval-parts tr[data-part='resin']", timeout=SLOW_MS)
    page.fill("#cli-samples", "200")
    page.fill("#cli-seed", "5")
    page.dispatch_event("#cli-seed", "change")
    page.wait_for_function("document.getElementById('interval-draws').textContent.startsWith('200 draws, seed 5')",
                           timeout=SLOW_MS)
    code, out, err = cli_json("response", "5layer", "--samples", "200", "--seed", "5", "--json")
    ci = json.loads(out)[0]["response"]["corner_interval"]
    want_line = next(x for x in err.splitlines() if x.startswith("-3 dB point 95 % interval"))
    page.wait_for_function(f"document.getElementById('interval').textContent === {json.dumps(want_line)}",
                           timeout=SLOW_MS)
    rows = page.eval_on_selector_all("#interval-parts tr[data-part]",
                                     "els => els.map(e => [...e.children].map(td => td.textContent))")
    assert rows[0][0] == "all" and sorted(r[0] for r in rows[1:]) == sorted(ci["parts"]) == [
        "model_form", "printer", "resin"]
    assert rows[0][2] == f"{ci['spread_pct']:.1f} %"
    for r in rows[1:]:
        name = r[0]
        if ci["parts"][name]["corner_hz_ci95"] is None:  # (5 layers: no model-form factor, and why on the line)
            assert r[1:] == ["none", "-"] and name == "model_form"
            continue
        assert r[2] == f"{ci['parts'][name]['spread_pct']:.1f} %"
        lo, hi = ci["parts"][name]["corner_hz_ci95"]
        shown = [float(x) for x in r[1].removesuffix(" Hz").split("-")]
        assert shown == pytest.approx([lo, hi], rel=5e-4)  # (to 4 significant digits)
    err_pct = " / ".join(f"{e:.1f}" for e in ci["ends_mc_error_pct"])
    assert text(page, "#interval-draws") == f"200 draws, seed 5; ends' Monte Carlo error {err_pct} %"
    # a seed out of the CLI's range: the CLI's words, in the page's place for it
    page.fill("#cli-seed", "-1")
    page.dispatch_event("#cli-seed", "change")
    page.wait_for_function("document.getElementById('interval').textContent.includes('--seed')", timeout=SLOW_MS)
    assert text(page, "#interval") == "Error: --seed: -1 is not in the range 0<=x<=4294967295 (an integer from 0 to 4294967295)"
    page.screenshot(path=str(shots / "r1-interval-parts.png"))
    assert page.errors == []


def test_operating_temperature_as_the_report_states_it(browser, server, shots):
    url, _ = server
    page = open_page(browser, url)
    assert text(page, "#temperature-line").startswith("fluid at the reference temperature 22 degC")
    n = responses(page)
    page.fill("#cli-temperature_c", "33")
    page.dispatch_event("#cli-temperature_c", "change")
    wait_response(page, n)
    code, out, err = cli_json("response", "5layer", "--temperature", "33")
    want = next(x for x in err.splitlines() if x.startswith("fluid at 33 degC"))
    assert text(page, "#temperature-line") == want  # the viscosity used and the activation energy, as stated
    assert "Ea 51.6 kJ/mol" in want and "viscosity 2.114 Pa s used" in want
    # the same field as --set fluid.temperature_c: the form's field shows it, and the corner moved as the CLI's
    assert page.input_value('input[name="fluid.temperature_c"]') == "33"
    code, out, _ = cli_json("response", "5layer", "--temperature", "33", "--json")
    assert page.get_attribute("#corner-mark", "data-hz") == repr(json.loads(out)[0]["response"]["corner_hz"])
    # cleared: the reference temperature again
    n = responses(page)
    page.fill("#cli-temperature_c", "")
    page.dispatch_event("#cli-temperature_c", "change")
    wait_response(page, n)
    assert text(page, "#temperature-line").startswith("fluid at the reference temperature 22 degC")
    page.screenshot(path=str(shots / "r2-temperature.png"))
    assert page.errors == []


def test_a_resins_layer_height_conflict_offers_the_allowed_height(browser, server, shots):
    url, _ = server
    page = open_page(browser, url)
    assert page.locator("#resin-fix").count() == 0
    n = responses(page)
    page.select_option('select[name="resin-choice"]', "elastic50a")
    wait_response(page, n)
    fix = page.locator("#resin-box #resin-fix")
    assert fix.count() == 1  # at the resin control, not far down the form
    assert text(page, "#resin-fix").startswith("layer height 0.05 mm is not allowed for resin FLELCL01 (library resin "
                                               "elastic50a) on the Formlabs Form 2 (allowed: 0.1 mm; nearest 0.1 mm):")
    assert page.eval_on_selector_all("#resin-fix button", "els => els.map(e => e.textContent)") == ["use 0.1 mm"]
    page.screenshot(path=str(shots / "r3-resin-conflict.png"))
    n = responses(page)
    page.click("#resin-fix button")
    wait_response(page, n)
    assert page.locator("#resin-fix").count() == 0
    assert page.input_value('input[name="print.layer_height_mm"]') == "0.1"
    code, out, _ = cli_json("response", "5layer", "--set", "resin=elastic50a", "--set", "print.layer_height_mm=0.1", "--json")
    assert page.get_attribute("#corner-mark", "data-hz") == repr(json.loads(out)[0]["response"]["corner_hz"])
    assert page.errors == []


# a build, a slice and the as-printed interval's slices on the server, and the CLI's
def test_as_printed_corner_and_slice_verdicts_are_the_clis(browser, server, shots):
    url, _ = server
    page = open_page(browser, url)
    n = responses(page)
    page.select_option("#preset", "1layer")
    wait_response(page, n)
    assert page.locator("#printed-curve").count() == 0
    page.check("#cli-as_printed")
    page.wait_for_function("document.getElementById('slice-lines').textContent.includes('design rules')", timeout=SLOW_MS)
    code, out, err = cli_json("response", "1layer", "--as-printed", "--json")
    want = [x for x in err.splitlines() if x.startswith("1layer: ") and "as printed" in x]
    assert text(page, "#printed-lines") == "\n".join(want)  # the corner, its shift, its interval
    ci = json.loads(out)[0]["as_printed"]["corner_interval"]
    parts = page.eval_on_selector_all("#printed-interval-parts tr[data-part]", "els => els.map(e => e.dataset.part)")
    assert parts[0] == "all" and sorted(parts[1:]) == sorted(ci["parts"]) == ["exposure", "model_form", "printer", "resin"]
    assert text(page, "#printed-interval-parts-draws").startswith(f"{ci['samples']} draws, seed {ci['seed']}; ends' Monte")
    code, out, err = cli_json("slice", "1layer", "--json")
    assert text(page, "#slice-lines") == err.rstrip("\n")
    cavities = json.loads(out)["cavities"]
    rows = page.eval_on_selector_all("#slice-cavities tr[data-verdict]",
                                     "els => els.map(e => [...e.children].map(td => td.textContent))")
    assert [r[1] for r in rows] == ["open"] * len(cavities) and [r[0] for r in rows] == [str(c["layer"]) for c in cavities]
    width = cavities[0]["min_open_width_mm"]
    assert float(rows[0][2]) == float(f"{width:.3g}")
    designed, printed = rows[0][3].split(" → ")
    assert float(printed) < float(designed) == cavities[0]["gap_mm"]  # the printed gap, narrowed
    # the as-printed curve is drawn, with its legend entry
    assert page.locator("#printed-curve").count() == 1 and "as printed" in text(page, "#printed-key")
    page.screenshot(path=str(shots / "r4-as-printed.png"))
    # a change puts the as-printed answer of the earlier design aside, and asks again
    n = responses(page)
    page.select_option("#preset", "2layer")
    wait_response(page, n)
    page.wait_for_function("document.getElementById('slice-lines').textContent.startsWith('preset 2layer')"
                           " || document.getElementById('slice-lines').textContent.startsWith('2layer')", timeout=SLOW_MS)
    assert page.locator("#slice-cavities tr[data-verdict]").count() == 2
    page.uncheck("#cli-as_printed")
    assert text(page, "#slice-lines") == "" and page.locator("#printed-curve").count() == 0
    assert page.errors == []


# one whole-part solve at the coarsest level, and the CLI's
def test_whole_part_is_an_explicit_action_with_the_clis_line(browser, server, shots):
    url, _ = server
    page = open_page(browser, url)
    assert page.is_disabled("#whole-run")  # never run on a field change: model whole first
    assert text(page, "#whole-status") == "choose model whole to solve the whole part"
    n = responses(page)
    page.select_option("#preset", "1layer")
    wait_response(page, n)
    page.select_option("#cli-model", "whole")
    assert text(page, "#whole-status") == "slow: seconds to a minute; one solve at a time"
    page.fill("#cli-refine", "0")
    page.click("#whole-run")
    page.wait_for_function("document.getElementById('whole-line').textContent !== ''", timeout=SLOW_MS)
    code, _, err = cli_json("response", "1layer", "--model", "whole", "--refine", "0")
    want = next(x for x in err.splitlines() if x.startswith("1layer: whole part"))
    assert text(page, "#whole-line") == want
    page.screenshot(path=str(shots / "r5-whole.png"))
    # over the CLI's bound: its words
    page.fill("#cli-refine", "9")
    page.click("#whole-run")
    page.wait_for_function("document.getElementById('whole-line').textContent.includes('--refine')", timeout=SLOW_MS)
    assert text(page, "#whole-line") == "Error: --refine: 9 is not in the range 0<=x<=6 (an integer from 0 to 6)"
    # a field change while a solve runs stops it (the server's solve ends within one LU) and says so
    page.fill("#cli-refine", "2")
    page.click("#whole-run")
    page.wait_for_function("document.getElementById('whole-status').textContent.startsWith('solving')")
    time.sleep(1.0)  # the solve has begun
    n = responses(page)
    page.fill('input[name="layers.0.gap_mm"]', "1.61")
    page.dispatch_event('input[name="layers.0.gap_mm"]', "change")
    wait_response(page, n)
    stopped = "document.getElementById('whole-status').textContent.startsWith('stopped')"
    try:  # (within one LU or one mesh level's assembly: seconds on a loaded machine)
        page.wait_for_function(stopped, timeout=60000)
    except Exception:
        raise AssertionError(f"not stopped: {text(page, '#whole-status')!r}, {text(page, '#whole-line')!r}") from None
    assert text(page, "#whole-status") == "stopped: the design changed; solve again"
    assert text(page, "#whole-line") == ""
    assert page.errors == []


def test_without_the_fe_extra_the_page_says_so(browser, server, monkeypatch):
    import pcprint.errors

    real = pcprint.errors.importlib.import_module

    def no_skfem(name, *a):
        if name == "skfem":
            raise ImportError("No module named 'skfem'")
        return real(name, *a)

    monkeypatch.setattr(pcprint.errors.importlib, "import_module", no_skfem)
    url, _ = server
    page = open_page(browser, url)
    assert text(page, "#whole-status") == ('--model whole: scikit-fem is not installed, needed for the whole-part '
                                           'continuum solve (pip install "pcprint[fe]")')
    assert page.is_disabled("#whole-run")
    assert page.eval_on_selector("#cli-model option[value='whole']", "e => e.disabled") is True
    assert page.errors == []
