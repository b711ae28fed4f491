"""The results side of the command line on the studio's server: ``pcprint response``'s
--as-printed, --model whole, --temperature, --samples and --seed, and ``pcprint slice``,
answered with the commands' own numbers and lines, their options read by the commands'
own click options (bounds, choices, words) before any work. (The page: 
tests/test_studio_results_browser.py.)"""

from __future__ import annotations

import json
import time

import click
import click.testing
import pytest

pytest.importorskip("starlette")
pytest.importorskip("uvicorn")

from studio_server import running  # noqa: E402
from test_studio_server import cli, post, request, state  # noqa: E402


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    with running(tmp_path_factory.mktemp("designs")) as url:
        yield url


def get(url, path):
    status, payload, _ = request(url, "GET", path)
    return status, json.loads(payload)


def one_line(r) -> str:
    assert isinstance(r, dict) and len(r["error"]) == 1, r
    assert "Traceback" not in r["error"][0] and "internal error" not in r["error"][0]
    return r["error"][0]


# ---- one source of truth: the table the command's click options are made from ----------------------
def command(name: str) -> click.Command:
    """The command as ``pcprint NAME`` runs it (with the options every command gets)."""
    from pcprint.cli import main

    return main.get_command(click.Context(main), name)


def unplaced() -> list[str]:
    """The flags of ``pcprint response`` and ``pcprint slice`` the page neither offers nor
    names with a reason."""
    from pcprint.io import response_options
    from pcprint.studio import results

    placed = set(response_options.OPTION) | set(results.RESPONSE_OFF_PAGE)
    return ([max(p.opts, key=len) for p in command("response").params if p.name not in placed]
            + [max(p.opts, key=len) for p in command("slice").params if p.name not in results.SLICE_OFF_PAGE])


def test_every_option_of_response_and_slice_is_placed(monkeypatch):
    from pcprint.io import response_options
    from pcprint.studio import results

    assert unplaced() == []
    assert not set(response_options.OPTION) & set(results.RESPONSE_OFF_PAGE)
    # every name placed is an option of its command (a renamed option is no silent leftover)
    names = {p.name for p in command("response").params}
    assert set(response_options.OPTION) | set(results.RESPONSE_OFF_PAGE) == names
    assert set(results.SLICE_OFF_PAGE) == {p.name for p in command("slice").params}
    # a new option of the command is caught until it is placed
    new = click.Option(["--wobble-hz"], type=click.FloatRange(0, 10), default=3.0, help="A new option.")
    monkeypatch.setattr(command("response"), "params", [*command("response").params, new])
    assert unplaced() == ["--wobble-hz"]


def test_every_row_of_the_table_is_the_commands_option():
    # the command's option and the page's control of each row: the same flag, name, kind,
    # bounds, choices, default and help (a row without its option fails here)
    from pcprint.cli import response
    from pcprint.io import response_options
    from pcprint.studio import results

    params = {p.name: p for p in response.command.params}
    ctx = click.Context(response.command)
    for opt in response_options.OPTIONS:
        p = params[opt.name]
        assert max(p.opts, key=len) == opt.flag and p.help == opt.help
        if opt.kind == "flag":
            assert p.is_flag and p.get_default(ctx) is False is opt.default
            continue
        assert p.get_default(ctx) == opt.default and type(p.type) is type(results._click_type(opt))
        if opt.kind in ("int", "float"):
            assert (p.type.min, p.type.max) == (opt.lo, opt.hi) == (results._click_type(opt).min,
                                                                     results._click_type(opt).max)
        else:
            assert tuple(p.type.choices) == opt.choices


def test_a_new_row_of_the_table_is_offered(monkeypatch):
    from pcprint.cli.common import table_option
    from pcprint.io import response_options
    from pcprint.studio import results

    new = response_options.Option("wobble_hz", "--wobble-hz", "float", "A new option.", default=3.0, lo=0.0, hi=10.0,
                                  page="a new control")
    monkeypatch.setattr(response_options, "OPTIONS", (*response_options.OPTIONS, new))
    monkeypatch.setitem(response_options.OPTION, "wobble_hz", new)
    (ctl,) = [o for o in results.options()["options"] if o["name"] == "wobble_hz"]
    assert ctl == {"name": "wobble_hz", "flag": "--wobble-hz", "kind": "float", "help": "A new option.", "default": 3.0,
                   "metavar": None, "page": "a new control", "min": 0.0, "max": 10.0}
    assert results.read("7.5", "wobble_hz") == 7.5
    with pytest.raises(Exception, match=r"11.0 is not in the range 0.0<=x<=10.0"):
        results.read(11.0, "wobble_hz")

    @click.command()
    @table_option(new)
    def cmd(wobble_hz):
        click.echo(repr(wobble_hz))

    out = click.testing.CliRunner().invoke(cmd, ["--wobble-hz", "11"])
    assert out.exit_code == 2 and "11.0 is not in the range 0.0<=x<=10.0" in out.output


def test_response_options_are_the_click_options(server):
    from pcprint.cli import response
    from pcprint.io import response_options

    status, r = get(server, "/api/response-options")
    assert status == 200
    params = {p.name: p for p in response.command.params}
    assert [o["name"] for o in r["options"]] == [o.name for o in response_options.OPTIONS] == [
        "temperature_c", "samples", "seed", "as_printed", "model", "load", "refine", "no_model_form"]
    for o in r["options"]:
        p = params[o["name"]]
        assert o["flag"] == max(p.opts, key=len) and o["help"] == p.help
        if isinstance(p.type, (click.IntRange, click.FloatRange)):
            assert (o["min"], o["max"]) == (p.type.min, p.type.max)
        if isinstance(p.type, click.Choice):
            assert o["choices"] == list(p.type.choices)
    by = {o["name"]: o for o in r["options"]}
    assert (by["samples"]["min"], by["samples"]["max"], by["seed"]["max"]) == (10, 100_000, 2**32 - 1)
    assert (by["temperature_c"]["min"], by["temperature_c"]["max"]) == (0.0, 100.0)
    assert by["model"]["choices"] == ["lumped", "whole"] and by["as_printed"]["default"] is False
    assert r["whole"] == {"available": True, "message": None}  # (the test environment has the fe extra)


def test_without_the_fe_extra_the_page_is_told(server, monkeypatch):
    import pcprint.errors

    real = pcprint.errors.importlib.import_module

    def no_skfem(name, *a):
        if name == "skfem":
            raise ImportError("No module named 'skfem'")
        return real(name, *a)

    monkeypatch.setattr(pcprint.errors.importlib, "import_module", no_skfem)
    status, r = get(server, "/api/response-options")
    assert r["whole"] == {"available": False, "message": 'Error: --model whole: scikit-fem is not installed, needed for '
                                                          'the whole-part continuum solve (pip install "pcprint[fe]")'}
    (status, r), took = timed(post, server, "/api/whole", {**state("1layer"), "options": {"model": "whole"}})
    assert status == 422 and r["exit_code"] == 2 and took < 2
    assert one_line(r) == r"Error: --model whole: scikit-fem is not installed, needed for the whole-part continuum " \
                          'solve (pip install "pcprint[fe]")'


def timed(fn, *args, **kw):
    t0 = time.monotonic()
    out = fn(*args, **kw)
    return out, time.monotonic() - t0


# ---- values read as the command reads them, before any work -------------------------------------
@pytest.mark.parametrize("path,options,want", [
    ("/api/printed", {"samples": 5}, "Error: --samples: 5 is not in the range 10<=x<=100000 (an integer from 10 to 100000)"),
    ("/api/printed", {"samples": 3_000_000},
     "Error: --samples: 3000000 is not in the range 10<=x<=100000 (an integer from 10 to 100000)"),
    ("/api/printed", {"seed": -1}, "Error: --seed: -1 is not in the range 0<=x<=4294967295 (an integer from 0 to "
                                   "4294967295)"),
    ("/api/printed", {"seed": 1.5}, "Error: --seed: '1.5' is not an integer from 0 to 4294967295 (an integer from 0 to "
                                    "4294967295)"),
    ("/api/printed", {"seed": True}, "Error: --seed: 'True' is not an integer from 0 to 4294967295 (an integer from 0 "
                                     "to 4294967295)"),
    ("/api/printed", {"refine": 1}, "Error: options: unknown option 'refine' (samples, seed)"),
    ("/api/interval", {"seed": 2**32}, "Error: --seed: 4294967296 is not in the range 0<=x<=4294967295 (an integer "
                                       "from 0 to 4294967295)"),
    ("/api/interval", {"samples": "many"}, "Error: --samples: 'many' is not a valid integer range (an integer from "
                                           "10 to 100000)"),
    ("/api/whole", {"model": "whole", "refine": 9}, "Error: --refine: 9 is not in the range 0<=x<=6 (an integer from 0 "
                                                    "to 6)"),
    ("/api/whole", {"model": "whole", "load": "pinch"},
     "Error: --load: 'pinch' is not one of 'oval', 'point' (one of oval, point)"),
    ("/api/whole", {"model": "lumped"}, "Error: --model: 'lumped' (whole (the lumped model is the page's curve))"),
    ("/api/whole", {"model": "whole", "samples": 100}, "Error: options: unknown option 'samples' (model, load, refine)"),
])
def test_options_are_bounded_as_the_cli_before_work(server, path, options, want):
    (status, r), took = timed(post, server, path, {**state("5layer"), "options": options})
    assert status == 422 and r["exit_code"] == 2
    assert one_line(r) == want
    assert took < 2  # refused before any slice, draw or solve


def test_the_clis_words_for_the_same_values():
    # the same values on the command line: the same bounds (click's own words, exit 2)
    for args, want in ((["--samples", "5"], "'--samples': 5 is not in the range 10<=x<=100000."),
                       (["--seed", "-1"], "'--seed': -1 is not in the range 0<=x<=4294967295."),
                       (["--model", "whole", "--refine", "9"], "'--refine': 9 is not in the range 0<=x<=6.")):
        code, _, err = cli("response", "5layer", *args)
        assert code == 2 and want in err


def test_options_must_be_a_mapping(server):
    status, r = post(server, "/api/printed", {**state("5layer"), "options": [1, 2]})
    assert status == 422 and one_line(r) == "Error: options: options must be a mapping ({name: value})"
    status, r = post(server, "/api/interval", {**state("5layer"), "options": "x"})
    assert status == 422 and one_line(r) == "Error: options: options must be a mapping ({samples: N, seed: N})"


# ---- the same numbers and lines as the CLI ------------------------------------------------------
def test_interval_follows_samples_and_seed_as_the_cli(server):
    status, r = post(server, "/api/interval", {**state("3layer"), "options": {"samples": 100, "seed": 3}})
    assert status == 200, r
    code, out, err = cli("response", "3layer", "--samples", "100", "--seed", "3", "--json")
    ci = json.loads(out)[0]["response"]["corner_interval"]
    assert r["corner_interval"] == ci and (ci["samples"], ci["seed"]) == (100, 3)
    assert set(ci["parts"]) == {"resin", "printer", "model_form"} and len(ci["ends_mc_error_pct"]) == 2
    assert r["line"] in err.splitlines() and "100 draws, seed 3" in r["line"]
    assert r["options"] == {"samples": 100, "seed": 3, "no_model_form": False}


def test_temperature_line_is_the_clis(server):
    status, r = post(server, "/api/response", state("5layer", "fluid.temperature_c=33"))
    assert status == 200, r
    code, out, err = cli("response", "5layer", "--temperature", "33", "--json")
    rep = json.loads(out)[0]
    assert r["temperature"] == rep["temperature"] and r["temperature"]["given"] is True
    assert r["temperature_line"] in err.splitlines()
    assert r["temperature_line"].startswith("fluid at 33 degC: viscosity 2.114 Pa s used (4.5 Pa s at 22 degC; Arrhenius, "
                                            "Ea 51.6 kJ/mol")
    status, r = post(server, "/api/response", state("5layer"))
    assert r["temperature"]["given"] is False and r["temperature_line"] is None  # the CLI prints no line either


def test_a_resins_layer_height_conflict_carries_the_allowed_heights(server):
    status, r = post(server, "/api/response", state("5layer", "resin=elastic50a"))
    (f,) = [f for f in r["findings"] if f["rule"] == "print.layer_height"]
    assert f["severity"] == "error" and f["limit"] == 0.1 and f["data"] == {"allowed_mm": [0.1]}
    status, r = post(server, "/api/response", state("5layer", "resin=elastic50a", "print.layer_height_mm=0.1"))
    assert not [f for f in r["findings"] if f["rule"] == "print.layer_height"]


@pytest.mark.slow  # a build, a slice and the as-printed interval's extra slices, and the CLI's: ~20 s
def test_as_printed_and_slice_verdicts_are_the_clis(server):
    status, r = post(server, "/api/printed", {**state("1layer"), "options": {"samples": 200, "seed": 4}})
    assert status == 200, r
    code, out, err = cli("response", "1layer", "--as-printed", "--samples", "200", "--seed", "4", "--json")
    want = json.loads(out)[0]["as_printed"]
    assert r["as_printed"]["corner_hz"] == pytest.approx(want["corner_hz"], rel=1e-9)
    assert r["as_printed"]["moved_pct"] == pytest.approx(want["moved_pct"], rel=1e-9)
    assert r["as_printed"]["corner_interval"] == want["corner_interval"]
    assert r["as_printed"]["curve"]["db"] == pytest.approx(want["curve"]["db"], rel=1e-9)
    lines = err.splitlines()
    assert r["lines"] == [x for x in lines if x.startswith("1layer: ") and "as printed" in x] and len(r["lines"]) == 2
    code, out, err = cli("slice", "1layer", "--json")
    assert code == 0
    assert r["slice"]["lines"] == err.splitlines()  # findings, layers, each cavity, the rules' verdict
    cavities = json.loads(out)["cavities"]
    assert [{k: c[k] for k in cavities[0]} for c in r["slice"]["cavities"]] == cavities
    assert [c["verdict"] for c in r["slice"]["cavities"]] == ["open"]
    (layer,) = want["layers"]
    assert r["slice"]["cavities"][0]["gap_mm_as_printed"] == layer["gap_mm"][1] < layer["gap_mm"][0]
    # asked again: the kept answer, at once
    (status, again), took = timed(post, server, "/api/printed", {**state("1layer"), "options": {"samples": 200, "seed": 4}})
    assert again == r and took < 2


@pytest.mark.slow  # a whole-part solve at the coarsest level, and the CLI's: ~20 s
def test_whole_part_is_the_clis(server):
    status, r = post(server, "/api/whole", {**state("1layer"), "options": {"model": "whole", "refine": 0}})
    assert status == 200, r
    code, out, err = cli("response", "1layer", "--model", "whole", "--refine", "0")
    assert code == 0 and r["line"] in err.splitlines()
    assert r["line"].startswith("1layer: whole part, oval load (refine 0): -3 dB point 1169 Hz; lumped model 1384 Hz")
    assert r["options"] == {"model": "whole", "load": "oval", "refine": 0}


def test_an_as_printed_run_stops_when_the_client_leaves(server, monkeypatch):
    from pcprint import api
    from test_studio_hostile import _probe, _send_and_leave

    seen = _probe(monkeypatch, api, "slice_design")
    as_printed = []
    monkeypatch.setattr(api, "as_printed_response", lambda *a, **kw: as_printed.append(1))
    _send_and_leave(server, "/api/printed", state("4layer", "layers.0.gap_mm=1.7"))
    assert seen["done"].wait(60)
    # stopped at a stage after the client left; the as-printed model is never reached
    assert seen["ended"] == "Gone" and as_printed == [], seen


@pytest.mark.parametrize("path", ["/api/printed", "/api/whole"])
@pytest.mark.parametrize("raw,status,want", [
    (b"[" * 100_000 + b"]" * 100_000, 400, "the request's JSON is nested too deeply"),
    (b'{"options": {"seed": ' + b"7" * 5000 + b"}}", 400, "the request holds an integer of 5000 digits (at most 40)"),
    (b'{"options": {"refine": Infinity}}', 400, "the request holds Infinity, which is not JSON (a number must be finite)"),
])
def test_hostile_bodies_are_4xx_before_work(server, path, raw, status, want):
    (got, payload, _), took = timed(request, server, "POST", path, raw=raw)
    assert got == status and one_line(json.loads(payload)) == want and took < 2


def test_a_part_that_cannot_be_sliced_is_refused_as_the_cli_refuses_it(server):
    (status, r), took = timed(post, server, "/api/printed", state("3layer", "print.orientation=axis-horizontal"))
    code, _, err = cli("slice", "3layer", "--set", "print.orientation=axis-horizontal")
    assert status == 422 and code == 2 and took < 2
    assert one_line(r) == err.strip().splitlines()[-1]


def spy_on_lus(monkeypatch):
    """Each frequency's LU a whole-part solve begins in this process (the server's thread
    too): ``(time, stopped)``, stopped when the solve was told to stop instead."""
    from pcprint.continuum import section as sec, study

    lus = []
    real = sec.ModeSolver.__call__

    def call(self, omega, **kw):
        try:
            out = real(self, omega, **kw)
        except study.Stopped:
            lus.append((time.monotonic(), True))
            raise
        lus.append((time.monotonic(), False))
        return out

    monkeypatch.setattr(sec.ModeSolver, "__call__", call)
    return lus


def _open_request(url, path, body):
    """``body`` POSTed on a socket of its own, left open (closing it is the page leaving)."""
    import socket

    host, port = url.split("//")[1].split(":")
    data = json.dumps(body).encode()
    sock = socket.create_connection((host, int(port)), timeout=30)
    sock.sendall(f"POST {path} HTTP/1.1\r\nHost: {host}:{port}\r\nContent-Type: application/json\r\n"
                 f"Content-Length: {len(data)}\r\n\r\n".encode() + data)
    return sock


def _until(cond, limit_s: float, what: str) -> None:
    end = time.monotonic() + limit_s
    while not cond() and time.monotonic() < end:
        time.sleep(0.01)
    assert cond(), what


@pytest.mark.slow  # whole-part solves started and stopped: ~10 s
@pytest.mark.parametrize("newer", ["gone", "response", "whole"])
def test_a_superseded_or_abandoned_whole_part_solve_stops(server, monkeypatch, newer):
    """A solve whose page has left, whose page has a newer state (a field change's
    response) or whose tab asked for a newer solve stops within one LU: it answers
    superseded, none of its LUs runs on, and the newer request is served."""
    import threading

    lus = spy_on_lus(monkeypatch)
    tab = f"whole-stop-{newer}"
    body = {**state("5layer", "layers.0.gap_mm=1.5031"), "tab": f"{tab}:whole", "seq": 1,
            "options": {"model": "whole", "refine": 2}}  # a minute's solve, were it not stopped
    out, sock = [], None
    if newer == "gone":
        sock = _open_request(server, "/api/whole", body)
    else:
        threading.Thread(target=lambda: out.append(post(server, "/api/whole", body)), daemon=True).start()
    _until(lambda: len(lus) >= 2, 60, "the solve never started")
    t0 = time.monotonic()
    if newer == "gone":
        sock.close()
    elif newer == "response":
        status, r = post(server, "/api/response", {**state("5layer", "layers.0.gap_mm=1.51"), "tab": tab, "seq": 2})
        assert status == 200 and r["corner_hz"] > 0
    else:  # a newer solve of the tab, itself left once it has begun
        sock = _open_request(server, "/api/whole", {**body, "seq": 2})
    _until(lambda: any(s for _, s in lus), 10, "the solve was not stopped")
    stopped = [t for t, s in lus if s]
    assert len(stopped) == 1 and stopped[0] - t0 < 5.0, (stopped, t0)
    if newer == "whole":  # the newer solve gets the solver at once, and stops when its page leaves
        _until(lambda: any(t > stopped[0] and not s for t, s in lus), 30, "the newer solve never started")
        sock.close()
        _until(lambda: sum(s for _, s in lus) == 2, 10, "the newer solve was not stopped")
    if newer != "gone":
        _until(lambda: out, 10, "the stopped solve never answered")
        assert out == [(200, {"superseded": True})]
    n = len(lus)
    time.sleep(0.5)
    assert len(lus) == n  # nothing of it runs on
    status, r = post(server, "/api/response", state("1layer"))
    assert status == 200
