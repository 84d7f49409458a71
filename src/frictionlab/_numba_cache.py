"""numba's on-disk cache of frictionlab's compiled functions, invalidated by the package's code.

numba keeps a cached function while *its own file* is unchanged: a stepper whose callee in
another file changed (``sim/sampled.py`` calling ``sim/steppers/driver.py``, Radau in
``radau5.py``) would load the old machine code.  Every module of the package that imports numba
imports this module first; it puts locators in front of numba's whose source stamp, for the
functions defined in this package, is the hash of *every* package file that imports numba — any
change to compiled code recompiles all of it once.  The cache stays where numba puts it
(``$NUMBA_CACHE_DIR``, else ``__pycache__`` beside the file, else the user-wide cache); functions
outside the package (a user's) keep numba's own rule.  If numba's locator classes are not found
(another numba version), numba's default applies.
"""
from __future__ import annotations

import hashlib
from pathlib import Path

_ROOT = Path(__file__).resolve().parent
_STAMP: list = []


def package_stamp() -> str:
    """Hash of the text of every file of frictionlab that imports numba (computed once per process)."""
    if not _STAMP:
        h = hashlib.sha256()
        for f in sorted(_ROOT.rglob("*.py")):
            text = f.read_bytes()
            if b"numba" in text:
                h.update(str(f.relative_to(_ROOT)).encode())
                h.update(text)
        _STAMP.append(h.hexdigest())
    return _STAMP[0]


def _in_package(py_file: str) -> bool:
    try:
        Path(py_file).resolve().relative_to(_ROOT)
    except (ValueError, OSError):
        return False
    return True


def _stamped(base):
    """``base`` (a numba locator class) with the package stamp, for the package's files only."""

    class Stamped(base):
        def get_source_stamp(self):
            return package_stamp()

        @classmethod
        def from_function(cls, py_func, py_file):
            return super().from_function(py_func, py_file) if _in_package(py_file) else None

    Stamped.__name__ = Stamped.__qualname__ = f"Frictionlab{base.__name__}"
    return Stamped


def _install() -> tuple:
    try:
        from numba.core import caching
        bases = (caching.UserProvidedCacheLocator, caching.InTreeCacheLocator, caching.UserWideCacheLocator)
        impl = caching.CacheImpl
    except (ImportError, AttributeError):
        return ()
    if any(getattr(c, "__name__", "").startswith("Frictionlab") for c in impl._locator_classes):
        return tuple(c for c in impl._locator_classes if c.__name__.startswith("Frictionlab"))
    ours = tuple(_stamped(b) for b in bases)
    impl._locator_classes = [*ours, *impl._locator_classes]
    return ours


LOCATORS = _install()
