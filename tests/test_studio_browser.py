"""The studio page in a real browser: Debian's Chromium driven by Playwright (its own
browser download is not needed), WebGL through SwiftShader. Skips without playwright or
chromium; fails instead with PCPRINT_REQUIRE_BROWSER=1 (set in .ci/run).

Screenshots of each state are saved under the test's tmp_path (pytest keeps the last
runs' folders), or in $PCPRINT_STUDIO_SCREENSHOTS when set.

Every test here loads the page and waits for builds in the browser (together a quarter of the
default run's time, when the studio extras are installed): the module is marked slow, so the
default run leaves it out; CI runs it whole with the studio extra (.ci/run)."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow

BROWSER_ARGS = ["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist",
                "--disable-background-networking", "--disable-component-update", "--disable-sync", "--no-first-run"]
#: the cavity colour of the page's 3D view (studio.js CAVITY_COLOUR), as lit: blue dominant
GAP = 1.5

#: the wait for a page answer that runs real work on the server (a bootstrap), on a loaded machine
SLOW_MS = 120_000


def _chromium() -> str | None:
    for name in ("chromium", "chromium-browser"):
        found = shutil.which(name)
        if found:
            return found
    return None


def _require(what: str):
    if os.environ.get("PCPRINT_REQUIRE_BROWSER"):
        pytest.fail(f"{what} is required here (PCPRINT_REQUIRE_BROWSER) but not available")
    pytest.skip(f"{what} not available")


@pytest.fixture(scope="module")
def browser():
    try:
        import starlette  # noqa: F401
        import uvicorn  # noqa: F401
        from playwright.sync_api import sync_playwright
    except ImportError:
        _require("the studio extra and playwright")
    exe = _chromium()
    if exe is None:
        _require("chromium")
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=exe, args=BROWSER_ARGS, headless=True)
        yield b
        b.close()


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    from studio_server import running

    designs = tmp_path_factory.mktemp("designs")
    with running(designs) as url:
        yield url, designs


@pytest.fixture
def shots(tmp_path):
    folder = Path(os.environ.get("PCPRINT_STUDIO_SCREENSHOTS") or tmp_path / "screenshots")
    folder.mkdir(parents=True, exist_ok=True)
    return folder


def open_page(browser, url, *, accept_downloads=False):
    ctx = browser.new_context(viewport={"width": 1500, "height": 950}, accept_downloads=accept_downloads)
    page = ctx.new_page()
    errors = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(url)
    page.wait_for_selector('body[data-ready="1"]', timeout=30000)
    page.wait_for_function("Number(document.body.dataset.builds || 0) >= 1", timeout=60000)
    page.errors = errors
    return page


def responses(page) -> int:
    return int(page.evaluate("document.body.dataset.responses"))


def builds(page) -> int:
    return int(page.evaluate("document.body.dataset.builds || 0"))


def change(page, selector, value):
    """Type ``value`` into a field and commit it (as a user does: fill, then leave)."""
    n = responses(page)
    page.fill(selector, str(value))
    page.dispatch_event(selector, "change")
    return n


def drag(page, selector="#view canvas", dx=60, dy=25):
    """A user's drag on the 3D view (OrbitControls turns it)."""
    page.locator(selector).scroll_into_view_if_needed()
    box = page.locator(selector).bounding_box()
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    page.mouse.move(x, y)
    page.mouse.down()
    page.mouse.move(x + dx / 2, y + dy / 2, steps=3)
    page.mouse.move(x + dx, y + dy, steps=3)
    page.mouse.up()


def cli_json(*args):
    out = subprocess.run([sys.executable, "-m", "pcprint", *args], capture_output=True)
    return out.returncode, out.stdout, out.stderr.decode("utf-8", "replace")


def cavity_pixels(png: bytes) -> int:
    """Pixels of the cavity colour (rgb(0, 150, 255) shaded by the lights: blue well above red)."""
    import io

    import matplotlib.image as mpimg
    import numpy as np

    img = mpimg.imread(io.BytesIO(png), format="png")[..., :3]
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    return int(np.count_nonzero((b > 0.5) & (b - r > 0.35) & (b > g)))


def test_page_preset_gap_finding_section_and_canvas(browser, server, shots):
    url, _ = server
    page = open_page(browser, url)
    page.screenshot(path=str(shots / "1-open.png"))
    assert page.text_content("#corner") == "1705 Hz"  # the 5-layer preset (the default gap_mid)

    # pick a preset
    n = responses(page)
    page.select_option("#preset", "3layer")
    page.wait_for_function(f"Number(document.body.dataset.responses) > {n}")
    code, out, _ = cli_json("response", "3layer", "--json")
    want = json.loads(out)[0]["response"]["corner_hz"]
    assert page.get_attribute("#corner-mark", "data-hz") == repr(want)
    curve_before = page.get_attribute("#curve", "d")

    # change a gap: the corner text and the plot are `pcprint response`'s
    n = change(page, 'input[name="layers.0.gap_mm"]', GAP)
    page.wait_for_function(f"Number(document.body.dataset.responses) > {n}")
    code, out, err = cli_json("response", "3layer", "--set", f"layers.0.gap_mm={GAP}", "--json")
    rep = json.loads(out)[0]["response"]
    row = err.splitlines()[1].split()
    assert page.text_content("#corner") == f"{row[1]} Hz"
    assert page.get_attribute("#corner-mark", "data-hz") == repr(rep["corner_hz"])
    assert page.get_attribute("#curve", "d") != curve_before
    assert page.get_attribute("path.previous", "d") == curve_before  # the previous curve, faint
    page.screenshot(path=str(shots / "2-gap-changed.png"))

    # the 3D canvas shows the cavities in their colour; the camera stays across a rebuild
    page.wait_for_function("Number(document.body.dataset.builds) >= 2", timeout=60000)
    canvas = page.locator("#view canvas")
    before = cavity_pixels(canvas.screenshot())
    assert before > 500
    drag(page)  # the user moves the view: later builds keep it there
    cam = page.evaluate("window.studioView.camera.position.toArray()")
    b = builds(page)
    change(page, 'input[name="layers.1.wall_mm"]', 1.2)
    page.wait_for_function(f"Number(document.body.dataset.builds) > {b}", timeout=60000)
    assert page.evaluate("window.studioView.camera.position.toArray()") == cam

    # move the section plane: the cut moves, fewer cavity pixels when the plane leaves little
    page.fill("#section", "0.9")
    page.dispatch_event("#section", "input")
    assert float(page.evaluate("document.body.dataset.section")) < -5
    after = cavity_pixels(canvas.screenshot())
    assert after < before / 2
    page.screenshot(path=str(shots / "3-section-moved.png"))
    page.fill("#section", "0")
    page.dispatch_event("#section", "input")

    # a value below a rule's limit: the finding at that field
    n = change(page, 'input[name="layers.0.gap_mm"]', 0.8)
    page.wait_for_function(f"Number(document.body.dataset.responses) > {n}")
    assert page.locator('td[data-path="layers.0.gap_mm"] sup.marker.error').count() >= 1  # a marker at the cell
    at_field = page.locator('#layer-notes .finding.error')  # its text below the table
    assert at_field.count() >= 1
    texts = at_field.all_text_contents()
    assert any("error gap.sealed_min: fluid gap of layer 1 is 0.8 mm, below the minimum sealed gap 1 mm" in t
               for t in texts), texts
    page.screenshot(path=str(shots / "4-finding-at-field.png"))

    # a bad value: the CLI's message, the last good state kept
    corner = page.text_content("#corner")
    page.fill('input[name="layers.0.gap_mm"]', "-1")
    page.dispatch_event('input[name="layers.0.gap_mm"]', "change")
    page.wait_for_selector("#error:not([hidden])")
    _, _, err = cli_json("response", "3layer", "--set", "layers.0.gap_mm=-1")
    assert page.get_attribute("#error", "data-cli") == err.strip()  # the CLI's message, in the page's terms:
    shown = err.strip().replace("--set layers.0.gap_mm=-1: layers.0.gap_mm: ", "layer 1 gap_mm = -1: ")
    assert shown.startswith("Error: layer 1 gap_mm = -1: -1 is not > 0")
    assert page.text_content("#error") == shown
    assert page.locator('#layer-notes .field-error-line').text_content().endswith(": " + shown)
    assert page.text_content("#corner") == corner
    page.screenshot(path=str(shots / "5-bad-value.png"))
    assert page.errors == []


def test_download_stl_is_the_clis_bytes(browser, server, tmp_path):
    url, _ = server
    page = open_page(browser, url, accept_downloads=True)
    n = change(page, 'input[name="layers.0.gap_mm"]', GAP)
    page.wait_for_function(f"Number(document.body.dataset.responses) > {n}")
    with page.expect_download(timeout=60000) as info:
        page.click('button[data-download="stl"]')
    got = tmp_path / "page.stl"
    info.value.save_as(got)
    assert info.value.suggested_filename == "5layer.stl"
    code, _, err = cli_json("build", "5layer", "--set", f"layers.0.gap_mm={GAP}", "-o", str(tmp_path / "cli.stl"))
    assert code == 0, err
    assert got.read_bytes() == (tmp_path / "cli.stl").read_bytes()


def test_save_and_reopen_a_design(browser, server, shots):
    url, designs = server
    page = open_page(browser, url)
    n = change(page, 'input[name="length_mm"]', 24)
    page.wait_for_function(f"Number(document.body.dataset.responses) > {n}")
    corner = page.text_content("#corner")
    page.fill("#save-name", "long_one")
    page.click("#save")
    page.wait_for_function("document.getElementById('save-status').textContent === 'saved long_one.yaml'")
    assert "length_mm: 24" in (designs / "long_one.yaml").read_text()
    page.close()

    page = open_page(browser, url)  # a fresh tab
    assert page.text_content("#corner") != corner
    n = responses(page)
    page.select_option("#designs", "long_one")
    page.wait_for_function(f"Number(document.body.dataset.responses) > {n}")
    assert page.text_content("#corner") == corner
    assert page.input_value('input[name="length_mm"]') == "24"
    page.screenshot(path=str(shots / "6-reopened.png"))


def test_rapid_changes_two_tabs_and_a_killed_request(browser, server):
    url, _ = server
    a, b = open_page(browser, url), open_page(browser, url)
    # 100 rapid changes in tab a while tab b changes too: the last change wins in each
    a.evaluate("""() => { for (let i = 0; i < 100; i++) {
        const el = document.querySelector('input[name="layers.0.gap_mm"]');
        el.value = String(1.2 + i * 0.01); el.dispatchEvent(new Event('change')); } }""")
    change(b, 'input[name="layers.0.gap_mm"]', 2.5)
    last = round(1.2 + 99 * 0.01, 2)
    a.wait_for_function(f"document.getElementById('corner-mark') && window.studio.lastGood && "
                        f"window.studio.lastGood.overrides.includes('layers.0.gap_mm={last}')", timeout=60000)
    _, out, _ = cli_json("response", "5layer", "--set", f"layers.0.gap_mm={last}", "--json")
    assert a.get_attribute("#corner-mark", "data-hz") == repr(json.loads(out)[0]["response"]["corner_hz"])
    _, out, _ = cli_json("response", "5layer", "--set", "layers.0.gap_mm=2.5", "--json")
    b.wait_for_function("window.studio.lastGood.overrides.includes('layers.0.gap_mm=2.5')")
    assert b.get_attribute("#corner-mark", "data-hz") == repr(json.loads(out)[0]["response"]["corner_hz"])
    # the part shown in a is the last change's (older builds were dropped or ignored)
    a.wait_for_function("document.body.dataset.buildKey && !window.studio.buildCtl.signal.aborted", timeout=60000)
    a.wait_for_function("document.getElementById('build-status').textContent.includes('sealed cavities')", timeout=60000)
    # a request killed mid-build (the tab goes away), then the other tab goes on
    a.evaluate("""() => { const el = document.querySelector('input[name="length_mm"]');
        el.value = '26'; el.dispatchEvent(new Event('change')); }""")
    a.wait_for_timeout(300)
    a.context.close()
    n = change(b, 'input[name="length_mm"]', 21)
    b.wait_for_function(f"Number(document.body.dataset.responses) > {n}", timeout=60000)
    k = builds(b)
    b.wait_for_function(f"Number(document.body.dataset.builds) > {k}", timeout=60000)
    assert b.errors == []


def test_measured_csv_overlay_is_pcprint_compares(browser, server, shots):
    url, _ = server
    page = open_page(browser, url)
    n = responses(page)
    page.select_option("#preset", "3layer")
    page.wait_for_function(f"Number(document.body.dataset.responses) > {n}")
    csv = Path(__file__).resolve().parents[1] / "examples" / "shaker-3layer-synthetic.csv"
    page.fill("#amp-gain", "1e9")
    page.set_input_files("#csv", str(csv))
    page.wait_for_function("document.getElementById('compare-lines').textContent.includes('-3 dB point')", timeout=60000)
    proc = subprocess.run([sys.executable, "-m", "pcprint", "compare", "3layer", csv.name, "--amp-gain", "1e9"],
                          capture_output=True, cwd=csv.parent)
    assert proc.returncode == 0
    assert page.text_content("#compare-lines") == proc.stderr.decode("utf-8", "replace").rstrip("\n")
    assert page.locator("#plot circle.measured").count() == 222
    assert page.locator("#measured-ci").count() == 1
    page.screenshot(path=str(shots / "7-measured-overlay.png"))


def corner_of(*args) -> str:
    """``pcprint response ARGS --json``'s -3 dB point, as the page's data-hz carries it."""
    _, out, err = cli_json("response", *args, "--json")
    return repr(json.loads(out)[0]["response"]["corner_hz"])


def wait_response(page, n):
    page.wait_for_function(f"Number(document.body.dataset.responses) > {n}", timeout=60000)


def test_ties_have_a_sub_form_from_the_schema(browser, server, shots):
    from pcprint import spec

    url, _ = server
    page = open_page(browser, url)
    ties = spec.json_schema()["properties"]["ties"]
    fields = next(o for o in ties["oneOf"] if o.get("type") == "object")["properties"]
    for key, s in fields.items():  # every field of the schema, with its unit, range and help
        row = page.locator(f'fieldset[data-path="ties"] .field[data-path="ties.{key}"]')
        assert row.count() == 1, key
        assert row.locator(".unit").text_content() == s.get("x-unit", "")
        assert s["description"] in row.locator(".hint").text_content()
    assert "> 0, <= 1000000" in page.text_content('.field[data-path="ties.diameter_mm"] .hint')
    assert ">= 1, <= 100000" in page.text_content('.field[data-path="ties.per_ring"] .hint')
    assert page.input_value('input[name="ties.rings"]') == "3"
    assert page.locator('input[name="ties"]').count() == 0  # no raw JSON text box

    n = change(page, 'input[name="ties.rings"]', 6)
    wait_response(page, n)
    assert page.get_attribute("#corner-mark", "data-hz") == corner_of("5layer", "--set", "ties.rings=6")
    # no ties: the CLI's ties=none; the sub-fields are off
    n = responses(page)
    page.select_option('select[name="ties:choice"]', "none")
    wait_response(page, n)
    assert page.get_attribute("#corner-mark", "data-hz") == corner_of("5layer", "--set", "ties=none")
    assert page.is_disabled('input[name="ties.rings"]')
    # switched back on: the values last set (6 rings), not the preset's
    n = responses(page)
    page.select_option('select[name="ties:choice"]', "set")
    wait_response(page, n)
    assert page.input_value('input[name="ties.rings"]') == "6"
    assert page.get_attribute("#corner-mark", "data-hz") == corner_of("5layer", "--set", "ties.rings=6")
    # a bad value: the CLI's message at that sub-field
    page.fill('input[name="ties.diameter_mm"]', "0")
    page.dispatch_event('input[name="ties.diameter_mm"]', "change")
    page.wait_for_selector("#error:not([hidden])")
    _, _, err = cli_json("response", "5layer", "--set", "ties.rings=6", "--set", "ties.diameter_mm=0")
    assert page.get_attribute("#error", "data-cli") == err.strip()
    shown = err.strip().replace("--set ties.diameter_mm=0: ties.diameter_mm: ", "ties.diameter_mm = 0: ")
    assert shown != err.strip()
    assert page.locator('.field[data-path="ties.diameter_mm"] .field-error-line').text_content() == shown
    page.locator('fieldset[data-path="ties"]').scroll_into_view_if_needed()
    page.screenshot(path=str(shots / "8-ties-sub-form.png"))
    assert page.errors == []


def test_graded_walls_as_well_as_gaps(browser, server):
    url, _ = server
    page = open_page(browser, url)
    page.fill("#g-count", "4")
    page.fill("#g-gap0", "1.5")
    page.fill("#g-gap1", "2.5")
    page.fill("#g-wall0", "1")
    page.fill("#g-wall1", "2")
    n = responses(page)
    page.click("#g-apply")
    wait_response(page, n)
    layers = "layers={count: 4, gap_mm: {from: 1.5, to: 2.5}, wall_mm: {from: 1, to: 2}}"
    assert page.get_attribute("#corner-mark", "data-hz") == corner_of("5layer", "--set", layers)
    walls = [float(page.input_value(f'input[name="layers.{i}.wall_mm"]')) for i in range(4)]
    gaps = [float(page.input_value(f'input[name="layers.{i}.gap_mm"]')) for i in range(4)]
    assert walls == pytest.approx([1, 4 / 3, 5 / 3, 2], abs=1e-9)
    assert gaps == pytest.approx([1.5, 1.5 + 1 / 3, 1.5 + 2 / 3, 2.5], abs=1e-9)
    assert page.locator('input[name="layers.4.wall_mm"]').count() == 0
    # equal ends: one value for every layer (the walls stay graded from the table's ends)
    page.fill("#g-gap0", "2")
    page.fill("#g-gap1", "2")
    n = responses(page)
    page.click("#g-apply")
    wait_response(page, n)
    assert page.get_attribute("#corner-mark", "data-hz") == corner_of(
        "5layer", "--set", "layers={count: 4, gap_mm: 2, wall_mm: {from: 1, to: 2}}")


def _labels_outside(page) -> list:
    """The plot's labels not wholly inside the plot's box, and x tick labels that overlap."""
    return page.evaluate("""() => {
        const box = document.getElementById('plot').getBoundingClientRect();
        const bad = [];
        const ticks = [];
        for (const t of document.querySelectorAll('#plot text')) {
            const r = t.getBoundingClientRect();
            if (r.left < box.left || r.right > box.right || r.top < box.top || r.bottom > box.bottom)
                bad.push(t.textContent);
            if (t.classList.contains('x')) ticks.push(r);
        }
        ticks.forEach((r, i) => { if (i && r.left < ticks[i - 1].right) bad.push('overlap ' + i); });
        return [bad, document.querySelectorAll('#plot text').length, ticks.length,
                [...document.querySelectorAll('#plot text.x')].map((t) => t.textContent)];
    }""")


@pytest.mark.parametrize("width,height", [(1500, 950), (1400, 880), (1100, 900), (760, 1200)])
def test_every_plot_label_fits(browser, server, shots, width, height):
    url, _ = server
    page = open_page(browser, url)
    page.set_viewport_size({"width": width, "height": height})
    page.evaluate("window.dispatchEvent(new Event('resize'))")
    n = change(page, 'input[name="layers.0.gap_mm"]', 1.2)  # a redraw at this size
    wait_response(page, n)
    bad, texts, ticks, labels = _labels_outside(page)
    assert bad == []
    assert labels == ["0.1", "1", "10", "100", "1k", "10k", "100k", "1M"]
    assert texts > ticks + 5  # y ticks, axis titles, the -3 dB label and the legend too
    page.locator("#plot").screenshot(path=str(shots / f"9-plot-{width}.png"))


def test_lock_makes_the_form_read_only_until_unlocked(browser, server):
    url, _ = server
    page = open_page(browser, url)
    page.click("#lock")
    assert page.get_attribute("body", "data-locked") == "1"
    editable = page.evaluate("""() => [...document.querySelectorAll(
        '#design-panel input, #design-panel select, #design-panel button, #import, #target-run')]
        .filter((e) => !e.disabled).map((e) => e.name || e.id || e.textContent)""")
    assert editable == []
    # a change that reaches a field anyway (a script, a stale event) is not applied
    n = responses(page)
    page.evaluate("""() => { const el = document.querySelector('input[name="length_mm"]');
        el.value = '30'; el.dispatchEvent(new Event('change')); }""")
    page.wait_for_timeout(500)
    assert responses(page) == n and page.evaluate("window.studio.overrides.size") == 0
    assert page.input_value('input[name="length_mm"]') == "20"
    # it stays locked when the form is refilled (another preset), and unlocks
    page.select_option("#preset", "3layer")
    wait_response(page, n)
    assert page.is_disabled('input[name="layers.0.gap_mm"]')
    page.click("#lock")
    assert page.get_attribute("body", "data-locked") == ""
    assert not page.is_disabled('input[name="layers.0.gap_mm"]')
    assert page.is_disabled('input[name="layers.0.gap_mm"]') is False
    n = change(page, 'input[name="length_mm"]', 22)
    wait_response(page, n)
    assert page.get_attribute("#corner-mark", "data-hz") == corner_of("3layer", "--set", "length_mm=22")


def test_export_and_import_a_parameter_set_file(browser, server, tmp_path, shots):
    url, _ = server
    page = open_page(browser, url, accept_downloads=True)
    n = change(page, 'input[name="ties.rings"]', 5)
    wait_response(page, n)
    n = change(page, 'input[name="length_mm"]', 23)
    wait_response(page, n)
    corner = page.get_attribute("#corner-mark", "data-hz")
    with page.expect_download(timeout=60000) as info:
        page.click('button[data-download="spec-json"]')
    assert info.value.suggested_filename == "5layer.spec.json"
    exported = tmp_path / "5layer.spec.json"
    info.value.save_as(exported)
    data = json.loads(exported.read_text())
    assert data["ties"]["rings"] == 5 and data["length_mm"] == 23 and data["name"] == "5layer"
    # the CLI reads the file as a spec: the same part as the preset with the same changes
    code, _, err = cli_json("build", str(exported), "-o", str(tmp_path / "a.stl"))
    assert code == 0, err
    code, _, err = cli_json("build", "5layer", "--set", "ties.rings=5", "--set", "length_mm=23",
                            "-o", str(tmp_path / "b.stl"))
    assert (tmp_path / "a.stl").read_bytes() == (tmp_path / "b.stl").read_bytes()

    # import it into a fresh tab
    page = open_page(browser, url)
    assert page.get_attribute("#corner-mark", "data-hz") != corner
    n = responses(page)
    page.set_input_files("#import", str(exported))
    wait_response(page, n)
    assert page.get_attribute("#corner-mark", "data-hz") == corner
    assert page.input_value('input[name="ties.rings"]') == "5"
    # a bad file: the CLI's message for that file, the last good state kept
    bad = tmp_path / "broken.json"
    bad.write_text(exported.read_text().replace('"length_mm": 23', '"length_mm": -4'))
    page.set_input_files("#import", str(bad))
    page.wait_for_selector("#error:not([hidden])")
    proc = subprocess.run([sys.executable, "-m", "pcprint", "response", bad.name], capture_output=True, cwd=tmp_path)
    assert proc.returncode == 2
    assert page.text_content("#error") == proc.stderr.decode("utf-8", "replace").strip()
    assert page.get_attribute("#corner-mark", "data-hz") == corner
    page.screenshot(path=str(shots / "10-imported-bad-file.png"))


def test_saving_over_a_design_asks_first(browser, server):
    url, designs = server
    page = open_page(browser, url)
    page.fill("#save-name", "asked")
    page.click("#save")
    page.wait_for_function("document.getElementById('save-status').textContent === 'saved asked.yaml'")
    first = (designs / "asked.yaml").read_text()
    n = change(page, 'input[name="length_mm"]', 25)
    wait_response(page, n)
    dialogs = []

    def answer(accept):
        def on_dialog(d):
            dialogs.append(d.message)
            d.accept() if accept else d.dismiss()
        return on_dialog

    handler = answer(False)
    page.on("dialog", handler)
    page.click("#save")
    page.wait_for_function("document.getElementById('save-status').textContent.startsWith('not saved')")
    assert dialogs == ['A saved design "asked" exists. Replace it?']
    assert (designs / "asked.yaml").read_text() == first
    page.remove_listener("dialog", handler)
    page.on("dialog", answer(True))
    page.evaluate("document.getElementById('save-status').textContent = ''")
    page.click("#save")
    page.wait_for_function("document.getElementById('save-status').textContent === 'saved asked.yaml'")
    assert len(dialogs) == 2
    assert "length_mm: 25" in (designs / "asked.yaml").read_text()


def test_batch_export_downloads_every_preset(browser, server, tmp_path):
    import zipfile

    url, _ = server
    page = open_page(browser, url, accept_downloads=True)
    with page.expect_download(timeout=180000) as info:
        page.click("#batch")
    assert info.value.suggested_filename == "pcprint-designs.zip"
    got = tmp_path / "all.zip"
    info.value.save_as(got)
    names = zipfile.ZipFile(got).namelist()
    code, out, _ = cli_json("presets", "list", "--json")
    passing = sorted(p["name"] for p in json.loads(out) if p["rules"] == "pass")
    assert len(passing) >= 5
    assert sorted(n[len("presets/"):-4] for n in names if n.startswith("presets/") and n.endswith(".stl")) == passing
    assert sorted(n[len("presets/"):-5] for n in names if n.startswith("presets/") and n.endswith(".json")) == passing
    code, _, err = cli_json("build", "3layer", "-o", str(tmp_path / "3layer.stl"))
    assert zipfile.ZipFile(got).read("presets/3layer.stl") == (tmp_path / "3layer.stl").read_bytes()


def test_design_panel_takes_the_target_options(browser, server, tmp_path):
    url, _ = server
    page = open_page(browser, url)
    n = responses(page)
    page.select_option("#preset", "3layer")
    wait_response(page, n)
    page.fill("#target-corner_hz", "600")
    page.fill("#target-stopband", "60=15")
    page.fill("#target-max_peak_db", "0.5")
    page.fill("#target-margin_pct", "5")
    page.fill("#target-samples", "100")
    n = responses(page)
    page.click("#target-run")
    page.wait_for_function("document.getElementById('target-status').textContent.startsWith('found')", timeout=180000)
    wait_response(page, n)
    proc = subprocess.run([sys.executable, "-m", "pcprint", "design", "--corner-hz", "600", "--from", "3layer",
                           "--samples", "100", "--stopband", "60=15", "--max-peak-db", "0.5", "--margin-pct", "5",
                           "-o", "designed.yaml"], capture_output=True, cwd=tmp_path)
    assert proc.returncode == 0
    err = proc.stderr.decode("utf-8", "replace").splitlines()
    assert page.text_content("#target-lines").splitlines() == [x for x in err if x.startswith(("curve: ", "binding: ",
                                                                                               "margin: "))]
    assert "every free size 5 % clear of every rule" in page.text_content("#target-status")
    assert page.get_attribute("#corner-mark", "data-hz") == corner_of(str(tmp_path / "designed.yaml"))
    # a bad option: the CLI's message
    page.fill("#target-stopband", "60=x")
    page.click("#target-run")
    page.wait_for_selector("#error:not([hidden])")
    assert page.text_content("#error").startswith("Error: --stopband 60=x: cannot parse '60=x'")


def test_trust_verdict_and_interval_in_the_response_panel(browser, server, shots):
    url, _ = server
    page = open_page(browser, url)
    page.wait_for_function("document.getElementById('interval').dataset.ci95", timeout=60000)
    code, out, err = cli_json("response", "5layer", "--json")
    rep = json.loads(out)[0]
    lines = err.splitlines()
    trust_line = next(x for x in lines if x.startswith("model trust region: "))
    interval_line = next(x for x in lines if x.startswith("-3 dB point 95 % interval"))
    # (5 layers: outside on whole_part_corner, its whole part has no oval -3 dB point)
    assert page.get_attribute("#trust", "data-verdict") == "outside" == rep["trust"]["verdict"]
    assert page.text_content("#trust b") == f"OUTSIDE the model's trust region ({', '.join(rep['trust']['failed'])})"
    assert page.text_content("#trust .line") == trust_line
    assert page.text_content("#interval") == interval_line
    assert json.loads(page.get_attribute("#interval", "data-ci95")) == rep["response"]["corner_interval"]["corner_hz_ci95"]
    assert page.locator("#model-ci").count() == 1
    # a design outside the trust region says so, with the checks that fail
    n = responses(page)
    page.select_option("#preset", "minimal")
    wait_response(page, n)
    code, out, err = cli_json("response", "minimal", "--json")
    rep = json.loads(out)[0]
    assert rep["trust"]["verdict"] == "outside"
    assert page.get_attribute("#trust", "data-verdict") == "outside"
    assert page.text_content("#trust b") == f"OUTSIDE the model's trust region ({', '.join(rep['trust']['failed'])})"
    want = next(x for x in err.splitlines() if x.startswith("-3 dB point 95 % interval"))
    page.wait_for_function(f"document.getElementById('interval').textContent === {json.dumps(want)}", timeout=60000)
    bad, *_ = _labels_outside(page)
    assert bad == []
    page.screenshot(path=str(shots / "11-trust-outside.png"))
    assert page.errors == []


# ---- the page tells the truth about its state ----------------------------------------------------
def loaded(page) -> str:
    return page.text_content("#loaded")


def test_header_names_what_is_loaded(browser, server, tmp_path, shots):
    url, designs = server
    page = open_page(browser, url)
    assert loaded(page) == "preset 5layer" and page.input_value("#preset") == "5layer"
    n = change(page, 'input[name="length_mm"]', 21)
    wait_response(page, n)
    assert loaded(page) == "preset 5layer (changed)"
    # a saved design, opened: named as such, the preset list no longer claims a preset
    page.fill("#save-name", "header_one")
    page.click("#save")
    page.wait_for_function("document.getElementById('save-status').textContent === 'saved header_one.yaml'")
    n = responses(page)
    page.select_option("#designs", "header_one")
    wait_response(page, n)
    assert loaded(page) == "saved design header_one" and page.input_value("#preset") == ""
    # an imported spec file
    (tmp_path / "mine.yaml").write_bytes((designs / "header_one.yaml").read_bytes())
    n = responses(page)
    page.set_input_files("#import", str(tmp_path / "mine.yaml"))
    wait_response(page, n)
    assert loaded(page) == "imported file mine.yaml"
    page.screenshot(path=str(shots / "10-header-import.png"))


def test_an_imported_report_is_read_for_its_spec(browser, server, tmp_path):
    url, _ = server
    code, _, err = cli_json("build", "3layer", "--set", "length_mm=24", "-o", str(tmp_path / "r.stl"),
                            "--report", str(tmp_path / "r.json"))
    assert code == 0, err
    page = open_page(browser, url)
    n = responses(page)
    page.set_input_files("#import", str(tmp_path / "r.json"))
    wait_response(page, n)
    assert loaded(page) == "the spec in the imported report r.json"
    assert page.get_attribute("#corner-mark", "data-hz") == corner_of("3layer", "--set", "length_mm=24")
    # a report without its spec: said what to import instead
    rep = json.loads((tmp_path / "r.json").read_text())
    del rep["spec"]
    (tmp_path / "nospec.json").write_text(json.dumps(rep))
    page.set_input_files("#import", str(tmp_path / "nospec.json"))
    page.wait_for_selector("#error:not([hidden])")
    assert page.text_content("#error") == (
        "Error: nospec.json: a pcprint report without its spec (a spec to import: the Spec YAML or Spec JSON "
        "download, or a report that holds its spec)")


def test_save_status_follows_the_servers_answer(browser, server):
    url, designs = server
    before = sorted(designs.rglob("*"))  # the server is shared: other tests' designs may be there
    page = open_page(browser, url)
    page.fill("#save-name", "a/b")
    page.click("#save")
    page.wait_for_function("document.getElementById('save-status').dataset.state === 'refused'")
    status = page.text_content("#save-status")
    assert status.startswith("not saved: design: 'a/b' is not a design name") and "saved a/b" not in status
    assert sorted(designs.rglob("*")) == before


def test_the_overlay_has_a_legend_entry(browser, server):
    url, _ = server
    page = open_page(browser, url)
    assert page.locator("#overlay-key").count() == 0
    page.select_option("#overlay", "3layer")
    page.wait_for_selector("#overlay-key")
    assert page.text_content("#overlay-key") == "— 3layer (overlay)"
    assert page.locator("path.overlay").count() == 1


# ---- a part you can read ----------------------------------------------------------------------
IN_VIEW = """() => {
  const V = window.studioView, THREE_box = V.box, c = V.camera;
  c.updateMatrixWorld(); c.updateProjectionMatrix();
  const out = [];
  for (const x of [THREE_box.min.x, THREE_box.max.x]) for (const y of [THREE_box.min.y, THREE_box.max.y])
    for (const z of [THREE_box.min.z, THREE_box.max.z]) {
      const p = THREE_box.min.clone().set(x, y, z).project(c);
      out.push([p.x, p.y]);
    }
  return out;
}"""


def corners_in_view(page) -> bool:
    return all(abs(x) <= 1 and abs(y) <= 1 for x, y in page.evaluate(IN_VIEW))


def test_camera_frames_each_rebuild_until_moved_and_the_frame_button(browser, server, shots):
    url, _ = server
    page = open_page(browser, url)
    assert corners_in_view(page)
    b = builds(page)
    change(page, 'input[name="length_mm"]', 60)  # a much longer part: still all in view
    page.wait_for_function(f"Number(document.body.dataset.builds) > {b}", timeout=60000)
    assert corners_in_view(page)
    # moved by the user: a rebuild keeps the camera where it is
    drag(page)
    page.mouse.wheel(0, -2000)  # zoom in, so the part no longer fits
    cam = None
    for _ in range(50):  # (the browser may deliver a long wheel turn as several events)
        page.wait_for_timeout(300)
        now = page.evaluate("window.studioView.camera.position.toArray()")
        if now == cam:
            break
        cam = now
    b = builds(page)
    change(page, 'input[name="length_mm"]', 55)
    page.wait_for_function(f"Number(document.body.dataset.builds) > {b}", timeout=60000)
    assert page.evaluate("window.studioView.camera.position.toArray()") == cam
    assert not corners_in_view(page)
    page.click("#frame")
    assert corners_in_view(page)
    page.screenshot(path=str(shots / "11-framed.png"))


def run_lengths(row) -> list[tuple[int, int]]:
    runs: list[tuple[int, int]] = []
    for v in row:
        if runs and runs[-1][0] == v:
            runs[-1] = (v, runs[-1][1] + 1)
        else:
            runs.append((int(v), 1))
    return runs


def test_section_is_pcprint_renders_and_shows_resin_at_the_lamellae(browser, server, tmp_path, shots):
    import base64
    import io

    import matplotlib.image as mpimg
    import numpy as np

    url, _ = server
    page = open_page(browser, url)
    b = builds(page)
    page.select_option("#preset", "3layer")
    page.wait_for_function(f"Number(document.body.dataset.builds) > {b} && "
                           "document.body.dataset.sectionKey === document.body.dataset.buildKey", timeout=60000)
    key = page.evaluate("document.body.dataset.buildKey")
    data = base64.b64decode(page.evaluate("""async (key) => {
        const b = new Uint8Array(await (await fetch(`/api/section/${key}`)).arrayBuffer());
        let s = ''; for (const x of b) s += String.fromCharCode(x); return btoa(s); }""", key))
    code, _, err = cli_json("render", "3layer", "-o", str(tmp_path / "3layer.png"))
    assert code == 0, err
    assert data == (tmp_path / "3layer.png").read_bytes()  # pcprint render's drawing, byte for byte
    # as the page shows it: resin (filled) where the lamellae are, fluid between them
    from pcprint.io.section import FLUID_COLOR, RESIN_COLOR

    png = page.locator("#section-img").screenshot()
    (shots / "12-section.png").write_bytes(png)
    img = mpimg.imread(io.BytesIO(png), format="png")[..., :3]

    def near(hex_colour):
        want = np.array([int(hex_colour[i:i + 2], 16) / 255 for i in (1, 3, 5)])
        return np.abs(img - want).max(axis=2) < 0.12

    resin, fluid = near(RESIN_COLOR), near(FLUID_COLOR)
    assert resin.sum() > 2000 and fluid.sum() > 2000
    # the row through the middle of the part, across the axis: core, then per layer a
    # fluid gap and a resin lamella, on both sides of the axis
    rows = np.nonzero(resin.any(axis=1))[0]
    mid = (rows.min() + rows.max()) // 2
    kinds = np.where(resin[mid], 1, np.where(fluid[mid], 2, 0))
    runs = [(k, n) for k, n in run_lengths(kinds) if k and n >= 2]
    resin_runs = sum(1 for k, n in runs if k == 1)
    fluid_runs = sum(1 for k, n in runs if k == 2)
    assert fluid_runs >= 2 * 3 and resin_runs >= 2 * 3 + 1, runs  # 3 layers each side, the core between


def test_a_finding_in_the_layers_table_does_not_stretch_it(browser, server, shots):
    url, _ = server
    page = open_page(browser, url)
    height = page.locator("table.layers").bounding_box()["height"]
    n = change(page, 'input[name="layers.0.gap_mm"]', 0.8)
    wait_response(page, n)
    page.wait_for_selector('td[data-path="layers.0.gap_mm"] sup.marker')
    assert abs(page.locator("table.layers").bounding_box()["height"] - height) < 1  # (not a line taller)
    marker = page.text_content('td[data-path="layers.0.gap_mm"] sup.marker')
    notes = page.locator(f'#layer-notes .finding[data-marker="{marker}"]')
    assert notes.count() == 1 and notes.text_content().startswith(f"{marker}: error gap.sealed_min: ")
    page.locator("#layers-box").screenshot(path=str(shots / "13-layer-notes.png"))


# ---- parity with the command line ---------------------------------------------------------------
def test_compare_mains_normalise_and_bootstrap_are_pcprint_compares(browser, server, tmp_path):
    example = Path(__file__).parents[1] / "examples" / "shaker-3layer-synthetic.csv"
    url, _ = server
    page = open_page(browser, url)
    n = responses(page)
    page.select_option("#preset", "3layer")
    wait_response(page, n)
    page.fill("#amp-gain", "1e9")
    page.set_input_files("#csv", str(example))
    page.wait_for_function("document.getElementById('compare-lines').textContent.includes('deviation from the model')", timeout=SLOW_MS)
    assert "--mains 60 masks them" in page.text_content("#compare-lines")  # the warning, and the page offers it
    page.select_option("#cmp-mains", "60")
    page.wait_for_function("document.getElementById('compare-lines').textContent.includes('masked: 60 Hz')", timeout=SLOW_MS)
    page.select_option("#cmp-bootstrap", "points")
    page.fill("#cmp-resamples", "200")
    page.dispatch_event("#cmp-resamples", "change")
    page.wait_for_function("document.getElementById('compare-lines').textContent.includes('200 resamples')", timeout=SLOW_MS)
    (tmp_path / example.name).write_bytes(example.read_bytes())
    proc = subprocess.run([sys.executable, "-m", "pcprint", "compare", "3layer", example.name, "--amp-gain", "1e9",
                           "--mains", "60", "--bootstrap", "points", "--resamples", "200"], capture_output=True,
                          cwd=tmp_path)
    assert proc.returncode == 0
    lines = page.text_content("#compare-lines")
    assert lines == proc.stderr.decode("utf-8", "replace").rstrip("\n")
    assert "rms 0.33 dB" in lines and "spike" not in lines
    n_points = page.locator("#plot circle.measured").count()
    assert 0 < n_points < 3 * 74  # the masked points are not drawn


def test_design_panel_controls_come_from_the_options_table(browser, server, monkeypatch):
    from pcprint.inverse import request as design_request

    url, _ = server
    page = open_page(browser, url)
    offered = [o for o in design_request.OPTIONS if o.page]
    flags = page.eval_on_selector_all("#target-options label", "els => els.map(e => e.dataset.flag)")
    assert flags == [o.flag for o in offered]  # every option of pcprint design the page may offer, in its order
    assert page.locator("#target-match").count() == 0  # (it names a file on this machine)
    kinds = {o.name: o.kind for o in offered}
    assert page.get_attribute("#target-seed", "max") == "4294967295" and kinds["trust"] == "choice"
    assert page.eval_on_selector_all("#target-trust option", "els => els.map(e => e.value)") == ["", "inside", "any"]
    # a new option in the table appears on the page, with its help
    new = design_request.Option("wobble_hz", "--wobble-hz", "float", "A new option.", default=3.0)
    monkeypatch.setattr(design_request, "OPTIONS", (*design_request.OPTIONS, new))
    page = open_page(browser, url)
    assert page.get_attribute("#target-wobble_hz", "placeholder") == "3"  # (3.0 as JavaScript writes it)
    assert page.get_attribute('#target-options label[data-flag="--wobble-hz"]', "title") == "--wobble-hz: A new option."


def _colour(hex_colour):
    import numpy as np

    return np.array([int(hex_colour[i:i + 2], 16) / 255 for i in (1, 3, 5)])


def _cut_points(design, y_mm: float) -> tuple[list, list, float]:
    """Where the plane y = ``y_mm`` cuts each lamella and each cavity, mid-way across the
    cut (x [mm], on both sides of the axis), and a height z between the tie rings (the
    ties bridge the gaps there): from the design's radii, not from pixels."""
    import math

    def mid(r0, r1):
        return 0.5 * (math.sqrt(r0 * r0 - y_mm * y_mm) + math.sqrt(r1 * r1 - y_mm * y_mm))

    lamellae = [mid(la.gap_outer_radius_mm, la.wall_outer_radius_mm) for la in design.layers
                if la.gap_outer_radius_mm > abs(y_mm)]
    cavities = [mid(la.gap_inner_radius_mm, la.gap_outer_radius_mm) for la in design.layers
                if la.gap_inner_radius_mm > abs(y_mm)]
    z0, z1 = design.cavity_z_mm
    stops = sorted([z0, z1, *design.tie_rings_z_mm()])
    lo, hi = max(zip(stops, stops[1:]), key=lambda ab: ab[1] - ab[0])  # the widest stretch free of ties
    return [s * x for x in lamellae for s in (1, -1)], [s * x for x in cavities for s in (1, -1)], 0.5 * (lo + hi)


def test_the_section_plane_caps_the_cut_with_resin_and_fluid(browser, server, shots):
    """The 3D view's cut face is filled: pcprint render's resin colour at every lamella's
    radius on the cut, its fluid colour at every cavity's, through the axis and with the
    plane moved off it (the cut of each annulus then lies at sqrt(r^2 - y^2))."""
    import io

    import matplotlib.image as mpimg
    import numpy as np

    from pcprint import api
    from pcprint.io.section import FLUID_COLOR, RESIN_COLOR

    url, _ = server
    page = open_page(browser, url)
    design = api.load("5layer")
    radius = design.outer_radius_mm
    for i, t in enumerate((0.0, 0.5)):
        page.fill("#section", str(t))
        page.dispatch_event("#section", "input")
        y = t * radius
        page.wait_for_function(f"document.body.dataset.capKey === document.body.dataset.buildKey && "
                               f"Math.abs(Number(document.body.dataset.capY) - {y}) < 1e-9", timeout=30000)
        png = page.locator("#view canvas").screenshot()
        (shots / f"13-cap-{i}.png").write_bytes(png)
        img = mpimg.imread(io.BytesIO(png), format="png")[..., :3]
        lamellae, cavities, z = _cut_points(design, y)
        assert len(lamellae) == (2 * len(design.layers) if t == 0 else 6) and len(cavities) == len(lamellae)
        for xs, want, what in ((lamellae, RESIN_COLOR, "resin"), (cavities, FLUID_COLOR, "fluid")):
            for x in xs:
                px, py = page.evaluate("([x, y, z]) => window.studioView.toCanvas(x, y, z)", [x, y, z])
                got = img[int(round(py)), int(round(px))]
                assert np.abs(got - _colour(want)).max() < 0.04, (what, x, z, t, got)
    assert page.errors == []


def test_a_response_fills_the_layers_table_in_place_and_keeps_the_caret(browser, server):
    """The layers table is made again only when the number of layers changes: a response fills
    its cells in place (the same row nodes), and the field being edited keeps its focus, its
    text and its caret (typing on goes in where the caret was)."""
    url, _ = server
    page = open_page(browser, url)
    rows_kept = """() => { const now = [...document.querySelectorAll('table.layers tr')];
        return now.length === window.rowsBefore.length && now.every((r, i) => r === window.rowsBefore[i]); }"""
    page.evaluate("window.rowsBefore = [...document.querySelectorAll('table.layers tr')]")
    field = 'input[name="layers.1.gap_mm"]'
    n = responses(page)
    page.fill(field, "1.6")
    page.press(field, "Home")  # the caret at the start
    page.dispatch_event(field, "change")
    wait_response(page, n)
    assert page.get_attribute("#corner-mark", "data-hz") == corner_of("5layer", "--set", "layers.1.gap_mm=1.6")
    assert page.evaluate(rows_kept)
    assert page.evaluate(f"document.activeElement === document.querySelector('{field}')")
    page.keyboard.type("2")
    assert page.input_value(field) == "21.6"  # (a value set anew would have put the caret at the end)

    # the graded profile is a draft until applied: a response that leaves the design's value
    # for one of its inputs alone leaves what was typed there
    page.fill("#g-gap0", "1.2")  # (the field left: its text, 21.6, is committed)
    page.fill("#g-gap1", "2")
    page.wait_for_function("window.studio.spec.layers[1].gap_mm === 21.6")
    n = change(page, 'input[name="layers.0.wall_mm"]', 1.1)
    wait_response(page, n)
    assert (page.input_value("#g-gap0"), page.input_value("#g-gap1")) == ("1.2", "2")
    assert page.input_value("#g-wall0") == "1.1"  # (its design value changed: it follows)
    # the same number of layers, every value new: the cells show the server's, in place
    page.click("#g-apply")
    page.wait_for_function("window.studio.spec.layers[0].gap_mm === 1.2 && window.studio.overrides.size === 1")
    spec = page.evaluate("window.studio.spec.layers")
    assert [round(x["gap_mm"], 9) for x in spec] == [1.2, 1.4, 1.6, 1.8, 2.0]
    assert page.evaluate(rows_kept)
    shown = [float(page.input_value(f'input[name="layers.{i}.gap_mm"]')) for i in range(5)]
    assert shown == [x["gap_mm"] for x in spec]
    # another number of layers: the table is made again, one row per layer
    n = responses(page)
    page.locator("table.layers button").last.click()  # remove the last layer
    wait_response(page, n)
    assert page.evaluate("document.querySelectorAll('table.layers tr').length") == 1 + 4
    assert not page.evaluate(rows_kept)
    assert page.errors == []


def test_the_plot_is_drawn_without_a_forced_layout_and_measures_its_labels_as_svg_does(browser, server):
    """Drawing the plot asks the browser for no layout (no getBBox): the boxes its margins are
    fitted by come from a canvas in the plot's font, and they are SVG's own (getBBox) for every
    label drawn, within half a unit."""
    url, _ = server
    page = open_page(browser, url)
    page.evaluate("""() => { window.bboxCalls = 0; const own = SVGGraphicsElement.prototype.getBBox;
        SVGGraphicsElement.prototype.getBBox = function () { window.bboxCalls += 1; return own.call(this); }; }""")
    n = change(page, 'input[name="layers.0.gap_mm"]', 1.3)
    wait_response(page, n)
    page.select_option("#overlay", "3layer")  # the legend grows by the overlay's entry
    page.wait_for_selector("#overlay-key")
    assert page.evaluate("window.bboxCalls") == 0
    boxes = page.evaluate("""() => [...document.querySelectorAll('#plot text')].map((t) => {
        const b = t.getBBox();
        const mine = window.studioPlot.labelBox({ x: Number(t.getAttribute('x')), y: Number(t.getAttribute('y')),
            anchor: t.getAttribute('text-anchor') || 'start', text: t.textContent.replace(/\\s+/g, ' ') });
        return [t.textContent, [b.x, b.y, b.width, b.height], [mine.x, mine.y, mine.width, mine.height]]; })""")
    assert len(boxes) > 15
    for text, svg, mine in boxes:
        assert max(abs(a - b) for a, b in zip(svg, mine)) < 0.5, (text, svg, mine)
    assert page.errors == []


def test_the_view_draws_once_per_rebuild_and_keeps_its_shaders(browser, server):
    """The 3D view is made ready in the page's idle time; a rebuild draws it once (and once more
    for the cut face when that comes), and moving the section plane compiles no shader again
    (the cut face's materials are kept: a material disposed frees its program)."""
    url, _ = server
    page = open_page(browser, url)
    page.wait_for_function("document.body.dataset.viewReady === '1'", timeout=60000)
    page.wait_for_function("document.body.dataset.capKey === document.body.dataset.buildKey", timeout=60000)
    page.evaluate("""() => { const r = window.studioView.renderer, own = r.render.bind(r);
        window.renders = 0; r.render = (...a) => { window.renders += 1; return own(...a); }; }""")
    programs = "window.studioView.renderer.info.programs.map((p) => p.id)"
    before = page.evaluate(programs)
    b = builds(page)
    change(page, 'input[name="layers.0.gap_mm"]', 1.4)
    page.wait_for_function(f"Number(document.body.dataset.builds) > {b} && "
                           "document.body.dataset.capKey === document.body.dataset.buildKey", timeout=60000)
    page.wait_for_timeout(300)  # (a frame asked for late would show here)
    assert page.evaluate("window.renders") == 2  # the rebuild's frame, and the cut face's
    for t in ("0.4", "-0.3"):
        page.fill("#section", t)
        page.dispatch_event("#section", "input")
        page.wait_for_function(
            f"Math.abs(Number(document.body.dataset.capY) - {float(t)} * window.studioView.radius) < 1e-9", timeout=30000)
    assert page.evaluate(programs) == before
    assert page.errors == []
