"""numba's cache of the package's compiled functions is stamped by every file that imports numba
(frictionlab._numba_cache): a stepper whose callee in another file changed is recompiled, not
loaded stale; a user's own numba functions keep numba's rule."""
import ast
import importlib.util
from pathlib import Path

from numba.core import caching

import frictionlab
from frictionlab import _numba_cache
from frictionlab.sim.steppers import driver

ROOT = Path(frictionlab.__file__).parent


def _imports(tree):
    """(line, module) of the module-level imports (numba imported inside a function, as by the
    SIGINT handler of frictionlab.interrupt, compiles nothing cached)."""
    for node in tree.body:
        if isinstance(node, ast.Import):
            yield from ((node.lineno, a.name) for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            names = [a.name for a in node.names]
            yield node.lineno, (node.module or "") if node.level == 0 else "." * node.level + ",".join(names)


def test_every_module_that_imports_numba_imports_the_stamp_first():
    checked = 0
    for f in sorted(ROOT.rglob("*.py")):
        if f.name == "_numba_cache.py":
            continue
        imports = sorted(_imports(ast.parse(f.read_text())))
        numba_at = [ln for ln, mod in imports if mod == "numba" or mod.startswith("numba.")]
        if not numba_at:
            continue
        stamp_at = [ln for ln, mod in imports if mod.startswith(".") and "_numba_cache" in mod]
        assert stamp_at and stamp_at[0] < numba_at[0], f"{f.relative_to(ROOT)} imports numba before _numba_cache"
        checked += 1
    assert checked >= 15


def test_package_functions_are_stamped_by_the_package_and_user_functions_are_not(tmp_path):
    loc = driver.run_dense._cache._impl.locator
    assert type(loc).__name__.startswith("Frictionlab")
    assert loc.get_source_stamp() == _numba_cache.package_stamp()
    mod = tmp_path / "user_numba_mod.py"
    mod.write_text("from numba import njit\n\n\n@njit(cache=True)\ndef f(x):\n    return x + 1\n")
    spec = importlib.util.spec_from_file_location("user_numba_mod", mod)
    m = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(m)
    assert m.f(1) == 2
    assert not type(m.f._cache._impl.locator).__name__.startswith("Frictionlab")
    assert isinstance(m.f._cache._impl.locator, caching.UserProvidedCacheLocator if caching.config.CACHE_DIR
                      else caching.InTreeCacheLocator)


def test_the_stamp_follows_every_file_that_imports_numba_and_only_those(tmp_path, monkeypatch):
    (tmp_path / "sub").mkdir()
    callee = tmp_path / "sub" / "callee.py"
    caller = tmp_path / "caller.py"
    other = tmp_path / "other.py"
    callee.write_text("from numba import njit\nA = 1\n")
    caller.write_text("import numba\n")
    other.write_text("B = 1\n")
    monkeypatch.setattr(_numba_cache, "_ROOT", tmp_path)

    def stamp():
        monkeypatch.setattr(_numba_cache, "_STAMP", [])
        return _numba_cache.package_stamp()

    s0 = stamp()
    other.write_text("B = 2\n")
    assert stamp() == s0                      # a file without numba does not invalidate the cache
    callee.write_text("from numba import njit\nA = 2\n")
    s1 = stamp()
    assert s1 != s0                           # the callee's edit reaches the caller's stamp too
    assert _numba_cache._in_package(str(caller)) and not _numba_cache._in_package(str(ROOT.parent / "x.py"))
