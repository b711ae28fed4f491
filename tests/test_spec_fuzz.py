"""Property: any input - junk text, junk trees, mutations of a valid spec, random overrides -
gives a Design or a one-line SpecError, never another exception."""

from __future__ import annotations

import json
import math

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pcprint.design import Design
from pcprint.errors import SpecError
from pcprint.spec import parse_design
from pcprint.spec.fields import iter_fields
from pcprint.tessellation import KERNEL_GAP_FACTOR, KERNEL_SEPARATION_FACTOR, written_tolerance_mm
from spec_helpers import EXAMPLE, MINI

MINI_LENGTH_MM = parse_design(MINI, "mini.yaml").length_mm

FUZZ = settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])

FIELD_NAMES = sorted({p.rsplit(".", 1)[-1] for p, _ in iter_fields()} | {"N", "0", "1", "from", "to"})
PATHS = sorted({p.replace(".N.", ".0.") for p, _ in iter_fields()})


def outcome(text: str, overrides=()) -> object:
    try:
        d = parse_design(text, "fuzz.yaml", overrides)
    except SpecError as exc:
        line = exc.one_line()
        assert line and "\n" not in line and exc.exit_code == 2
        assert line.startswith(("fuzz.yaml", "--set ")), line
        return exc
    assert isinstance(d, Design)
    json.dumps(d.spec, allow_nan=False)  # the normalised spec is always plain JSON
    for lay in d.layers:
        assert lay.gap_mm > 0 and lay.wall_mm > 0 and math.isfinite(lay.wall_outer_radius_mm)
    return d


scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(min_value=-(10**30), max_value=10**30),
    st.floats(allow_nan=False, allow_infinity=False),
    st.text(max_size=12),
    st.sampled_from(["none", "axis-vertical", "paper", "yes", "1", "pass"]),
)
trees = st.recursive(
    scalars,
    lambda kids: st.one_of(
        st.lists(kids, max_size=4),
        st.dictionaries(st.one_of(st.sampled_from(FIELD_NAMES), st.text(max_size=6)), kids, max_size=5),
    ),
    max_leaves=25,
)
yaml_snippets = st.one_of(
    st.sampled_from(
        ["-1", "0", "1e400", ".nan", "-.inf", "true", "yes", "~", "", "[1, 2]", "[1, 2, 3]", "{a: 1}", "none",
         "{from: 1, to: 2}", "{from: -1, to: 2}", "{count: 3, gap_mm: 2, wall_mm: 1}", "8.0", "'8'", "0x10",
         "{per_ring: 8, rings: 3, diameter_mm: 0.8}", "[", "{", "!!binary aGk=", "&a [*a]", "2000000000"]
    ),
    st.floats(allow_nan=False).map(repr),
    st.integers(-5, 10**12).map(str),
    st.text(max_size=10),
)


@FUZZ
@given(st.text(max_size=200))
def test_junk_text(text):
    outcome(text)


@FUZZ
@given(trees)
def test_junk_trees(tree):
    outcome(json.dumps(tree))
    outcome(json.dumps({"pcprint": 1, **tree} if isinstance(tree, dict) else {"pcprint": 1, "layers": tree}))


def _flatten(v, p=""):
    yield p
    if isinstance(v, dict):
        for k, x in v.items():
            yield from _flatten(x, f"{p}.{k}" if p else k)
    elif isinstance(v, list):
        for i, x in enumerate(v):
            yield from _flatten(x, f"{p}.{i}" if p else str(i))


BASE = parse_design(EXAMPLE, "base.yaml").spec
BASE_PATHS = [p for p in _flatten(BASE) if p]


def _mutate(spec, path, action, junk):
    spec = json.loads(json.dumps(spec))
    *parents, last = path.split(".")
    node = spec
    for part in parents:
        node = node[int(part)] if isinstance(node, list) else node[part]
    key = int(last) if isinstance(node, list) else last
    if action == "delete":
        if isinstance(node, list):
            node.pop(key)
        else:
            del node[key]
    elif action == "rename" and isinstance(node, dict):
        node[last + "x"] = node.pop(key)
    else:
        node[key] = junk
    return spec


@FUZZ
@given(st.sampled_from(BASE_PATHS), st.sampled_from(["delete", "rename", "replace"]), trees)
def test_mutations_of_a_valid_spec(path, action, junk):
    outcome(json.dumps(_mutate(BASE, path, action, junk)))


@FUZZ
@given(st.lists(st.tuples(st.one_of(st.sampled_from(PATHS), st.text(max_size=8)), yaml_snippets), max_size=3))
def test_random_overrides(pairs):
    outcome(MINI, [f"{p}={v}" for p, v in pairs])


@FUZZ
@given(st.integers(0, len(MINI)), st.integers(0, 5), st.text(max_size=5))
def test_text_edits_of_a_valid_spec(pos, cut, insert):
    outcome(MINI[:pos] + insert + MINI[pos + cut:])


@FUZZ
@given(
    st.integers(1, 60),
    st.floats(0.001, 5), st.floats(0.001, 5), st.floats(0.001, 5), st.floats(0.001, 5),
    st.floats(0.0, 10), st.floats(0.5, 10), st.sampled_from([0.0005, 0.001, 0.005, 0.05]),
)
def test_valid_graded_shorthand_specs_load_with_exact_radii(n, g0, g1, w0, w1, bore, core, tol):
    text = MINI.replace(
        "layers:\n  - {gap_mm: 2, wall_mm: 1}\n  - {gap_mm: 2, wall_mm: 1}\n",
        f"layers: {{count: {n}, gap_mm: {{from: {g0!r}, to: {g1!r}}}, wall_mm: {{from: {w0!r}, to: {w1!r}}}}}\n",
    ).replace("bore_diameter_mm: 3", f"bore_diameter_mm: {bore!r}").replace("radius_mm: 4", f"radius_mm: {core!r}")
    text = text.replace("ties: {per_ring: 8, rings: 3, diameter_mm: 0.8}", "ties: none") + f"mesh: {{chord_tolerance_mm: {tol}}}\n"
    res = outcome(text)
    if isinstance(res, Design):
        r = core
        for i, lay in enumerate(res.layers):
            assert lay.gap_mm == (g0 + (g1 - g0) * i / (n - 1) if n > 1 else g0)
            assert lay.wall_mm == (w0 + (w1 - w0) * i / (n - 1) if n > 1 else w0)
            assert lay.gap_inner_radius_mm == r
            r = (r + lay.gap_mm) + lay.wall_mm  # as design.make_layers stacks them (surface by surface)
        assert len(res.layers) == n
    else:  # refused only for a real reason: something too thin for the tolerance, a bore too
        # wide, a bore too narrow to tessellate, or a gap or wall below what the kernel and the
        # STL tell apart (docs/design-rules.md section 4.1: a part this large rounds its vertices)
        thinnest = min(min(g0, g1, w0, w1), core - bore / 2 if bore else core)
        outer = core + n * (g0 + g1) / 2 + n * (w0 + w1) / 2
        v = written_tolerance_mm(max(outer, MINI_LENGTH_MM))
        kernel = min(g0, g1) <= KERNEL_GAP_FACTOR * v * 1.0000001 or min(w0, w1) <= KERNEL_SEPARATION_FACTOR * v + tol
        assert thinnest <= 2 * tol * 1.0000001 or bore >= 2 * core or 0 < bore <= 2 * tol or kernel, res
