"""pcprint.lazy: a module imported in a ``lazy_imports()`` block runs its body on first use,
once, whatever other imports of it and however many threads touch it."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import threading

import pytest

from pcprint.lazy import is_loaded, lazy_imports, lazy_module, load_now


@pytest.fixture
def pkg(tmp_path, monkeypatch):
    """A fresh package ``lazypkg`` whose modules count how often their body ran."""
    name = f"lazypkg_{abs(hash(tmp_path)) % 10**8}"
    root = tmp_path / name
    root.mkdir()
    (root / "__init__.py").write_text("RUNS = []\n")
    (root / "slow.py").write_text(textwrap.dedent(f"""
        import time
        import {name}
        {name}.RUNS.append("slow")
        time.sleep(0.2)
        VALUE = 42
    """))
    (root / "broken.py").write_text("raise RuntimeError('broken body')\n")
    sub = root / "sub"
    sub.mkdir()
    (sub / "__init__.py").write_text(f"import {name}\n{name}.RUNS.append('sub')\nfrom {name}.sub import leaf\n"
                                     "NAME = leaf.NAME\n")
    (sub / "leaf.py").write_text(f"import {name}\n{name}.RUNS.append('leaf')\nNAME = 'leaf'\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    yield name
    for mod in [m for m in sys.modules if m == name or m.startswith(name + ".")]:
        del sys.modules[mod]


def test_the_body_runs_on_first_attribute_access_and_once(pkg):
    slow = lazy_module(f"{pkg}.slow")
    runs = sys.modules[pkg].RUNS
    assert runs == [] and not is_loaded(slow)
    with lazy_imports():
        __import__(f"{pkg}.slow")  # another block's import of it reads only the import metadata
    assert runs == [] and not is_loaded(slow)
    assert slow.VALUE == 42 and runs == ["slow"] and is_loaded(slow)
    assert slow.VALUE == 42 and runs == ["slow"]


def test_a_plain_import_of_a_lazily_imported_module_runs_it(pkg):
    """``import m`` outside a block guarantees m's body has run (an import for its effects,
    as ``import pcprint.continuum`` hands the finite-element solver down)."""
    slow = lazy_module(f"{pkg}.slow")
    assert not is_loaded(slow)
    __import__(f"{pkg}.slow")
    assert is_loaded(slow) and sys.modules[pkg].RUNS == ["slow"]


def test_an_import_statement_in_a_block_is_lazy_and_outside_it_is_not(pkg):
    code = textwrap.dedent(f"""
        import sys
        from pcprint.lazy import lazy_imports, is_loaded
        with lazy_imports():
            from {pkg} import slow
        print(is_loaded(slow), sys.modules["{pkg}"].RUNS)
        import {pkg}.broken as b  # outside a block: at once
    """)
    res = subprocess.run([sys.executable, "-c", code], check=False, capture_output=True, text=True,
                         env={**os.environ, "PYTHONPATH": os.pathsep.join(p for p in sys.path if p)})
    assert res.stdout.splitlines()[0] == "False []"
    assert "RuntimeError: broken body" in res.stderr


def test_threads_touching_a_lazy_module_at_once_all_see_it_whole(pkg):
    slow = lazy_module(f"{pkg}.slow")
    got, errors = [], []

    def read():
        try:
            got.append(slow.VALUE)
        except Exception as exc:  # an AttributeError here is the race of a half-run body
            errors.append(exc)

    threads = [threading.Thread(target=read) for _ in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == [] and got == [42] * 8
    assert sys.modules[pkg].RUNS == ["slow"]


def test_a_failing_body_raises_at_first_use_and_again_at_the_next(pkg):
    broken = lazy_module(f"{pkg}.broken")
    for _ in range(2):
        with pytest.raises(RuntimeError, match="broken body"):
            broken.anything  # noqa: B018


def test_a_missing_module_fails_at_the_block_as_a_plain_import_does():
    with pytest.raises(ModuleNotFoundError, match="no_such_module_here"), lazy_imports():
        import no_such_module_here  # noqa: F401


def test_load_now_runs_the_body(pkg):
    slow = lazy_module(f"{pkg}.slow")
    load_now(slow)
    assert is_loaded(slow) and sys.modules[pkg].RUNS == ["slow"]


def test_a_package_runs_before_its_module_even_when_the_module_is_used_first(pkg):
    """The package's body (which imports the module itself) runs first, then the module's,
    once each: the order of a plain import."""
    leaf = lazy_module(f"{pkg}.sub.leaf")
    assert sys.modules[pkg].RUNS == []
    assert leaf.NAME == "leaf"
    assert sys.modules[pkg].RUNS == ["sub", "leaf"]
    assert sys.modules[f"{pkg}.sub"].NAME == "leaf"


def test_a_plain_import_of_a_module_of_an_unused_lazy_package_runs_the_package_first(pkg, tmp_path):
    """A registry filled by its package's body (as pcprint.checks registers its rules) is full
    when a plain import reaches the module through a package imported lazily and not used
    yet, and no module runs twice."""
    reg = tmp_path / pkg / "reg"
    reg.mkdir()
    (reg / "__init__.py").write_text(f"import {pkg}\n{pkg}.RUNS.append('reg')\nfrom {pkg}.reg import table, rules\n")
    (reg / "table.py").write_text(f"import {pkg}\n{pkg}.RUNS.append('table')\nRULES = []\n")
    (reg / "rules.py").write_text(f"import {pkg}\n{pkg}.RUNS.append('rules')\nfrom {pkg}.reg.table import RULES\n"
                                  "RULES.append('a rule')\n")
    package = lazy_module(f"{pkg}.reg")
    assert not is_loaded(package)
    table = __import__(f"{pkg}.reg.table", fromlist=["RULES"])
    assert table.RULES == ["a rule"]
    assert sys.modules[pkg].RUNS == ["reg", "table", "rules"]
    assert sys.modules[f"{pkg}.reg.table"] is table and table.__spec__.origin.endswith("table.py")


def test_a_block_binds_a_packages_module_without_running_the_package(pkg, tmp_path):
    """``from pkg import mod`` and ``import pkg.mod as m`` in a block run neither body, even
    for a package whose ``__getattr__`` imports its modules (as scipy's does)."""
    eager = tmp_path / pkg / "eager"
    eager.mkdir()
    (eager / "__init__.py").write_text(
        f"import importlib\nimport {pkg}\n{pkg}.RUNS.append('eager')\n"
        "def __getattr__(name):\n    return importlib.import_module(__name__ + '.' + name)\n")
    (eager / "child.py").write_text(f"import {pkg}\n{pkg}.RUNS.append('child')\nX = 1\n")
    (eager / "other.py").write_text(f"import {pkg}\n{pkg}.RUNS.append('other')\nY = 2\n")
    code = textwrap.dedent(f"""
        import sys
        from pcprint.lazy import lazy_imports, is_loaded
        with lazy_imports():
            from {pkg}.eager import child
            import {pkg}.eager.other as other
        runs = sys.modules["{pkg}"].RUNS
        print(list(runs), is_loaded(child), is_loaded(other))
        print(child.X, other.Y, list(runs))
    """)
    res = subprocess.run([sys.executable, "-c", code], check=False, capture_output=True, text=True,
                         env={**os.environ, "PYTHONPATH": os.pathsep.join(p for p in sys.path if p)})
    assert res.stderr == ""
    assert res.stdout.splitlines() == ["[] False False", "1 2 ['eager', 'child', 'other']"]


def test_a_reload_runs_the_body_again(pkg):
    import importlib

    slow = lazy_module(f"{pkg}.slow")
    assert slow.VALUE == 42
    importlib.reload(slow)
    assert sys.modules[pkg].RUNS == ["slow", "slow"]


def test_a_package_inside_a_lazy_package_runs_after_it(pkg, tmp_path):
    """A sub-package used first still runs after its package, as scipy.sparse.linalg must run
    after scipy.sparse (whose body imports it back through scipy.sparse.csgraph)."""
    outer = tmp_path / pkg / "outer"
    (outer / "inner").mkdir(parents=True)
    (outer / "__init__.py").write_text(f"import {pkg}\n{pkg}.RUNS.append('outer')\nBASE = 1\n"
                                       f"from {pkg}.outer import inner\nVALUE = inner.VALUE\n")
    (outer / "inner" / "__init__.py").write_text(f"import {pkg}\n{pkg}.RUNS.append('inner')\n"
                                                 f"from {pkg}.outer import BASE\nVALUE = BASE + 1\n")
    inner = lazy_module(f"{pkg}.outer.inner")
    assert sys.modules[pkg].RUNS == []
    assert inner.VALUE == 2
    assert sys.modules[pkg].RUNS == ["outer", "inner"] and sys.modules[f"{pkg}.outer"].VALUE == 2
