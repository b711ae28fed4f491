"""Numbers in written tables carry the digits they mean: no last-bit float noise."""

from __future__ import annotations

import csv
import io

from conftest import cli_in, paper_spec


def _significant(text: str) -> int:
    mantissa = text.lower().split("e")[0].lstrip("-").replace(".", "").lstrip("0")
    return len(mantissa.rstrip("0")) if "." in text else len(mantissa)


def test_the_pareto_csv_has_no_float_noise(tmp_path):
    # the 3-layer family under lamella_mid, where 1200 Hz is reached (under the default gap_mid
    # these ranges reach 1423 Hz and up)
    paper = paper_spec(tmp_path, "3layer")
    res = cli_in(tmp_path, "design", "--geometry", "cad", "--margin-pct", "0", "--corner-hz", "1200", "--from", str(paper),
                 "--free", "layers.count=1..6",
                 "--free", "gap_mm=0.5..3", "--set", "core.bore_diameter_mm=3", "-o", "pc1200.yaml",
                 "--pareto", "pareto.csv", "--samples", "100", "--trust", "any", "-q")
    assert res.exit_code == 0, res.stderr
    rows = list(csv.reader(io.StringIO((tmp_path / "pareto.csv").read_text())))
    assert len(rows) > 2
    cells = [c for row in rows[1:] for c in row if c]
    assert all(_significant(c) <= 12 for c in cells), [c for c in cells if _significant(c) > 12]
    assert not any("0000000" in c.split(".")[-1] or "9999999" in c for c in cells)
