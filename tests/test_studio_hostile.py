"""pcprint studio's server against hostile requests: each one a 4xx with one clear line,
answered within seconds, its work bounded before it starts (or stopped once its client has
gone), the server going on and nothing logged as a traceback. (The Host/Origin/body-size and
traversal defences: tests/test_studio_server.py.)"""

from __future__ import annotations

import json
import logging
import socket
import threading
import time
from concurrent.futures import ThreadPoolExecutor

import pytest

pytest.importorskip("starlette")
pytest.importorskip("uvicorn")

from studio_server import running  # noqa: E402
from test_studio_server import cli, post, request, state  # noqa: E402


class Logged(logging.Handler):
    """Every record the server's loggers emit (uvicorn's do not reach the root logger)."""

    def __init__(self):
        super().__init__(logging.DEBUG)
        self.records: list[logging.LogRecord] = []

    def emit(self, record):
        self.records.append(record)

    def tracebacks(self) -> list[str]:
        return [r.getMessage() for r in self.records if r.exc_info or "Traceback" in r.getMessage()]


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    designs = tmp_path_factory.mktemp("designs")
    logged = Logged()
    loggers = [logging.getLogger(n) for n in ("uvicorn", "uvicorn.error", "uvicorn.asgi", "starlette")]
    for lg in loggers:
        lg.addHandler(logged)
    try:
        with running(designs) as url:
            yield url, designs, logged
    finally:
        for lg in loggers:
            lg.removeHandler(logged)


@pytest.fixture
def quick(server):
    """The server; after the test: no traceback logged, and it still answers."""
    url, designs, logged = server
    before = len(logged.records)
    yield url, designs
    assert [m for m in logged.tracebacks() if m not in [r.getMessage() for r in logged.records[:before]]] == []
    assert post(url, "/api/response", state("3layer"))[0] == 200


def timed(fn, *args, **kw):
    t0 = time.monotonic()
    out = fn(*args, **kw)
    return out, time.monotonic() - t0


def raw_post(url, path, raw: bytes):
    return request(url, "POST", path, raw=raw)


def one_error_line(r) -> str:
    assert isinstance(r, dict) and len(r["error"]) == 1, r
    assert "Traceback" not in r["error"][0] and "internal error" not in r["error"][0]
    return r["error"][0]


# ---- /api/design: the CLI's bounds, before any work -------------------------------------------
@pytest.mark.parametrize("option,value,want", [
    ("samples", 3_000_000, "Error: --samples: 3000000 is not a whole number in range (a whole number from 10 to 100000)"),
    ("samples", 5, "Error: --samples: 5 is not a whole number in range (a whole number from 10 to 100000)"),
    ("seed", -1, "Error: --seed: -1 is not a whole number in range (a whole number from 0 to 4294967295)"),
    ("seed", 2**32, "Error: --seed: 4294967296 is not a whole number in range (a whole number from 0 to 4294967295)"),
    ("seed", 1.5, "Error: --seed: 1.5 is not a whole number in range (a whole number from 0 to 4294967295)"),
    ("seed", True, "Error: --seed: True is not a whole number in range (a whole number from 0 to 4294967295)"),
    ("corner_hz", "inf", "Error: --corner-hz: 'inf' is not a number (a finite number)"),
    ("margin_pct", "nan", "Error: --margin-pct: 'nan' is not a number (a finite number)"),
    ("match", "/etc/passwd", "Error: --match: --match names a file on this machine (the command line for it: pcprint "
                             "design --match)"),
])
def test_design_options_bounded_as_the_cli_before_work(quick, option, value, want):
    url, _ = quick
    (status, r), took = timed(post, url, "/api/design", {"options": {"corner_hz": 600, "from_spec": "3layer",
                                                                      option: value}})
    assert status == 422 and r["exit_code"] == 2
    assert one_error_line(r) == want
    assert took < 2


def test_design_samples_cap_is_the_clis(tmp_path):
    code, _, err = cli("design", "--corner-hz", "600", "--samples", "3000000", "-o", "x.yaml", cwd=tmp_path)
    assert code == 2 and "3000000 is not in the range 10<=x<=100000" in err  # the same bound as the page's


def test_infinite_seed_as_a_json_number(quick):
    url, _ = quick
    status, payload, _ = raw_post(url, "/api/design", b'{"options": {"corner_hz": 600, "seed": 1e999}}')
    assert status == 422 and one_error_line(json.loads(payload)) == (
        "Error: --seed: inf is not a whole number in range (a whole number from 0 to 4294967295)")
    status, payload, _ = raw_post(url, "/api/design", b'{"options": {"corner_hz": 600, "seed": Infinity}}')
    assert status == 400 and one_error_line(json.loads(payload)) == (
        "the request holds Infinity, which is not JSON (a number must be finite)")


# ---- bodies that are not what they declare ----------------------------------------------------
def test_deep_json_refused(quick):
    url, _ = quick
    raw = b'{"source": ' + b"[" * 200_000 + b"]" * 200_000 + b"}"
    (status, payload, _), took = timed(raw_post, url, "/api/response", raw)
    assert status == 400 and one_error_line(json.loads(payload)) == "the request's JSON is nested too deeply"
    assert took < 5


def test_five_thousand_digit_integer_refused(quick):
    url, _ = quick
    raw = b'{"options": {"corner_hz": 600, "seed": ' + b"7" * 5000 + b"}}"
    (status, payload, _), took = timed(raw_post, url, "/api/design", raw)
    assert status == 400
    assert one_error_line(json.loads(payload)) == "the request holds an integer of 5000 digits (at most 40)"
    assert took < 2


def test_body_declared_but_never_sent_is_answered_408(quick, monkeypatch):
    from pcprint.studio import server as studio_server

    monkeypatch.setattr(studio_server, "BODY_TIMEOUT_S", 1.0)
    url, _ = quick
    host, port = url.split("//")[1].split(":")
    with socket.create_connection((host, int(port)), timeout=10) as s:
        s.sendall(f"POST /api/response HTTP/1.1\r\nHost: {host}:{port}\r\nContent-Type: application/json\r\n"
                  "Content-Length: 100\r\n\r\n{\"sou".encode())
        t0 = time.monotonic()
        answer = b""
        while b"\r\n\r\n" not in answer or not answer.rstrip().endswith(b"}"):
            chunk = s.recv(65536)
            if not chunk:
                break
            answer += chunk
        took = time.monotonic() - t0
    assert answer.startswith(b"HTTP/1.1 408 ")
    assert json.loads(answer.split(b"\r\n\r\n", 1)[1])["error"] == ["the request's body did not arrive within 1 s"]
    assert 0.9 < took < 4


# ---- file names the page sends ---------------------------------------------------------------
@pytest.mark.parametrize("name,shown", [
    ("..", "'..'"), ("a/..", "'..'"), ("bad\x00name.csv", "'bad\\x00name.csv'"),
    ("x" * 300 + ".csv", "'" + "x" * 40 + "'..."), ("\ud800.csv", "'\\ud800.csv'"),
])
def test_compare_file_name_refused(quick, name, shown):
    url, _ = quick
    csv = "freq_hz,transmittance_db\n10,-20\n100,-10\n1000,-3\n"
    raw = json.dumps({**state("3layer"), "csv": csv, "filename": name}).encode()  # (ASCII: \ud800 escaped)
    (status, payload, _), took = timed(raw_post, url, "/api/compare", raw)
    r = json.loads(payload)
    assert status == 422 and r["exit_code"] == 2
    assert one_error_line(r) == (f"Error: filename: {shown} is not a file name (expected a file's base name: at most "
                                 "255 bytes, no control character)")
    assert took < 5


def test_imported_spec_file_name_refused_the_same(quick):
    url, _ = quick
    status, r = post(url, "/api/response", {"source": {"text": "pcprint: 1\n", "filename": "a\x00.yaml"}, "overrides": []})
    assert status == 422 and one_error_line(r).startswith("Error: filename: 'a\\x00.yaml' is not a file name")


def test_lone_surrogate_in_a_change_is_answered(quick):
    url, _ = quick
    raw = json.dumps(state("3layer", "layers.0.gap_mm=\ud800")).encode()
    status, payload, _ = raw_post(url, "/api/response", raw)
    assert status == 422 and "layers.0.gap_mm" in one_error_line(json.loads(payload))


# ---- the designs folder ------------------------------------------------------------------------
def test_symlink_loop_in_the_designs_folder(quick):
    url, designs = quick
    (designs / "loop.yaml").symlink_to(designs / "loop.yaml")
    try:
        status, r = post(url, "/api/response", {"source": {"design": "loop"}, "overrides": []})
        assert status == 422 and one_error_line(r) == "Error: design: 'loop' is a symlink loop (a saved design's file)"
        status, r = post(url, "/api/save", {**state("3layer"), "name": "loop"})
        assert status == 422 and one_error_line(r).startswith("Error: design: 'loop' is a symlink loop")
        status, listing, _ = request(url, "GET", "/api/designs")
        assert status == 200 and {"name": "loop"} not in json.loads(listing)
    finally:
        (designs / "loop.yaml").unlink()


def test_concurrent_first_saves_of_one_name_one_wins(quick):
    url, designs = quick
    bodies = [{**state("3layer", f"length_mm={20 + i}"), "name": "raced"} for i in range(10)]
    barrier = threading.Barrier(10)

    def save(body):
        barrier.wait()
        return post(url, "/api/save", body)

    with ThreadPoolExecutor(10) as pool:
        answers = list(pool.map(save, bodies))
    statuses = sorted(s for s, _ in answers)
    assert statuses == [200] + [409] * 9, statuses
    winner = next(b for (s, _), b in zip(answers, bodies) if s == 200)
    from pcprint import api

    assert api.load(str(designs / "raced.yaml")) == api.load("3layer", [*winner["overrides"], "name=raced"])
    assert sorted(p.name for p in designs.iterdir() if p.name.startswith(".")) == []  # no temporary file left


def test_unknown_printer_is_refused_not_saved(quick):
    url, designs = quick
    status, r = post(url, "/api/save", {**state("5layer", "printer=/etc/passwd"), "name": "pw"})
    code, _, err = cli("response", "5layer", "--set", "printer=/etc/passwd")
    assert status == 422 and code == 2
    assert r["error"] == err.splitlines() == [
        "Error: --set printer=/etc/passwd: printer: unknown printer '/etc/passwd' (one of: form2, form3, form4)"]
    assert not (designs / "pw.yaml").exists()
    assert post(url, "/api/response", state("5layer", "printer=/etc/passwd"))[0] == 422


def test_layer_count_change_saves_and_downloads_as_the_cli_reads_it(quick, tmp_path):
    from pcprint import api

    url, designs = quick
    status, r = post(url, "/api/save", {**state("5layer", "layers.count=3"), "name": "three"})
    assert status == 200, r
    want = api.load("5layer", ["layers.count=3", "name=three"])
    assert api.load(str(designs / "three.yaml")) == want and len(want.layers) == 3
    code, _, err = cli("check", str(designs / "three.yaml"), "--no-mesh")
    assert code in (0, 1), err  # it loads in the CLI (exit 1 is rule errors, not bad input)
    status, data, _ = request(url, "POST", "/api/download/yaml", state("5layer", "layers.count=3"))
    assert status == 200
    (tmp_path / "d.yaml").write_bytes(data)
    assert api.load(str(tmp_path / "d.yaml")) == api.load("5layer", ["layers.count=3"])


# ---- work for a client that has gone ------------------------------------------------------------
def _send_and_leave(url, path, body, left: threading.Event | None = None):
    host, port = url.split("//")[1].split(":")
    data = json.dumps(body).encode()
    with socket.create_connection((host, int(port))) as s:
        s.sendall(f"POST {path} HTTP/1.1\r\nHost: {host}:{port}\r\nContent-Type: application/json\r\n"
                  f"Content-Length: {len(data)}\r\n\r\n".encode() + data)
        time.sleep(0.2)  # the work has started
    if left is not None:
        left.set()


def _probe(monkeypatch, module, name, hold: threading.Event | None = None):
    """Wrap ``module.name`` (the real function): record the stages it passed and how it ended.
    With ``hold``, its first stage waits until ``hold`` is set and half a second more (the
    server's time to see the client gone), so that a quick piece of work, on a quick machine,
    is still running when the client has left."""
    real = getattr(module, name)
    seen = {"stages": [], "ended": None, "done": threading.Event()}

    def wrapped(*a, on_stage=None, **kw):
        def stage(n):
            if hold is not None and not seen["stages"]:
                hold.wait(30)
                time.sleep(0.5)
            seen["stages"].append(n)
            if on_stage is not None:
                on_stage(n)
        try:
            out = real(*a, on_stage=stage, **kw)
            seen["ended"] = "returned"
            return out
        except BaseException as exc:
            seen["ended"] = type(exc).__name__
            raise
        finally:
            seen["done"].set()

    monkeypatch.setattr(module, name, wrapped)
    return seen


def test_design_search_stops_when_the_client_leaves(quick, monkeypatch):
    from pcprint import api

    url, _ = quick
    seen = _probe(monkeypatch, api, "design")
    _send_and_leave(url, "/api/design", {"options": {"corner_hz": 600, "from_spec": "3layer", "samples": 3000}})
    assert seen["done"].wait(60)
    # (stopped at a stage, or mid-search before a batch of the model: the server answers Gone)
    assert seen["ended"] in ("Gone", "SearchStopped") and "make" not in seen["stages"], seen


def _inverse_frames() -> list[str]:
    """The threads running the design search's code now (a frame in pcprint.inverse)."""
    import sys

    busy = []
    for ident, frame in sys._current_frames().items():
        f = frame
        while f is not None:
            if "pcprint/inverse/" in f.f_code.co_filename.replace("\\", "/"):
                busy.append(f"{ident}: {f.f_code.co_name}")
                break
            f = f.f_back
    return busy


@pytest.mark.slow
def test_design_search_stops_mid_stage_when_the_client_leaves(quick, monkeypatch):
    """A client that leaves during the global stage stops it there (not at the next
    stage): within seconds, and no thread is left running the search."""
    from pcprint import api
    from pcprint.inverse import evaluate

    url, _ = quick
    seen = _probe(monkeypatch, api, "design")
    batches = {"n": 0}
    real_call = evaluate.Evaluator.__call__

    def counted(self, rows):
        batches["n"] += 1
        return real_call(self, rows)

    monkeypatch.setattr(evaluate.Evaluator, "__call__", counted)
    host, port = url.split("//")[1].split(":")
    data = json.dumps({"options": {"corner_hz": 600, "from_spec": "3layer"}}).encode()
    with socket.create_connection((host, int(port))) as s:
        s.sendall(f"POST /api/design HTTP/1.1\r\nHost: {host}:{port}\r\nContent-Type: application/json\r\n"
                  f"Content-Length: {len(data)}\r\n\r\n".encode() + data)
        deadline = time.monotonic() + 60
        while batches["n"] < 2 and time.monotonic() < deadline:  # into the global stage
            time.sleep(0.05)
        assert batches["n"] >= 2 and not seen["done"].is_set()
    left = time.monotonic()
    assert seen["done"].wait(30)
    took = time.monotonic() - left
    assert seen["ended"] == "SearchStopped" and seen["stages"] == ["search"], seen  # (the server answers Gone)
    assert took < 5, took
    n = batches["n"]
    time.sleep(1.0)
    assert batches["n"] == n and _inverse_frames() == []  # nothing left running


def test_build_stops_when_the_client_leaves(quick, monkeypatch):
    from pcprint import api

    url, _ = quick
    left = threading.Event()
    seen = _probe(monkeypatch, api, "make", hold=left)  # its first stage waits for the client to leave
    _send_and_leave(url, "/api/build", state("4layer", "layers.0.gap_mm=1.65"), left)
    assert seen["done"].wait(60)
    # stopped at the next stage after the client left, not built to the end
    assert seen["ended"] == "Gone" and "outputs" not in seen["stages"], seen
    status, r = post(url, "/api/build", state("4layer", "layers.0.gap_mm=1.65"))  # a later client gets it built
    assert status == 200 and r["passed"]


# ---- the command's --host -------------------------------------------------------------------------
@pytest.mark.parametrize("host", ["", "0", "127.1", "not a host", "a..b"])
def test_host_that_is_not_an_address_refused(host, tmp_path):
    code, out, err = cli("studio", "--host", host, "--no-browser", "--designs", str(tmp_path))
    assert code == 2 and out == b""
    assert err == (f"Error: pcprint studio: Invalid value for '--host': {host!r} is not an address (an IP address such "
                   "as 127.0.0.1 or ::1, or a host name such as localhost) (see 'pcprint studio --help')\n")


@pytest.mark.parametrize("host,warns", [("127.0.0.2", False), ("localhost", False), ("127.0.0.1", False),
                                        ("0.0.0.0", True)])
def test_warning_only_for_an_address_other_machines_reach(host, warns, tmp_path):
    # a port that is taken: the command warns (or not), then fails to listen, exit 2
    family = socket.AF_INET
    taken = socket.socket(family)
    taken.bind(("127.0.0.2" if host == "127.0.0.2" else "0.0.0.0", 0))
    taken.listen(1)
    try:
        code, _, err = cli("studio", "--host", host, "--port", str(taken.getsockname()[1]), "--no-browser",
                           "--designs", str(tmp_path))
    finally:
        taken.close()
    assert code == 2 and ("other machines on the network can reach the page" in err) == warns, err
    assert err.splitlines()[-1].startswith("Error: --port: cannot listen on ")


def test_is_loopback():
    from pcprint.cli.studio import is_loopback

    assert [is_loopback(h) for h in ("127.0.0.1", "127.8.9.1", "::1", "localhost", "LOCALHOST")] == [True] * 5
    assert [is_loopback(h) for h in ("0.0.0.0", "::", "192.168.1.2", "example.org")] == [False] * 4

