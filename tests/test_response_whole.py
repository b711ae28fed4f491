"""``pcprint response --model whole``: the whole-part curve and -3 dB point in the ordinary
report (docs/model-notes.md, "The whole part")."""

from __future__ import annotations

import json
from types import SimpleNamespace

import numpy as np
import pytest

from conftest import cli_in
from pcprint import api
from pcprint.cli import response as response_cli
from pcprint.continuum import study


@pytest.mark.parametrize("option", [["--load", "point"], ["--refine", "0"]])
def test_the_whole_models_options_are_refused_with_the_lumped_model(tmp_path, option):
    res = cli_in(tmp_path, "response", "1layer", *option, "--json")
    assert res.exit_code == 2 and res.stdout == ""
    assert res.stderr.splitlines() == [f"Error: {option[0]}: only with --model whole (--model whole, or no {option[0]})"]


def test_a_refinement_out_of_range_is_one_line(tmp_path):
    res = cli_in(tmp_path, "response", "1layer", "--model", "whole", "--refine", "7")
    assert res.exit_code == 2 and res.stdout == ""
    assert "Invalid value for '--refine': 7 is not in the range 0<=x<=6." in res.stderr
    assert "Traceback" not in res.stderr


def test_model_whole_is_refused_in_a_build_without_it(tmp_path, monkeypatch):
    monkeypatch.setattr(study, "WHOLE_MODULE", "pcprint.continuum.no_such_module")
    res = cli_in(tmp_path, "response", "1layer", "--model", "whole", "--json")
    assert res.exit_code == 2 and res.stdout == ""
    assert res.stderr.splitlines() == [
        "Error: --model whole: the whole-part model is not available in this build (--model lumped)"]


def _fake(corner_hz, no_corner=None):
    """A stand-in of the solve's result: what the report and the line read of it."""
    return SimpleNamespace(load="oval", refine=0, corner_hz=corner_hz, lumped_corner_hz=945.3,
                           difference_pct=None if corner_hz is None else 100.0 * (945.3 / corner_hz - 1.0),
                           no_corner=no_corner, remark=None, to_dict=lambda: {"corner_hz": corner_hz, "marker": 1})


def test_the_report_gains_whole_and_the_solve_gets_its_own_grid_unless_one_is_given(tmp_path, monkeypatch):
    calls = []

    def respond_whole(designs, *, load, refine, freq_hz, workers):
        calls.append((len(designs), load, refine, freq_hz, workers))
        return {"results": [_fake(1169.0) for _ in designs]}

    monkeypatch.setattr(api, "respond_whole", respond_whole)
    res = cli_in(tmp_path, "response", "1layer", "--model", "whole", "--refine", "0", "--json")
    assert res.exit_code == 0, res.stderr
    (rep,) = json.loads(res.stdout)
    assert rep["whole"] == {"corner_hz": 1169.0, "marker": 1}
    assert rep["response"]["corner_hz"] == pytest.approx(1384.00, abs=0.01)  # the lumped report (gap_mid) is unchanged
    assert calls == [(1, "oval", 0, None, 0)]  # one SPEC: in this process, on the whole-part model's grid
    assert ("1layer: whole part, oval load (refine 0): -3 dB point 1169 Hz; lumped model 945.3 Hz "
            "(lumped -19.1 % of the whole part's)") in res.stderr.splitlines()

    calls.clear()
    res = cli_in(tmp_path, "response", "1layer", "2layer", "--model", "whole", "--load", "point",
                 "--fmin", "100", "--fmax", "5000", "--points", "9", "--json")
    assert res.exit_code == 0, res.stderr
    (n, load, refine, grid, workers), = calls
    assert (n, load, refine, workers) == (2, "point", 1, None)  # several SPECs: a study on local workers
    np.testing.assert_allclose(grid, np.geomspace(100, 5000, 9))
    assert [r["whole"]["marker"] for r in json.loads(res.stdout)] == [1, 1]


def test_the_line_says_why_there_is_no_corner():
    line = response_cli.whole_line("3layer", _fake(None, no_corner="|T| stays below 1/sqrt(2) up to 6.6 kHz"))
    assert line == ("3layer: whole part, oval load (refine 0): no -3 dB point (|T| stays below 1/sqrt(2) up to "
                    "6.6 kHz); lumped model 945.3 Hz")


@pytest.mark.slow  # one whole-part solve at the coarsest level: ~10 s
def test_model_whole_end_to_end_on_the_one_layer_part(tmp_path):
    res = cli_in(tmp_path, "response", "1layer", "--model", "whole", "--refine", "0", "--json")
    assert res.exit_code == 0, res.stderr
    (rep,) = json.loads(res.stdout)
    w = rep["whole"]
    assert (w["load"], w["refine"]) == ("oval", 0)
    # the whole part's corner of docs/model-notes.md ("The whole part": 1169 Hz at level 0)
    assert w["corner_hz"] == pytest.approx(1169.0, rel=0.01)
    # the lumped corner beside it is the report's own (same model, the solve's 16 points)
    assert w["lumped_corner_hz"] == pytest.approx(rep["response"]["corner_hz"], rel=1e-6)
    assert len(w["curve"]["freq_hz"]) == len(w["curve"]["magnitude"]) == 16
    f, mag = np.array(w["curve"]["freq_hz"]), np.array(w["curve"]["magnitude"])
    below, above = np.flatnonzero(f < w["corner_hz"])[-1], np.flatnonzero(f > w["corner_hz"])[0]
    assert np.all(mag[:below + 1] < 1 / np.sqrt(2)) and mag[above] > 1 / np.sqrt(2)  # the first rise through it
    # under the default gap_mid (lamella_mid: 945.3 Hz, -19.1 %)
    assert any(line.startswith("1layer: whole part, oval load (refine 0): -3 dB point 1169 Hz; lumped model 1384 Hz "
                               "(lumped +18.") for line in res.stderr.splitlines())
