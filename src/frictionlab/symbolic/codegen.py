"""Code generation from sympy expressions: numba cfuncs for the engine, C99 for a drive.

One generator, two printers.  A *function* is a list of assignments ``target = expression``
over symbols that are loaded from the arguments; common sub-expressions are shared (sympy
``cse``).  Python/numba source is written into a module in the on-disk cache
(``$FRICTIONLAB_CACHE``, default ``~/.cache/frictionlab``) named by the hash of its text, so a
definition compiles once per machine, and numba's own cache keeps the machine code.

Every compiled function has the one C signature the engine calls through a pointer
(:mod:`frictionlab.sim.ffi`)::

    void f(double t, double *y, double *p, double *w, double *dy, double *out)

``y`` the state the function acts on, ``p`` the parameter vector, ``w`` discrete modes and
held inputs, ``dy`` the derivatives (or a Jacobian, row-major), ``out`` scalar outputs.
"""
from __future__ import annotations

import hashlib
import os
import tempfile
from pathlib import Path

import sympy as sp
from sympy.printing.c import C99CodePrinter
from sympy.printing.pycode import PythonCodePrinter

from .cache import GENERATOR_VERSION, LOCK as _LOCK, MODULES as _MODULES, cache_dir, import_generated


class NumbaPrinter(PythonCodePrinter):
    """sympy → Python that numba compiles: math.*, sgn via an inlined helper, ternaries."""

    def __init__(self):
        super().__init__({"fully_qualified_modules": True, "standard": "python3"})

    def _print_Symbol(self, expr):
        return expr.name

    def _print_sign(self, expr):
        return f"_sgn({self._print(expr.args[0])})"

    def _print_Abs(self, expr):
        return f"abs({self._print(expr.args[0])})"

    def _print_Integer(self, expr):
        return f"{int(expr)}.0"

    def _print_Rational(self, expr):
        return f"({expr.p}.0/{expr.q}.0)"

    def _print_Float(self, expr):
        return repr(float(expr))

    def _print_Pow(self, expr, rational=False):
        b, e = expr.args
        if e == sp.Rational(1, 2):
            return f"math.sqrt({self._print(b)})"
        if e == -1:
            return f"(1.0/{self.parenthesize(b, 1000)})"
        if e.is_Integer and 2 <= int(e) <= 4:
            s = self.parenthesize(b, 1000)
            return "(" + "*".join([s] * int(e)) + ")"
        return f"({self.parenthesize(b, 1000)}**{self._print(e)})"

    def _print_Piecewise(self, expr):
        out = "0.0"
        for e, c in reversed(expr.args):
            if c == sp.true:
                out = self._print(e)
            else:
                out = f"(({self._print(e)}) if ({self._print(c)}) else ({out}))"
        return out

    def _print_Max(self, expr):
        return "max(" + ", ".join(self._print(a) for a in expr.args) + ")"

    def _print_Min(self, expr):
        return "min(" + ", ".join(self._print(a) for a in expr.args) + ")"


class CPrinter(C99CodePrinter):
    """sympy → C99 (libm only); sgn via ``fl_sgn``."""

    def _print_Symbol(self, expr):
        return expr.name

    def _print_sign(self, expr):
        return f"fl_sgn({self._print(expr.args[0])})"

    def _print_NumberSymbol(self, expr):   # pi, E: their double values (M_PI is not C99)
        return repr(float(expr))

    def _print_Integer(self, expr):
        return f"{int(expr)}.0"

    def _print_Rational(self, expr):
        return f"({expr.p}.0/{expr.q}.0)"

    def _print_Float(self, expr):
        return repr(float(expr))

    def _print_Pow(self, expr, rational=False):
        b, e = expr.args
        if e == sp.Rational(1, 2):
            return f"sqrt({self._print(b)})"
        if e == -1:
            return f"(1.0/{self.parenthesize(b, 1000)})"
        if e.is_Integer and 2 <= int(e) <= 4:
            s = self.parenthesize(b, 1000)
            return "(" + "*".join([s] * int(e)) + ")"
        return f"pow({self._print(b)}, {self._print(e)})"

    def _print_Piecewise(self, expr):
        out = "0.0"
        for e, c in reversed(expr.args):
            if c == sp.true:
                out = self._print(e)
            else:
                out = f"(({self._print(c)}) ? ({self._print(e)}) : ({out}))"
        return out

    def _print_Max(self, expr):
        a = [self._print(x) for x in expr.args]
        out = a[0]
        for x in a[1:]:
            out = f"fmax({out}, {x})"
        return out

    def _print_Min(self, expr):
        a = [self._print(x) for x in expr.args]
        out = a[0]
        for x in a[1:]:
            out = f"fmin({out}, {x})"
        return out


_NUMBA = NumbaPrinter()
_C = CPrinter()


def _cse(exprs):
    syms = sp.numbered_symbols("_c")
    return sp.cse([sp.sympify(e) for e in exprs], symbols=syms, optimizations=None, order="canonical")


class Function:
    """A generated function: loads ``symbol ← argument``, then assignments and mode branches.

    Parameters
    ----------
    name : str
    loads : list of (sympy.Symbol, str)
        Symbol and the argument element it is read from (``"y[0]"``, ``"p[3]"``, ``"t"``).
    body : list
        ``(target, expr)`` assignments (targets ``"dy[0]"``, ``"out[1]"`` or a local name), and
        the branch markers ``("if", condition)``, ``("else",)``, ``("end",)``.  Common
        sub-expressions are shared within each straight-line block.
    """

    def __init__(self, name, loads, body, doc=""):
        self.name, self.loads, self.body, self.doc = name, list(loads), list(body), doc

    def _used_symbols(self):
        used = set()
        for item in self.body:
            if item[0] in ("if",):
                used |= sp.sympify(item[1]).free_symbols
            elif item[0] not in ("else", "end"):
                used |= sp.sympify(item[1]).free_symbols
        return used

    def _plan(self) -> list:
        """The function as printer-independent statements, computed once (the common
        sub-expressions and the emission order; both printers print this one plan):
        ``("load", name, source)``, ``("decl", depth, name, expr)`` (a temporary),
        ``("asg", depth, target, expr)``, ``("if", depth, condition)``, ``("else", depth)``,
        ``("end", depth)``."""
        plan = getattr(self, "_plan_cache", None)
        if plan is not None:
            return plan
        used = self._used_symbols()
        plan = [("load", sym.name, src) for sym, src in self.loads if sym in used]
        depth = 0
        tmp = [0]
        block = []

        def flush():
            if not block:
                return
            # common sub-expressions are shared across the whole block (a local such as u_ and
            # the derivatives that use it); locals stay symbols in the later expressions (no
            # flattening of u_ into them), and every statement is emitted once all it reads is
            # set: temporaries and locals in dependency order, then the array outputs in order
            repl, red = _cse([sp.sympify(e) for _, e in block])
            ren = {}
            for s_, _ in repl:
                ren[s_] = sp.Symbol(f"_t{tmp[0]}")
                tmp[0] += 1
            locals_ = {sp.Symbol(t_, real=True) for t_, _ in block if "[" not in t_}
            pending = [(ren[s_].name, e.xreplace(ren), True) for s_, e in repl]
            pending += [(t_, sp.sympify(e).xreplace(ren), "[" not in t_) for (t_, _), e in zip(block, red)]
            defined = set()
            emitted = [False] * len(pending)
            tmp_names = {ren[s_] for s_, _ in repl}
            # each statement's reads, once (they do not change while emitting); then always emit
            # the first statement not yet emitted whose reads are all set — the scan starts at
            # the first one not yet emitted (the same order as rescanning from the top, without
            # its quadratic cost on definitions with hundreds of states)
            needs_of = [{q for q in e.free_symbols if q in tmp_names or q in locals_} for _, e, _ in pending]
            first = 0
            while first < len(pending):
                k_ = first
                while k_ < len(pending) and (emitted[k_] or not needs_of[k_] <= defined):
                    k_ += 1
                if k_ == len(pending):
                    raise RuntimeError("codegen: circular dependency between locals")
                name, e, is_local = pending[k_]
                if name.startswith("_t") and is_local and sp.Symbol(name) in tmp_names:
                    plan.append(("decl", depth, name, e))
                    defined.add(sp.Symbol(name))
                else:
                    plan.append(("asg", depth, name, e))
                    if is_local:
                        defined.add(sp.Symbol(name, real=True))
                emitted[k_] = True
                while first < len(pending) and emitted[first]:
                    first += 1
            block.clear()

        for item in self.body:
            tag = item[0]
            if tag == "if":
                flush()
                plan.append(("if", depth, sp.sympify(item[1])))
                depth += 1
            elif tag == "else":
                flush()
                depth -= 1
                plan.append(("else", depth))
                depth += 1
            elif tag == "end":
                flush()
                depth -= 1
                plan.append(("end", depth))
            else:
                block.append(item)
        flush()
        self._plan_cache = plan
        return plan

    def _render(self, printer, lang):
        py = lang == "py"
        lines = []
        for st in self._plan():
            tag = st[0]
            if tag == "load":
                lines.append(f"{st[1]} = {st[2]}" if py else f"const double {st[1]} = {st[2]};")
                continue
            ind = "    " * st[1]
            if tag == "decl":
                e = printer.doprint(st[3])
                lines.append(ind + (f"{st[2]} = {e}" if py else f"const double {st[2]} = {e};"))
            elif tag == "asg":
                e = printer.doprint(st[3])
                lines.append(ind + (f"{st[2]} = {e}" if py else f"{st[2]} = {e};"))
            elif tag == "if":
                cond = printer.doprint(st[2])
                lines.append(ind + (f"if {cond}:" if py else f"if ({cond}) {{"))
            elif tag == "else":
                lines.append(ind + ("else:" if py else "} else {"))
            elif not py:   # end
                lines.append(ind + "}")
        return lines

    def python(self) -> str:
        lines = self._render(_NUMBA, "py")
        head = f"def {self.name}(t, y, p, w, dy, out):"
        doc = [f'    """{self.doc}"""'] if self.doc else []
        return "\n".join([head, *doc, *("    " + ln for ln in lines), "    return", ""])

    def c_body(self) -> list:
        """C statements (the C exporter supplies the surrounding function)."""
        return self._render(_C, "c")


HEADER = '''"""Generated by frictionlab.symbolic.codegen (version {version}) — do not edit.

{doc}
"""
# compiled-in helpers: {deps}
import math
from numba import cfunc, types
from frictionlab.symbolic.runtime import sgn as _sgn, desired as _desired, disturbance as _disturbance, carray as _carray

_P = types.CPointer(types.float64)
SIG = types.void(types.float64, _P, _P, _P, _P, _P)
'''

FOOTER = '''
_COMPILED = {}


def address(name):
    """Address of the compiled C-callable ``name`` (compiled on first use, cached on disk)."""
    f = _COMPILED.get(name)
    if f is None:
        f = _COMPILED[name] = cfunc(SIG, cache=True, error_model="numpy")(globals()[name])
    return f.address
'''


def _deps_hash() -> str:
    """Hash of the source of the helpers compiled into every generated kernel (runtime,
    trajectories): numba's cache does not see changes in called modules, the file name does."""
    from .. import disturbances, trajectories
    from . import runtime

    h = hashlib.sha256()
    for mod in (runtime, trajectories, disturbances):
        h.update(Path(mod.__file__).read_bytes())
    return h.hexdigest()[:16]


def build_module(functions: list, doc: str = "", extra_source: str = ""):
    """Write (if new) and import the module holding ``functions``; returns the module.

    The module name is ``flgen_<hash of its text>``: the same definition always maps to the
    same file, whose numba cache then holds the machine code.
    """
    src = HEADER.format(version=GENERATOR_VERSION, doc=doc.replace('"""', "'''"), deps=_deps_hash()) + "\n" + extra_source + "\n"
    src += "\n\n".join(f.python() for f in functions) + FOOTER
    key = hashlib.sha256(src.encode()).hexdigest()[:20]
    name = f"flgen_{key}"
    with _LOCK:
        mod = _MODULES.get(name)
        if mod is not None:
            return mod
        d = cache_dir()
        path = d / f"{name}.py"
        if not path.exists() or path.read_text() != src:
            fd, tmp = tempfile.mkstemp(dir=d, suffix=".tmp")
            with os.fdopen(fd, "w") as fh:
                fh.write(src)
            os.replace(tmp, path)
        return import_generated(d, name)
