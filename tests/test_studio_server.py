"""pcprint studio's server over HTTP: the same numbers, messages and bytes as the CLI; the
safety of a local server (Host, Origin, body size, no path outside the designs folder);
errors never stop it. (The page itself: tests/test_studio_browser.py.)"""

from __future__ import annotations

import http.client
import json
import socket
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("starlette")
pytest.importorskip("uvicorn")

from studio_server import running  # noqa: E402

GAP = "layers.0.gap_mm=1.5"


def cli(*args, cwd=None):
    # the CLI runs the same pcprint as the in-process server (a checkout's, under `python -m
    # pytest` from it, or the installed one): its built-in presets, and so the file names its
    # reports record, are then the same
    import os

    import pcprint

    env = {**os.environ, "PYTHONPATH": str(Path(pcprint.__file__).resolve().parents[1])}
    proc = subprocess.run([sys.executable, "-m", "pcprint", *args], capture_output=True, cwd=cwd, env=env)
    return proc.returncode, proc.stdout, proc.stderr.decode("utf-8", "replace")


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    designs = tmp_path_factory.mktemp("designs")
    with running(designs) as url:
        yield url, designs


def request(url, method, path, body=None, headers=None, raw=None):
    host_port = url.split("//")[1]
    conn = http.client.HTTPConnection(host_port, timeout=120)
    data = raw if raw is not None else (json.dumps(body).encode() if body is not None else None)
    hdrs = {"Content-Type": "application/json"} if data is not None else {}
    hdrs.update(headers or {})
    skip_host = "Host" in hdrs
    conn.putrequest(method, path, skip_host=skip_host)
    for k, v in hdrs.items():
        conn.putheader(k, v)
    if data is not None and "Content-Length" not in hdrs and "Transfer-Encoding" not in hdrs:
        conn.putheader("Content-Length", str(len(data)))
    conn.endheaders()
    if data is not None:
        conn.send(data)
    resp = conn.getresponse()
    payload = resp.read()
    conn.close()
    return resp.status, payload, resp.getheader("content-type") or ""


def post(url, path, body, **kw):
    status, payload, ctype = request(url, "POST", path, body, **kw)
    return status, (json.loads(payload) if "json" in ctype else payload)


def state(preset="5layer", *overrides):
    return {"source": {"preset": preset}, "overrides": list(overrides)}


# ---- the same numbers and messages as the CLI --------------------------------------------
def test_response_is_the_clis(server):
    url, _ = server
    status, r = post(url, "/api/response", state("5layer", GAP))
    assert status == 200, r
    code, out, err = cli("response", "5layer", "--set", GAP, "--json")
    assert code == 0
    rep = json.loads(out)[0]
    assert r["corner_hz"] == rep["response"]["corner_hz"]
    row = err.splitlines()[1].split()  # the summary table's row for 5layer
    assert r["summary"]["corner"] == f"{row[1]} Hz"
    assert r["summary"]["static"] == f"{row[2]} dB"
    assert r["summary"]["peak"] == f"{row[3]} dB"
    assert r["summary"]["fluid"] == f"{row[6]} mL"
    assert len(r["curve"]["freq_hz"]) == len(r["curve"]["db"]) == 421


def test_response_builds_no_mesh(server, monkeypatch):
    import pcprint.geometry

    def refuse(*a, **k):
        raise AssertionError("a response update built a mesh")

    monkeypatch.setattr(pcprint.geometry, "build_part", refuse)
    url, _ = server
    status, r = post(url, "/api/response", state("3layer", "layers.1.wall_mm=1.2"))
    assert status == 200, r
    status, r = post(url, "/api/build", state("3layer", "layers.1.wall_mm=1.2"))
    assert status == 500 and "a response update built a mesh" in r["error"][0]  # (the build does build)


def test_bad_value_gives_the_clis_message_and_server_goes_on(server):
    url, _ = server
    status, r = post(url, "/api/response", state("5layer", "layers.0.gap_mm=-1"))
    code, _, err = cli("response", "5layer", "--set", "layers.0.gap_mm=-1")
    assert code == 2 and status == 422
    assert r["error"] == err.splitlines() and r["exit_code"] == 2
    assert r["paths"] == ["layers.0.gap_mm"]
    assert post(url, "/api/response", state("5layer"))[0] == 200


def test_bomb_refused_before_work_with_the_clis_message(server):
    url, _ = server
    bomb = "ties.per_ring=100000"
    status, r = post(url, "/api/build", state("5layer", bomb))
    code, _, err = cli("build", "5layer", "--set", bomb, "-o", "-")
    assert status == 422 and code == 2
    assert r["error"] == err.splitlines()


def test_internal_error_is_one_line_and_server_goes_on(server, monkeypatch):
    from pcprint import api

    def broken(*a, **k):
        raise RuntimeError("deliberately broken")

    url, _ = server
    monkeypatch.setattr(api, "respond", broken)
    status, r = post(url, "/api/response", state("5layer"))
    assert status == 500 and r["exit_code"] == 4
    assert r["error"][0].startswith("internal error: RuntimeError: deliberately broken (pcprint ")
    monkeypatch.undo()
    assert post(url, "/api/response", state("5layer"))[0] == 200


@pytest.mark.parametrize("kind,args,file", [("stl", ["-o", "x.stl"], "x.stl"), ("3mf", ["-o", "x.3mf"], "x.3mf"),
                                            ("json", ["-o", "3layer.stl", "--report", "3layer.json"], "3layer.json")])
def test_downloads_are_the_bytes_the_cli_writes(server, tmp_path, kind, args, file):
    url, _ = server
    status, data, _ = request(url, "POST", f"/api/download/{kind}", state("3layer", GAP))
    assert status == 200, data
    code, _, err = cli("build", "3layer", "--set", GAP, *args, cwd=tmp_path)
    assert code == 0, err
    assert data == (tmp_path / file).read_bytes()
    if kind == "json":  # the report names the part it belongs with, as the CLI's does
        assert json.loads(data)["outputs"][0]["path"] == "3layer.stl"


def test_yaml_download_loads_back_to_the_design(server, tmp_path):
    from pcprint import api

    url, _ = server
    status, data = post(url, "/api/download/yaml", state("5layer", GAP, "length_mm=22"))
    assert status == 200
    text = data.decode()
    assert "# Table 1: length 2 cm" in text  # the preset's comments are kept
    (tmp_path / "s.yaml").write_bytes(data)
    assert api.load(str(tmp_path / "s.yaml")) == api.load("5layer", [GAP, "length_mm=22"])
    # no changes: the preset's own bytes
    status, data = post(url, "/api/download/yaml", state("5layer"))
    assert data == (Path(__file__).parents[1] / "presets" / "5layer.yaml").read_bytes()


def test_download_refused_on_rule_errors(server):
    url, _ = server
    status, r = post(url, "/api/download/stl", state("5layer", "layers.0.gap_mm=0.3"))
    assert status == 422 and "design-rule error(s); nothing written" in r["error"][0]


# ---- saved designs ---------------------------------------------------------------------------
def test_save_and_reopen(server):
    url, designs = server
    status, r = post(url, "/api/save", {**state("5layer", GAP), "name": "my_design-1"})
    assert status == 200, r
    saved = designs / "my_design-1.yaml"
    assert saved.is_file() and "# Table 1" in saved.read_text()
    status, listing, _ = request(url, "GET", "/api/designs")
    assert {"name": "my_design-1"} in json.loads(listing)
    status, r = post(url, "/api/response", {"source": {"design": "my_design-1"}, "overrides": []})
    assert status == 200 and r["name"] == "my_design-1"
    status, again = post(url, "/api/response", state("5layer", GAP))
    assert r["corner_hz"] == again["corner_hz"]


@pytest.mark.parametrize("name", ["../evil", "..", "/tmp/evil", "a/b", ".hidden", "x.yaml", "a\\b", "", "é", "x" * 65])
def test_no_path_outside_the_designs_folder(server, name):
    url, designs = server
    before = set(designs.parent.rglob("*"))
    status, r = post(url, "/api/save", {**state("5layer"), "name": name})
    assert status == 422 and r["error"][0].startswith("Error: design: ")
    assert set(designs.parent.rglob("*")) == before
    status, r = post(url, "/api/response", {"source": {"design": name}, "overrides": []})
    assert status == 422


def test_symlink_out_of_the_designs_folder_refused(server, tmp_path):
    url, designs = server
    (tmp_path / "outside.yaml").write_text("pcprint: 1\n")
    (designs / "link.yaml").symlink_to(tmp_path / "outside.yaml")
    status, r = post(url, "/api/response", {"source": {"design": "link"}, "overrides": []})
    assert status == 422 and "leads outside the designs folder" in r["error"][0]


def test_presets_are_named_not_pathed(server):
    url, _ = server
    status, r = post(url, "/api/response", {"source": {"preset": "../../etc/passwd"}, "overrides": []})
    assert status == 422 and "no preset" in r["error"][0]


# ---- safety of a local server ----------------------------------------------------------------
def test_host_header_checked(server):
    url, _ = server
    port = url.rsplit(":", 1)[1]
    assert request(url, "GET", "/api/config", headers={"Host": f"127.0.0.1:{port}"})[0] == 200
    assert request(url, "GET", "/api/config", headers={"Host": f"localhost:{port}"})[0] == 200
    for bad in (f"evil.example:{port}", "127.0.0.1:1", "127.0.0.1", f"127.0.0.1.evil.example:{port}"):
        assert request(url, "GET", "/api/config", headers={"Host": bad})[0] == 421, bad


def test_cross_site_post_refused(server):
    url, _ = server
    status, r = post(url, "/api/response", state("5layer"), headers={"Origin": "http://evil.example"})
    assert status == 403 and "another site" in r["error"][0]
    status, _ = post(url, "/api/response", state("5layer"), headers={"Sec-Fetch-Site": "cross-site"})
    assert status == 403
    assert post(url, "/api/response", state("5layer"), headers={"Origin": url})[0] == 200


def test_body_limit(server):
    from pcprint.studio.server import MAX_BODY_BYTES

    url, _ = server
    big = b'{"x": "' + b"a" * MAX_BODY_BYTES + b'"}'
    status, payload, _ = request(url, "POST", "/api/response", raw=big)
    assert status == 413
    # without a Content-Length (chunked): counted as it arrives
    chunks = b"".join(f"{len(c):x}\r\n".encode() + c + b"\r\n" for c in [big[i:i + 65536] for i in range(0, len(big), 65536)])
    status, payload, _ = request(url, "POST", "/api/response", raw=chunks + b"0\r\n\r\n",
                                 headers={"Transfer-Encoding": "chunked"})
    assert status == 413
    assert post(url, "/api/response", state("5layer"))[0] == 200


def test_killed_request_does_not_stop_the_server(server):
    url, _ = server
    host, port = url.split("//")[1].split(":")
    body = json.dumps({**state("4layer", "layers.0.gap_mm=1.7"), "tab": "k", "seq": 1}).encode()
    for _ in range(3):
        s = socket.create_connection((host, int(port)))
        s.sendall(b"POST /api/build HTTP/1.1\r\nHost: %s:%s\r\nContent-Type: application/json\r\n"
                  b"Content-Length: %d\r\n\r\n" % (host.encode(), port.encode(), len(body)) + body)
        s.close()  # gone before the answer
    assert post(url, "/api/response", state("5layer"))[0] == 200
    status, r = post(url, "/api/build", state("4layer", "layers.0.gap_mm=1.7"))
    assert status == 200 and r["passed"]


def test_older_build_of_a_tab_is_dropped(tmp_path):
    from pcprint.studio.server import Studio

    st = Studio(designs_dir=tmp_path)
    st.announce({"tab": "t", "seq": 5})
    body = {**state("3layer"), "tab": "t", "seq": 3}
    assert st.build(body) == {"superseded": True}
    assert not st._builds
    assert st.build({**state("3layer"), "tab": "t", "seq": 5})["passed"]


# ---- the command ------------------------------------------------------------------------------
def test_the_warm_up_leaves_no_module_half_imported(tmp_path):
    # making the app loads nothing more (the server listens sooner); the warm-up that
    # `pcprint studio` runs once it listens (warm_up, whose first step this is) loads every
    # lazily imported module (the server's own and those they import lazily in turn), so no
    # request waits for a first load. In a fresh interpreter, so that no earlier test has
    # loaded them already.
    import os

    import pcprint

    code = ("import json, sys\n"
            "from pcprint.lazy import pending\n"
            "from pcprint.studio.server import Studio, create_app, finish_loading\n"
            "before = [n for n in ('pcprint.api', 'pcprint.io.plots', 'pcprint.inverse') if n in sys.modules]\n"
            "lazy = pending()\n"
            "create_app(Studio(designs_dir=sys.argv[1]), host='127.0.0.1', port=8765)\n"
            "made = pending()\n"
            "finish_loading()\n"
            "print(json.dumps({'before': before, 'lazy': lazy, 'made': made, 'after': pending()}))\n")
    env = {**os.environ, "PYTHONPATH": str(Path(pcprint.__file__).resolve().parents[1])}
    proc = subprocess.run([sys.executable, "-c", code, str(tmp_path)], capture_output=True, env=env, check=True)
    seen = json.loads(proc.stdout)
    assert seen["before"] == []  # lazy until then
    assert {"pcprint.studio.server.api", "pcprint.studio.server.plots", "pcprint.studio.server.inverse"} <= set(seen["lazy"])
    assert {"pcprint.studio.server.api", "pcprint.studio.server.plots", "pcprint.studio.server.inverse"} <= set(seen["made"])
    assert seen["after"] == []


def test_without_the_extra_one_line_exit_2(monkeypatch):
    from click.testing import CliRunner

    from pcprint.cli import main

    monkeypatch.setitem(sys.modules, "starlette", None)
    res = CliRunner().invoke(main, ["studio", "--no-browser"])
    assert res.exit_code == 2
    assert res.stderr == 'Error: pcprint studio needs the studio extra: pip install "pcprint[studio]"\n'


def test_other_host_warns(tmp_path):
    taken = socket.socket()
    taken.bind(("0.0.0.0", 0))
    taken.listen(1)
    port = taken.getsockname()[1]
    try:
        code, _, err = cli("studio", "--host", "0.0.0.0", "--port", str(port), "--no-browser", "--designs", str(tmp_path))
    finally:
        taken.close()
    lines = err.splitlines()
    assert lines[0].startswith("warning: listening on 0.0.0.0: other machines on the network can reach the page")
    assert code == 2 and lines[1].startswith(f"Error: --port: cannot listen on 0.0.0.0:{port}: ")


def test_bad_spec_argument_fails_before_serving(tmp_path):
    code, _, err = cli("studio", "nosuchpreset", "--no-browser")
    assert code == 2 and err.startswith("Error: nosuchpreset: neither a file nor a preset")


@pytest.mark.slow  # (one of the longest tests of the default run; CI runs it)
def test_design_for_a_target_is_pcprint_designs(server, tmp_path):
    from pcprint import api

    url, _ = server
    opts = {"corner_hz": 600, "from_spec": "3layer", "samples": 100}
    status, r = post(url, "/api/design", {"options": opts})
    assert status == 200, r
    code, _, err = cli("design", "--corner-hz", "600", "--from", "3layer", "--samples", "100", "-o", "designed.yaml",
                       cwd=tmp_path)
    assert code == 0, err
    assert api.parse(r["text"], "designed.yaml") == api.load(str(tmp_path / "designed.yaml"))
    status, r = post(url, "/api/design", {"options": {**opts, "from_spec": "../x"}})
    assert status == 422 and "no preset" in r["error"][0]


def test_compare_messages_name_the_file_as_the_cli(server, tmp_path):
    url, _ = server
    (tmp_path / "bad.csv").write_text("freq_hz,transmittance_db\n1,x\n2,y\n")
    status, r = post(url, "/api/compare", {**state("3layer"), "csv": (tmp_path / "bad.csv").read_text(),
                                           "filename": "bad.csv"})
    code, _, err = cli("compare", "3layer", "bad.csv", cwd=tmp_path)
    assert status == 422 and code == 2
    assert r["error"] == err.splitlines()


def test_nesting_bomb_in_a_spec_text_refused_with_the_clis_message(server, tmp_path):
    url, _ = server
    text = "pcprint: 1\nlayers: " + "[" * 200 + "]" * 200 + "\n"
    (tmp_path / "deep.yaml").write_text(text)
    status, r = post(url, "/api/response", {"source": {"text": text, "filename": "deep.yaml"}, "overrides": []})
    code, _, err = cli("response", "deep.yaml", cwd=tmp_path)
    assert status == 422 and code == 2
    assert r["error"] == err.splitlines()


# ---- parameter sets: overwrite, JSON export/import, the batch zip ------------------------------
def test_save_refuses_to_overwrite_without_the_flag(server):
    url, designs = server
    assert post(url, "/api/save", {**state("5layer"), "name": "kept"})[0] == 200
    first = (designs / "kept.yaml").read_bytes()
    status, r = post(url, "/api/save", {**state("5layer", "length_mm=24"), "name": "kept"})
    assert status == 409 and r["exists"] is True and r["exit_code"] == 2
    assert r["error"] == ["Error: kept.yaml: a saved design of that name exists; not overwritten "
                          "(save with overwrite to replace it)"]
    assert (designs / "kept.yaml").read_bytes() == first
    for not_true in (1, "true", "yes"):  # only JSON true replaces
        assert post(url, "/api/save", {**state("5layer", "length_mm=24"), "name": "kept", "overwrite": not_true})[0] == 409
    status, r = post(url, "/api/save", {**state("5layer", "length_mm=24"), "name": "kept", "overwrite": True})
    assert status == 200
    assert "length_mm: 24" in (designs / "kept.yaml").read_text()


def test_spec_json_export_is_a_spec_the_cli_builds_the_same(server, tmp_path):
    url, _ = server
    changes = ("ties.rings=5", "layers.2.wall_mm=1.3")
    status, data, ctype = request(url, "POST", "/api/download/spec-json", state("5layer", *changes))
    assert status == 200 and ctype == "application/json"
    exported = tmp_path / "mine.spec.json"
    exported.write_bytes(data)
    tree = json.loads(data)
    assert tree["name"] == "5layer" and tree["ties"]["rings"] == 5 and tree["layers"][2]["wall_mm"] == 1.3
    sets = [a for c in changes for a in ("--set", c)]
    code, _, err = cli("build", str(exported), "-o", str(tmp_path / "a.stl"), "--report", str(tmp_path / "a.json"))
    assert code == 0, err
    code, _, err = cli("build", "5layer", *sets, "-o", str(tmp_path / "b.stl"), "--report", str(tmp_path / "b.json"))
    assert code == 0, err
    assert (tmp_path / "a.stl").read_bytes() == (tmp_path / "b.stl").read_bytes()
    # imported (the page sends the file's text): the CLI's numbers for that file
    status, r = post(url, "/api/response", {"source": {"text": data.decode(), "filename": "mine.spec.json"}, "overrides": []})
    assert status == 200 and r["name"] == "5layer"
    assert r["corner_hz"] == json.loads((tmp_path / "b.json").read_text())["response"]["corner_hz"]
    # a bad imported file: the CLI's message naming the file
    (tmp_path / "bad.json").write_text(data.decode().replace('"rings": 5', '"rings": 0'))
    status, r = post(url, "/api/response", {"source": {"text": (tmp_path / "bad.json").read_text(), "filename": "bad.json"},
                                            "overrides": []})
    code, _, err = cli("response", "bad.json", cwd=tmp_path)
    assert status == 422 and code == 2 and r["error"] == err.splitlines()


@pytest.mark.slow  # (one of the longest tests of the default run; CI runs it)
def test_batch_zip_holds_the_clis_bytes_for_every_preset_and_design(tmp_path):
    import io
    import zipfile

    from pcprint.studio.server import Studio

    designs = tmp_path / "designs"
    st = Studio(designs_dir=designs)
    st.save({**state("3layer", "length_mm=21"), "name": "short"})
    name, data = st.batch({})
    assert name == "pcprint-designs.zip"
    zf = zipfile.ZipFile(io.BytesIO(data))
    code, out, _ = cli("presets", "list", "--json")
    listing = json.loads(out)
    passing = [p["name"] for p in listing if p["rules"] == "pass"]
    failing = [p["name"] for p in listing if p["rules"] != "pass"]
    want = [f"presets/{n}{ext}" for n in passing for ext in (".stl", ".json")] + ["designs/short.stl", "designs/short.json"]
    assert zf.namelist() == want + (["errors.txt"] if failing else [])
    for ref, arc, stem in (("5layer", "presets/5layer", "5layer"), (str(designs / "short.yaml"), "designs/short", "short")):
        code, _, err = cli("build", ref, "-o", f"{stem}.stl", "--report", f"{stem}.json", cwd=tmp_path)
        assert code == 0, err
        assert zf.read(arc + ".stl") == (tmp_path / f"{stem}.stl").read_bytes()
        assert zf.read(arc + ".json") == (tmp_path / f"{stem}.json").read_bytes()
    # a preset the CLI refuses: no files, its error line (the CLI's count of errors)
    for n in failing:
        code, _, err = cli("build", n, "-o", str(tmp_path / "y.stl"))
        assert code == 1
        count = err.splitlines()[-1].split("Error: ")[1].split(" ")[0]
        assert f"{n}: Error: {n}: {count} design-rule error(s); nothing written" in zf.read("errors.txt").decode()
    # the same designs give the same bytes (fixed entry times)
    assert st.batch({})[1] == data
    assert not (tmp_path / "y.stl").exists()


@pytest.mark.parametrize("overrides", [
    ["layers={count: 4, gap_mm: 2, wall_mm: {from: 1, to: 2}}", "layers.1.gap_mm=1.7"],  # graded, then one cell
    ["ties=none", "ties={per_ring: 8, rings: 6, diameter_mm: 0.8, stagger_deg: 0}", "ties.rings=5"],
])
def test_spec_files_carry_graded_layers_and_ties_changes(tmp_path, overrides):
    from pcprint import api
    from pcprint.studio.server import Studio

    st = Studio(designs_dir=tmp_path)
    body = state("5layer", *overrides)
    _, text = st.spec_text(body)
    (tmp_path / "s.yaml").write_text(text)
    _, js = st.spec_json(body)
    (tmp_path / "s.json").write_text(js)
    want = api.load("5layer", overrides)
    for f in ("s.yaml", "s.json"):
        got = api.load(str(tmp_path / f))
        assert (got.layers, got.ties, got.spec["layers"]) == (want.layers, want.ties, want.spec["layers"])


@pytest.mark.slow  # (one of the longest tests of the default run; CI runs it)
def test_design_targets_stopband_peak_and_margin_are_pcprint_designs(server, tmp_path):
    from pcprint import api

    url, _ = server
    opts = {"corner_hz": 600, "from_spec": "3layer", "samples": 100, "stopband": "60=15", "max_peak_db": 0.5,
            "margin_pct": 5}
    status, r = post(url, "/api/design", {"options": opts})
    assert status == 200, r
    args = ["design", "--corner-hz", "600", "--from", "3layer", "--samples", "100", "--stopband", "60=15",
            "--max-peak-db", "0.5", "--margin-pct", "5", "-o", "designed.yaml"]
    code, _, err = cli(*args, cwd=tmp_path)
    assert code == 0, err
    assert api.parse(r["text"], "designed.yaml") == api.load(str(tmp_path / "designed.yaml"))
    lines = err.splitlines()
    assert r["lines"] and all(line in lines for line in r["lines"]), (r["lines"], lines)
    assert r["lines"][0].startswith("curve: ") and "at 60 Hz (>= 15)" in r["lines"][0]
    assert r["result"]["margin_pct"] == 5
    # the option given as a list is the same search
    status, again = post(url, "/api/design", {"options": {**opts, "stopband": ["60=15"]}})
    assert again["text"] == r["text"]
    # bad options: the CLI's messages
    for bad, flag in (({"stopband": "60=x"}, ["--stopband", "60=x"]), ({"margin_pct": 60}, ["--margin-pct", "60"])):
        status, r = post(url, "/api/design", {"options": {**opts, **bad}})
        code, _, err = cli("design", "--corner-hz", "600", "--from", "3layer", "--samples", "100", *flag,
                           "-o", "x.yaml", cwd=tmp_path)
        assert status == 422 and code == 2
        assert r["error"] == err.splitlines()


# ---- the model's trust region and the corner's interval ---------------------------------------
@pytest.mark.parametrize("preset", ["5layer", "minimal"])
def test_trust_verdict_and_interval_are_the_clis(server, preset):
    url, _ = server
    code, out, err = cli("response", preset, "--json")
    assert code == 0
    rep = json.loads(out)[0]
    status, r = post(url, "/api/response", state(preset))
    assert status == 200
    assert r["trust"] == rep["trust"]
    lines = err.splitlines()
    assert r["trust_line"] in lines and r["trust_line"].startswith("model trust region: ")
    status, iv = post(url, "/api/interval", state(preset))
    assert status == 200
    assert iv["corner_interval"] == rep["response"]["corner_interval"]
    assert iv["line"] in lines and iv["line"].startswith("-3 dB point 95 % interval")


def test_interval_of_an_older_state_is_dropped(tmp_path):
    from pcprint.studio.server import Studio

    st = Studio(designs_dir=tmp_path)
    st.announce({"tab": "t", "seq": 4})
    assert st.interval({**state("3layer"), "tab": "t", "seq": 2}) == {"superseded": True}
    assert st.interval({**state("3layer"), "tab": "t", "seq": 4})["corner_interval"]["corner_hz_ci95"] is not None


def spy_on_stops(monkeypatch):
    """The Monte Carlo's asks of ``should_stop`` in this process (the server's thread too):
    ``(time, stopped)`` each."""
    import time

    from pcprint.calibrate import uncertainty

    asks = []
    real = uncertainty._ask

    def ask(should_stop):
        try:
            real(should_stop)
        except uncertainty.Stopped:
            asks.append((time.monotonic(), True))
            raise
        asks.append((time.monotonic(), False))

    monkeypatch.setattr(uncertainty, "_ask", ask)
    return asks


def long_interval(url, tab, seq, gap, out):
    """An interval of 50000 draws (tens of seconds to its end) in a thread, its answer in ``out``."""
    import threading

    body = {**state("5layer", f"layers.0.gap_mm={gap}"), "tab": f"{tab}:interval", "seq": seq,
            "options": {"samples": 50000}}
    thread = threading.Thread(target=lambda: out.append(post(url, "/api/interval", body)), daemon=True)
    thread.start()
    return thread


def wait_for(asks, n=1, limit_s=30.0):
    import time

    end = time.monotonic() + limit_s
    while len(asks) < n and time.monotonic() < end:
        time.sleep(0.01)
    assert len(asks) >= n, "the interval never started drawing"


@pytest.mark.parametrize("newer", ["response", "interval"])
def test_a_superseded_interval_stops_within_a_batch_and_the_newer_request_answers(server, monkeypatch, newer):
    """A field change (the response of a newer state of the page) or a newer interval of the
    same tab stops the running Monte Carlo within one batch of draws: it answers superseded,
    nothing of it runs on, and the newer request answers."""
    import time

    url, _ = server
    asks = spy_on_stops(monkeypatch)
    tab = f"stop-{newer}"
    out = []
    thread = long_interval(url, tab, 1, 1.5013 if newer == "response" else 1.5017, out)
    wait_for(asks, 2)
    t0 = time.monotonic()
    if newer == "response":
        status, r = post(url, "/api/response", {**state("5layer", "layers.0.gap_mm=1.51"), "tab": tab, "seq": 2})
        assert status == 200 and r["corner_hz"] > 0
    else:
        status, r = post(url, "/api/interval", {**state("5layer", "layers.0.gap_mm=1.51"), "tab": f"{tab}:interval",
                                                "seq": 2, "options": {"samples": 100}})
        assert status == 200 and r["corner_interval"]["samples"] == 100 and r["corner_interval"]["corner_hz_ci95"]
    thread.join(10)
    assert out == [(200, {"superseded": True})]
    stopped = [t for t, s in asks if s]
    assert len(stopped) == 1 and stopped[0] - t0 < 5.0
    n = len(asks)
    time.sleep(0.3)
    assert len(asks) == n  # nothing of it runs on
    # the older state's interval, asked again, is drawn in full (a stopped run is not remembered)
    status, r = post(url, "/api/interval", {**state("5layer", "layers.0.gap_mm=1.51"), "options": {"samples": 100}})
    assert status == 200 and r["corner_interval"]["used"] == 100


def test_an_interval_whose_client_has_gone_stops(server, monkeypatch):
    import time

    url, _ = server
    asks = spy_on_stops(monkeypatch)
    body = json.dumps({**state("5layer", "layers.0.gap_mm=1.5021"), "tab": "gone:interval", "seq": 1,
                       "options": {"samples": 50000}}).encode()
    host, port = url.split("//")[1].split(":")
    sock = socket.create_connection((host, int(port)), timeout=10)
    sock.sendall(b"POST /api/interval HTTP/1.1\r\nHost: " + f"{host}:{port}".encode() +
                 b"\r\nContent-Type: application/json\r\nContent-Length: " + str(len(body)).encode() +
                 b"\r\n\r\n" + body)
    wait_for(asks, 2)
    t0 = time.monotonic()
    sock.close()  # the page has gone (or aborted the request)
    end = t0 + 10
    while not any(s for _, s in asks) and time.monotonic() < end:
        time.sleep(0.01)
    stopped = [t for t, s in asks if s]
    assert len(stopped) == 1 and stopped[0] - t0 < 5.0
    n = len(asks)
    time.sleep(0.3)
    assert len(asks) == n
    # the server goes on
    status, r = post(url, "/api/response", state("5layer"))
    assert status == 200


@pytest.mark.parametrize("sig", ["SIGTERM", "SIGINT"])
def test_a_clean_stop_logs_nothing_alarming(tmp_path, sig):
    import os
    import signal
    import time

    import pcprint

    env = {**os.environ, "PYTHONPATH": str(Path(pcprint.__file__).resolve().parents[1])}
    proc = subprocess.Popen([sys.executable, "-m", "pcprint", "studio", "--port", "0", "--no-browser", "--designs",
                             str(tmp_path)], stderr=subprocess.PIPE, text=True, env=env)
    try:
        first = proc.stderr.readline()
        assert first.startswith("pcprint studio: http://127.0.0.1:")
        url = first.split()[2].rstrip("/")
        assert post(url, "/api/response", state("3layer"))[0] == 200  # it serves
        proc.send_signal(getattr(signal, sig))
        t0 = time.monotonic()
        rest = proc.stderr.read()
        proc.wait(20)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert time.monotonic() - t0 < 15
    assert proc.returncode == 0 and rest == "pcprint studio: stopped\n"


EXAMPLE = Path(__file__).parents[1] / "examples" / "shaker-3layer-synthetic.csv"


@pytest.mark.parametrize("options,flags", [
    ({"mains": "60"}, ["--mains", "60"]),
    ({"mains": "60", "mains_width_hz": 3, "normalise": "highest", "bootstrap": "points", "resamples": 200, "seed": 7,
      "max_rms_db": 0.2}, ["--mains", "60", "--mains-width-hz", "3", "--normalise", "highest", "--bootstrap", "points",
                           "--resamples", "200", "--seed", "7", "--max-rms-db", "0.2"]),
    ({}, []),
])
def test_compare_options_are_pcprint_compares(server, tmp_path, options, flags):
    url, _ = server
    body = {**state("3layer"), "csv": EXAMPLE.read_text(), "filename": EXAMPLE.name, "amp_gain": "1e9", "options": options}
    status, r = post(url, "/api/compare", body)
    assert status == 200, r
    (tmp_path / EXAMPLE.name).write_bytes(EXAMPLE.read_bytes())
    code, out, err = cli("compare", "3layer", EXAMPLE.name, "--amp-gain", "1e9", *flags, "--json", cwd=tmp_path)
    assert code in (0, 1), err
    assert r["lines"] == err.splitlines()
    rep = json.loads(out)
    assert r["rms_db"] == rep["rms_db"] and r["gate"] == rep["gate"]
    if options.get("mains"):  # masked: the CLI's 0.33 dB against the unmasked 1.01 dB
        assert round(r["rms_db"], 2) == (0.33 if len(options) == 1 else round(rep["rms_db"], 2))
        assert not any(line.startswith("warning: the deviations spike") for line in r["lines"])


@pytest.mark.parametrize("options,line", [
    ({"mains": "55"}, "Error: --mains: '55' is not one of 50, 60 (one of 50, 60)"),
    ({"resamples": 5}, "Error: --resamples: 5 is not in the range 10<=x<=100000 (an integer from 10 to 100000)"),
    ({"bootstrap": "all"}, "Error: --bootstrap: 'all' is not one of auto, specimens, points (one of auto, specimens, "
                           "points)"),
    ({"mains_width_hz": "inf"}, "Error: --mains-width-hz: 'inf' is not a finite number (a finite number)"),
    ({"wobble": 1}, "Error: compare: unknown option 'wobble' (mains, mains_width_hz, normalise, seed, resamples, "
                    "bootstrap, max_rms_db)"),
])
def test_compare_options_refused_before_work(server, options, line):
    url, _ = server
    body = {**state("3layer"), "csv": EXAMPLE.read_text(), "filename": EXAMPLE.name, "amp_gain": "1e9", "options": options}
    status, r = post(url, "/api/compare", body)
    assert status == 422 and r["error"] == [line]


def _triangle_area_mm2(region) -> float:
    import numpy as np

    xz = np.array(region["xz"]).reshape(-1, 2)
    a, b, c = (xz[np.array(region["triangles"]).reshape(-1, 3)[:, i]] for i in range(3))
    cross = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    assert (cross > -1e-9).all()  # counter-clockwise: the face of every triangle has one side
    return float(0.5 * cross.sum())


@pytest.mark.parametrize("y_mm", [0.0, 5.5, 11.0, -17.5])
def test_the_cut_face_is_the_parts_section_in_closed_form(server, y_mm):
    """The 3D view's cut face (GET /api/cap) at y = Y: the fluid's area is each annulus'
    chord band, 2 * span * (sqrt(b^2 - y^2) - sqrt(a^2 - y^2)) on each side (one band
    2 * span * sqrt(b^2 - y^2) where the plane passes inside the gap's inner radius), the
    resin's the rest of the part's band minus the bore's; the triangles cover the areas."""
    import math

    from pcprint import api
    from pcprint.io.section import FLUID_COLOR, RESIN_COLOR

    url, _ = server
    status, built = post(url, "/api/build", state("5layer", "ties=none"))
    assert status == 200, built
    status, payload, _ = request(url, "GET", f"/api/cap/{built['key']}?y_mm={y_mm}")
    assert status == 200, payload
    face = json.loads(payload)
    d = api.load("5layer", ["ties=none"])

    def band(r):  # the plane's chord through a circle of radius r: its full width
        return 2 * math.sqrt(r * r - y_mm * y_mm) if r > abs(y_mm) else 0.0

    fluid = sum(band(la.gap_outer_radius_mm) - band(la.gap_inner_radius_mm) for la in d.layers) * d.cavity_span_mm
    resin = (band(d.outer_radius_mm) - band(d.bore_radius_mm)) * d.length_mm - fluid
    # (the tessellation's polygons sit inside the circles: well under 1 % here)
    assert face["fluid_area_mm2"] == pytest.approx(fluid, rel=0.01)
    assert face["resin_area_mm2"] == pytest.approx(resin, rel=0.01)
    assert _triangle_area_mm2(face["fluid"]) == pytest.approx(face["fluid_area_mm2"], rel=1e-6)
    assert _triangle_area_mm2(face["resin"]) == pytest.approx(face["resin_area_mm2"], rel=1e-6)
    assert face["y_mm"] == y_mm and face["colours"] == {"resin": RESIN_COLOR, "fluid": FLUID_COLOR}


def test_the_cut_face_refuses_a_bad_plane_and_a_gone_build(server):
    url, _ = server
    status, built = post(url, "/api/build", state("5layer"))
    assert status == 200, built
    for bad in ("inf", "nan", "x", "1e999"):
        status, payload, _ = request(url, "GET", f"/api/cap/{built['key']}?y_mm={bad}")
        assert status == 422 and json.loads(payload)["error"] == [f"Error: y_mm: {bad!r} is not a finite number "
                                                                  "(the section plane's distance from the axis in mm)"], payload
    status, payload, _ = request(url, "GET", f"/api/cap/{'0' * 24}?y_mm=0")
    assert status == 404 and json.loads(payload)["error"] == ["that build is no longer kept; rebuild"]
    # beyond the part: an empty face, not an error
    status, payload, _ = request(url, "GET", f"/api/cap/{built['key']}?y_mm=100")
    face = json.loads(payload)
    assert status == 200 and face["resin"]["triangles"] == [] and face["resin_area_mm2"] == 0.0


def test_a_rebuild_does_not_wait_for_the_interval_and_it_is_drawn_once(tmp_path, monkeypatch):
    """The view's rebuild draws no Monte Carlo interval; the page's interval and the JSON
    report (which carries it) share one run of it, and the report is the CLI's bytes."""
    from pcprint.calibrate import uncertainty
    from pcprint.studio.server import Studio

    runs = []
    real = uncertainty._corner_interval
    monkeypatch.setattr(uncertainty, "_INTERVALS", {})
    monkeypatch.setattr(uncertainty, "_corner_interval", lambda *a, **kw: runs.append(1) or real(*a, **kw))
    studio = Studio(designs_dir=tmp_path)
    body = state("3layer", GAP)
    built = studio.build(body)
    assert built["passed"] and runs == []
    studio.interval(body)
    assert len(runs) == 1
    name, data = studio.download(body, "json")
    assert len(runs) == 1 and name == "3layer.json"
    code, _, err = cli("build", "3layer", "--set", GAP, "-o", "3layer.stl", "--report", "3layer.json", cwd=tmp_path)
    assert code == 0, err
    assert data == (tmp_path / "3layer.json").read_bytes()
    assert json.loads(data)["response"]["corner_interval"]["corner_hz_ci95"] is not None


# ---- the page's first requests answered before they come -----------------------------------
def test_the_server_warms_up_in_a_thread_of_its_own_after_the_socket_listens(tmp_path, monkeypatch):
    """``pcprint studio`` warms up (:func:`pcprint.studio.server.warm_up`) in a daemon
    thread: the server is made, and can serve, while it runs, with the state the page
    opens with."""
    import threading

    from pcprint.studio import run, server as studio_server

    started, release = threading.Event(), threading.Event()
    seen = []

    def slow_warm_up(studio, state):
        seen.append((studio, state, threading.current_thread()))
        started.set()
        release.wait(30)

    monkeypatch.setattr(studio_server, "warm_up", slow_warm_up)
    sock = run.bind("127.0.0.1", 0)
    try:
        assert sock.getsockname()[1] > 0
        made = run.make_server(sock=sock, host="127.0.0.1", designs_dir=str(tmp_path), warm=True)
        assert started.wait(30)
        studio, state, thread = seen[0]
        # made while the warm-up still runs: the start waits for none of it
        assert thread.is_alive() and thread.daemon and thread is not threading.current_thread()
        assert state == {"preset": "5layer"} and isinstance(studio, studio_server.Studio)
        assert made.config.app is not None
        release.set()
        thread.join(10)
        assert not thread.is_alive()
        # without warm (the tests' servers): no thread
        run.make_server(sock=sock, host="127.0.0.1", designs_dir=str(tmp_path))
        assert len(seen) == 1
    finally:
        release.set()
        sock.close()


def test_warming_up_parses_the_first_state_and_lists_the_presets(tmp_path, monkeypatch):
    from pcprint import library
    from pcprint.spec import yamltree
    from pcprint.studio import server as studio_server
    from pcprint.studio.server import Studio, warm_up

    st = Studio(designs_dir=tmp_path)
    steps = []
    monkeypatch.setattr(studio_server, "finish_loading", lambda: steps.append("imports"))
    # (the list itself, every preset's response and rules, is the library's: tests/test_gallery.py)
    monkeypatch.setattr(library, "list_presets", lambda dirs, broken: steps.append("presets") or [{"name": "x"}])
    monkeypatch.setattr(yamltree, "_TREES", {})
    real = yamltree._parse_tree
    monkeypatch.setattr(yamltree, "_parse_tree", lambda text, name: steps.append(name) or real(text, name))
    warm_up(st, {"preset": "3layer"})
    assert steps[0] == "imports" and steps[-1] == "presets" and len(steps) >= 3
    assert st.presets() == [{"name": "x"}] and steps.count("presets") == 1  # remembered
    n = len(steps)
    # the page's first response then composes no YAML: its tree was kept
    r = st.response({**state("3layer"), "tab": "warm", "seq": 1})
    assert r["name"] == "3layer" and len(steps) == n
    # a first state that does not load is left for the page's own request to report
    warm_up(Studio(designs_dir=tmp_path), {"preset": "no-such-preset"})
    with pytest.raises(Exception, match="no preset 'no-such-preset'"):
        Studio(designs_dir=tmp_path).response(state("no-such-preset"))


def test_the_preset_list_is_made_once_when_asked_for_twice_at_once(tmp_path, monkeypatch):
    """The warm-up's preset list and the page's ask for it, at the same time: one list made,
    both answered with it."""
    import threading
    import time

    from pcprint import library
    from pcprint.studio.server import Studio

    made = []

    def slow_list(dirs, broken):
        made.append(1)
        time.sleep(0.3)
        return [{"name": f"made {len(made)}"}]

    monkeypatch.setattr(library, "list_presets", slow_list)
    st = Studio(designs_dir=tmp_path)
    got = []
    threads = [threading.Thread(target=lambda: got.append(st.presets())) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(10)
    assert made == [1] and got == [[{"name": "made 1"}]] * 2
