"""Spec loading cost: pcprint's loader (positions, validation, defaults, Design, feasibility)
against a bare ``ruamel.yaml`` safe load of the same text, measured in the same run.

    python bench/bench_spec.py [SPEC ...]      # default: the 5layer and biological presets

Prints the per-load time of each and the ratio (pcprint / bare): a first load (the text's
tree composed), and a load of a text parsed lately (its tree kept and copied, as the
studio's every field change loads its preset)."""

from __future__ import annotations

import sys
import timeit


def _best(fn, repeat: int = 7, number: int = 20) -> float:
    """Seconds per call: the best of ``repeat`` rounds of ``number`` calls (timeit's way)."""
    return min(timeit.repeat(fn, repeat=repeat, number=number)) / number


def main(argv: list[str]) -> int:
    from ruamel.yaml import YAML

    from pcprint.spec import parse_design, yamltree
    from pcprint.spec.presets import find_preset

    refs = argv or ["5layer", "biological"]
    for ref in refs:
        path = find_preset(ref) or ref
        text = open(path, encoding="utf-8").read()
        bare = _best(lambda: YAML(typ="safe", pure=True).load(text))
        ours = _best(lambda: (yamltree._TREES.clear(), parse_design(text, str(path))))
        kept = _best(lambda: parse_design(text, str(path)))
        print(f"{ref}: bare ruamel safe load {bare * 1e3:.2f} ms, pcprint parse_design {ours * 1e3:.2f} ms, ratio "
              f"{ours / bare:.2f}; again (its tree kept) {kept * 1e3:.2f} ms, ratio {kept / bare:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
