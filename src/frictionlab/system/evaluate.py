"""A friction model's compiled kernels, outside a closed loop (plots, experiments, fits).

:class:`FrictionKernel` wraps the kernels :mod:`frictionlab.system` generates from a
model's definition — the very code the engine runs in the plant — with vectorised evaluation:

>>> from frictionlab.system.evaluate import FrictionKernel
>>> k = FrictionKernel.of("gaussian", {"fs": 2.0})
>>> float(k.force(1e-3))                      # doctest: +SKIP
1.3682...

Addresses (for compiled callers, :mod:`frictionlab.sim.ffi`): ``fr_eval`` (F and ṡ at given
x, ẋ, u and states), ``fr_rate`` (Ḟ along a motion), ``pl_rhs`` (mass m ẍ = u − F with a held
force), plus the stick/slip ``pl_events``/``pl_jump`` of static models with stiction.

:func:`kernel_of` turns anything that names a friction model — a parameter object such as
``LuGre()`` or ``Gaussian(fs=2)``, a registry name, ``"file.py:Class"``, a ``(name, values)``
pair, a :class:`~frictionlab.models.api.FrictionModel` or a definition — into its kernel
(cached per value set), so that every caller outside the loop (the parameter objects'
``force()``, :mod:`frictionlab.sim.motion`, the experiments, the identification, the plots)
evaluates the same generated code as the engine.
"""
from __future__ import annotations

import numpy as np
from .. import _numba_cache  # noqa: F401 - before numba: the package-wide stamp of its cache
from numba import njit

from ..config import Section
from ..errors import ConfigError, ParameterError
from ..models.api import FrictionModel, register_kernel_of, without_load
from ..models.registry import MODELS, resolve
from ..sim.ffi import call
from ..symbolic.builder import Definition
from .assemble import get_system
from .slots import NOUT, NW, O_F, W_A, W_DIR, W_U, W_UDOT, W_VM, W_XM


@njit(cache=True)
def _loop(addr, p, x, v, a, u, udot, S, F, dS):
    """F[i] = the kernel's output and dS[i, :] its state derivative at (x[i], v[i], ẍ = a[i],
    u[i], u̇ = udot[i], S[i, :]), through the kernel at ``addr``."""
    w = np.zeros(NW)
    out = np.zeros(NOUT)
    ns = S.shape[1]
    s = np.zeros(max(1, ns))
    ds = np.zeros(max(1, ns))
    for i in range(x.shape[0]):
        w[W_XM] = x[i]
        w[W_VM] = v[i]
        w[W_A] = a[i]
        w[W_U] = u[i]
        w[W_UDOT] = udot[i]
        for j in range(ns):
            s[j] = S[i, j]
        call(addr, 0.0, s, p, w, ds, out)
        F[i] = out[0]
        for j in range(ns):
            dS[i, j] = ds[j]


@njit(cache=True)
def _eval(addr, p, x, v, u, S, F, dS):
    """F[i] and dS[i, :] at (x[i], v[i], u[i], S[i, :]) through the kernel at ``addr``."""
    z = np.zeros(x.shape[0])
    _loop(addr, p, x, v, z, u, z, S, F, dS)


@njit(cache=True)
def _rate(addr, p, x, v, a, u, udot, S, R):
    """Ḟ[i] along x' = v[i], x'' = a[i], u' = udot[i] at states S[i, :]."""
    _loop(addr, p, x, v, a, u, udot, S, R, np.empty_like(S))


@njit(cache=True)
def _expr(addr, p, x, v, u, S, F, dS):
    """F[i] as written (sgn 0 = 0) and dS[i, :]: the plant kernel ``pl_rhs`` in slip mode with
    the direction of motion w[W_DIR] = sgn v[i] (so sgn ẋ → dir is the identity)."""
    w = np.zeros(NW)
    out = np.zeros(NOUT)
    ns = S.shape[1]
    y = np.zeros(2 + ns)
    dy = np.zeros(2 + ns)
    for i in range(x.shape[0]):
        y[0] = x[i]
        y[1] = v[i]
        for j in range(ns):
            y[2 + j] = S[i, j]
        w[W_U] = u[i]
        w[W_DIR] = 1.0 if v[i] > 0.0 else (-1.0 if v[i] < 0.0 else 0.0)
        call(addr, 0.0, y, p, w, dy, out)
        F[i] = out[O_F]
        for j in range(ns):
            dS[i, j] = dy[2 + j]


class FrictionKernel:
    """Compiled kernels of one friction definition, with vectorised evaluation.

    Parameters
    ----------
    definition : Definition
        A friction model's definition (``model.build(values)``).
    m : float
        Mass for the ``pl_rhs`` kernel, kg.
    """

    def __init__(self, definition, m: float = 1.0):
        if getattr(definition, "kind", None) != "friction":
            raise ParameterError(f"FrictionKernel needs a friction definition, got {type(definition).__name__}")
        self.definition = definition
        self.system = get_system(definition)
        self.m = float(m)
        self.p = self.system.params(definition, None, self.m, 1, np.zeros(6))
        self.n_states = len(definition.states)

    def with_mass(self, m: float) -> "FrictionKernel":
        """The same model with mass ``m`` (kg) in the plant kernel (no code generation)."""
        return self if float(m) == self.m else FrictionKernel(self.definition, m)

    @property
    def stick(self) -> bool:
        """True when the force jumps at ẋ = 0: the plant sticks and slips (``pl_events``/``pl_jump``)."""
        return self.system.stick

    @property
    def scale(self) -> np.ndarray:
        """Typical magnitude of each friction state (the definition's ``scale``)."""
        return self.definition.scale

    @classmethod
    def of(cls, name: str, values: dict | None = None, m: float = 1.0) -> "FrictionKernel":
        """Kernel of the registered (or ``file.py:Class``) model ``name`` with ``values``."""
        return cls(resolve(name).build(dict(values or {})), m)

    def address(self, kernel: str) -> int:
        return self.system.address(kernel)

    def _states(self, x, v, states):
        n = x.size
        if states is None:
            hook = self.definition.info.get("static_states")
            if hook is not None:
                return np.ascontiguousarray(np.column_stack([np.broadcast_to(c, x.shape) for c in hook(x, v)]),
                                            dtype=np.float64).reshape(n, self.n_states)
            return np.zeros((n, self.n_states))
        S = np.asarray(states, dtype=np.float64)
        if S.ndim == 1 and self.n_states == 1 and S.size == n:
            S = S[:, None]
        return np.array(np.broadcast_to(S, (n, self.n_states)), dtype=np.float64)   # a writeable copy

    def evaluate(self, v, x=0.0, u=0.0, states=None):
        """(F in N, ṡ) at velocity ``v`` (m/s), position ``x`` (m), applied force ``u`` (N) and
        friction states (default zero; the presliding models take x as their displacement).

        At ẋ = 0 a model with stiction returns the force of constraint clip(u, F(0⁻), F(0⁺)).
        """
        return self._pointwise(_eval, "fr_eval", v, x, u, states)

    def force(self, v, x=0.0, u=0.0, states=None):
        """F in N (see :meth:`evaluate`); a float for scalar input."""
        F, _ = self.evaluate(v, x, u, states)
        return F if F.ndim else float(F)

    def expression(self, v, x=0.0, u=0.0, states=None):
        """F in N exactly as the definition writes it — sgn 0 = 0, no force of constraint at rest
        (that is :meth:`force`) — through the plant kernel ``pl_rhs`` in slip mode with the
        direction of motion sgn ẋ; a float for scalar input.  Arguments as in :meth:`evaluate`."""
        F, _ = self._expression(v, x, u, states)
        return F if F.ndim else float(F)

    def _expression(self, v, x=0.0, u=0.0, states=None):
        return self._pointwise(_expr, "pl_rhs", v, x, u, states)

    def _pointwise(self, loop, kernel: str, v, x, u, states):
        """(F, ṡ) of the compiled ``loop`` over the kernel named ``kernel`` at every broadcast point."""
        vv, xx, uu = np.broadcast_arrays(np.asarray(v, float), np.asarray(x, float), np.asarray(u, float))
        shape = vv.shape
        fv, fx, fu = (np.array(a.ravel(), dtype=np.float64) for a in (vv, xx, uu))
        S = self._states(fx, fv, states)
        F = np.empty(fv.size)
        dS = np.empty((fv.size, self.n_states))
        loop(self.address(kernel), self.p, fx, fv, fu, S, F, dS)
        return F.reshape(shape), dS.reshape(shape + (self.n_states,))

    def steady_state(self, v, iters: int = 60):
        """Sliding steady state at constant velocity ``v`` (m/s): (F_ss in N, s_ss), from ṡ = 0
        solved by Newton's method on the compiled ṡ (finite-difference slopes), started from zero
        states or from the definition's ``info["steady_guess"](v)`` (shape (N, n_states)); static models
        return their sliding force (:meth:`expression`: inside Karnopp's band too).  Any shape of
        ``v`` is flattened: F_ss has shape (N,), s_ss (N, n_states)."""
        v = np.atleast_1d(np.asarray(v, float)).ravel()
        if self.n_states == 0:
            return self._expression(v)[0], np.zeros((v.size, 0))
        guess = self.definition.info.get("steady_guess")    # a model's closed-form start (GMS)
        S = np.zeros((v.size, self.n_states)) if guess is None else \
            np.array(np.broadcast_to(guess(v), (v.size, self.n_states)), dtype=np.float64)
        for _ in range(iters):
            _, d0 = self.evaluate(v, states=S)
            J = np.empty((v.size, self.n_states, self.n_states))
            for j in range(self.n_states):
                h = 1e-7 * np.maximum(np.abs(S[:, j]), self.definition.states[j].scale)
                Sp = S.copy()
                Sp[:, j] += h
                _, dp = self.evaluate(v, states=Sp)
                J[:, :, j] = (dp - d0) / h[:, None]
            ok = np.abs(np.linalg.det(J)) > 0
            step = np.zeros_like(S)
            step[ok] = np.linalg.solve(J[ok], -d0[ok][..., None])[..., 0]
            S = S + step
            if np.all(np.abs(step) <= 1e-14 * np.maximum(1e-300, np.abs(S)) + 1e-30):
                break
        F, _ = self._expression(v, states=S)
        return F, S

    def extra(self, name: str):
        """A named sub-expression of the definition (``b.extras[name]``, e.g. LuGre's ``alpha``)
        as a numpy function ``f(x, v, u=0, t=0, states=None)`` with this kernel's values —
        sympy's ``lambdify`` of the very expression the generated code contains."""
        import sympy as sp

        d = self.definition
        if name not in d.extras:
            raise ParameterError(f"model {d.type!r} has no sub-expression {name!r}; it has: "
                                 f"{', '.join(d.extras) or 'none'}")
        cache = self.__dict__.setdefault("_extras", {})
        f = cache.get(name)
        if f is None:
            i = d.inputs
            args = [i.x, i.v, i.u, i.t, *d.state_symbols, *d.param_symbols]
            raw = sp.lambdify(args, sp.sympify(d.extras[name]), "numpy")
            pv = list(d.param_values)
            ns = self.n_states

            def f(x, v, u=0.0, t=0.0, states=None, raw=raw, pv=pv, ns=ns):
                S = np.zeros(ns) if states is None else np.asarray(states, float)
                out = raw(np.asarray(x, float), np.asarray(v, float), u, t, *(S[..., j] for j in range(ns)), *pv)
                out = np.broadcast_to(out, np.broadcast(np.asarray(x), np.asarray(v)).shape).astype(float)
                return out if out.ndim else float(out)

            cache[name] = f
        return f

    def levels(self) -> tuple:
        """(fs_level, fc_level) in N: the break-away and the sliding (Coulomb) force levels that
        scale force programmes (experiments, plots).

        The definition's ``info["fs_level"]``, ``info["fc_level"]`` when it states them (LuGre:
        fs, fc; Dahl: fc, fc); otherwise read off the model: fs_level = the larger of the
        break-away force F(0⁺) (the force of constraint at rest under a large push) and
        F_ss(10⁻¹² m/s), fc_level = min F_ss(ẋ) over ẋ ∈ [10⁻¹², 10] m/s (the bottom of the
        Stribeck curve); both 0 when F(0⁺) is below 10⁻⁶ of the largest F_ss (a viscous model
        has no break-away force).  A load-dependent form (``load`` option) has the levels of its
        model at no load.
        """
        info = self.definition.info
        if "fs_level" in info and "fc_level" in info:
            return float(info["fs_level"]), float(info["fc_level"])
        if info.get("load"):            # a load-dependent form: the levels at no load
            return FrictionKernel(without_load(self.definition), self.m).levels()
        v = np.logspace(-12.0, 1.0, 521)
        F, _ = self.steady_state(v)
        F = np.where(np.isfinite(F), F, np.nan)
        brk = self.force(0.0, u=1e300) if self.stick else -np.inf
        fs = max(float(brk), float(F[0]))
        fc = float(np.nanmin(F))
        if not fs > 1e-6 * float(np.nanmax(np.abs(F))):     # F(0⁺) = 0: no break-away force (viscous)
            fs = fc = 0.0
        return fs, fc

    def linear_states(self) -> bool:
        """True when ṡ is affine in the states at fixed (x, ẋ, u): every ∂²ṡ_i/∂s_j∂s_k is 0
        as differentiated (no simplification: a False may be conservative) — LuGre's
        ż = ẋ − α|ẋ| z (2.27) is; Dahl's (2.22) with its |·|^α is not as written.  Then the exponential update of :func:`~frictionlab.sim.motion.sampled_force`
        is exact."""
        import sympy as sp

        d = self.definition
        syms = d.state_symbols
        for e in d.derivs:
            e = sp.sympify(e)
            for a in syms:
                da = sp.diff(e, a)
                if any(sp.diff(da, b) != 0 for b in syms):     # structurally: no simplify
                    return False
        return True

    def rate(self, x, v, a, states, u=0.0, udot=0.0):
        """Ḟ (N/s) along a motion: velocity v, acceleration a, states, force u and its rate."""
        arrs = np.broadcast_arrays(*(np.asarray(q, float) for q in (x, v, a, u, udot)))
        flat = [np.array(q.ravel(), dtype=np.float64) for q in arrs]
        S = self._states(flat[0], flat[1], states)
        R = np.empty(flat[0].size)
        _rate(self.address("fr_rate"), self.p, flat[0], flat[1], flat[2], flat[3], flat[4], S, R)
        return R.reshape(arrs[0].shape) if arrs[0].ndim else float(R[0])


def require_dynamic(kernel: FrictionKernel, what: str) -> None:
    """ParameterError unless the model has states (experiments that need presliding dynamics)."""
    if kernel.n_states == 0:
        raise ParameterError(f"{what} needs a dynamic friction model (with states); "
                             f"{kernel.definition.type!r} is static")


# ------------------------------------------------------------------------- anything → kernel
_CACHE: dict = {}
_CACHE_MAX = 512


def _spec_of_params(obj):
    """The registry entry whose ``params_class`` is ``type(obj)``, or None."""
    for spec in MODELS.values():
        if getattr(spec, "params_class", None) is type(obj):
            return spec
    return None


def _field_values(obj) -> dict:
    import dataclasses

    return {f.name: getattr(obj, f.name) for f in dataclasses.fields(obj) if f.init}


def definition_of(model, values: dict | None = None):
    """The friction definition named by ``model`` (see :func:`kernel_of`)."""
    import dataclasses

    if isinstance(model, Definition):
        if model.kind != "friction":
            raise ParameterError(f"model must be a friction definition, got a {model.kind!r} definition")
        return model.with_values(**values) if values else model
    if isinstance(model, tuple) and len(model) == 2 and isinstance(model[0], str):
        return definition_of(model[0], {**dict(model[1] or {}), **dict(values or {})})
    if isinstance(model, str):
        return build_definition({"model": model, **dict(values or {})})
    if isinstance(model, type) and issubclass(model, FrictionModel):
        model = model()
    if isinstance(model, FrictionModel):
        return model.build(dict(values or {}))
    if hasattr(model, "friction_definition") and not isinstance(model, type):   # LIPModel, RBFNetwork
        d = model.friction_definition()
        return d.with_values(**values) if values else d
    if dataclasses.is_dataclass(model) and not isinstance(model, type):
        spec = _spec_of_params(model)
        if spec is not None:
            return spec.build({**_field_values(model), **dict(values or {})})
    raise ParameterError(
        f"model must be a friction model (a parameter object such as LuGre(), a name, 'file.py:Class', "
        f"(name, values), a FrictionModel or a definition), got {type(model).__name__}")


def build_definition(values: dict):
    """The definition of ``values = {"model": NAME or "file.py:Class", key: value …}`` — the
    ``[friction]`` table of a scenario; an unknown key is a ConfigError naming ``friction.<key>``."""
    values = dict(values)
    name = values.pop("model", "lugre")
    if not isinstance(name, str):
        raise ConfigError(f"friction.model must be a string, got {name!r}")
    try:
        model = resolve(name)
    except ParameterError as exc:
        raise ConfigError(f"friction.model = {name!r}: {exc}") from None
    sec = Section("friction", values)
    d = model.build(sec)
    sec.done()
    return d


def _key(model, m):
    """A hashable cache key for ``model`` (None when it has none: built afresh every time)."""
    import dataclasses

    try:
        if isinstance(model, str):
            return ("name", model, m)
        if isinstance(model, tuple) and len(model) == 2 and isinstance(model[0], str):
            return ("pair", model[0], tuple(sorted((k, repr(v)) for k, v in dict(model[1] or {}).items())), m)
        if dataclasses.is_dataclass(model) and not isinstance(model, type) and _spec_of_params(model) is not None:
            return ("params", type(model), tuple((k, repr(v)) for k, v in _field_values(model).items()), m)
        if hasattr(model, "friction_definition") and not isinstance(model, type):
            return ("object", type(model), model, m) if hash(model) is not None else None
    except TypeError:
        return None
    return None


def kernel_of(model, m: float = 1.0) -> FrictionKernel:
    """The :class:`FrictionKernel` of ``model`` with mass ``m`` (kg) in its plant kernel.

    ``model`` is a :class:`FrictionKernel` (returned with mass ``m``), a definition, a
    :class:`~frictionlab.models.api.FrictionModel` (instance or class, at its defaults), a
    registered name or ``"file.py:Class"`` (defaults), a ``(name, {key: value})`` pair, or the
    parameter object of a registered model (``LuGre()``, ``Dahl(sigma=5e4)``, ``Gaussian()`` —
    built with its field values), or any object with a ``friction_definition()`` method
    (:class:`~frictionlab.models.lip.LIPModel`, :class:`~frictionlab.models.rbf.RBFNetwork`).  Kernels of names, pairs and parameter objects are cached, so
    a repeated call costs a dictionary look-up; new values never generate code (only a new
    structure does).
    """
    if isinstance(model, FrictionKernel):
        return model.with_mass(m)
    key = _key(model, float(m))
    if key is not None:
        k = _CACHE.get(key)
        if k is not None:
            return k
    k = FrictionKernel(definition_of(model), m)
    if key is not None:
        if len(_CACHE) >= _CACHE_MAX:
            _CACHE.clear()
        _CACHE[key] = k
    return k


register_kernel_of(kernel_of)
