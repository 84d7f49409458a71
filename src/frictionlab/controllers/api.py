"""The controller API: every controller — built-in or a user's — is a :class:`Controller`
whose ``define(self, b)`` writes the law once, as sympy expressions.

A PD on the filtered error r = ė + λe (3.4) with inertia feed-forward::

    import frictionlab as fl

    class MyPD(fl.Controller):
        type = "my-pd"
        equations = "u = -k1 r + m_ff xr_dd"

        def define(self, b):
            lam = b.param("lambda", 5.0, "1/s", positive=True, doc="error filter (3.4)")
            k1 = b.param("k1", 50.0, "N·s/m", positive=True)
            m_ff = b.param("m_ff", 0.0, "kg", nonneg=True)
            e, ed, r, xr_dd = b.errors(lam)            # (3.2)-(3.5)
            b.output(-k1 * r + m_ff * xr_dd)

Inputs (SI): ``b.t``, the measured ``b.x``, ``b.v``, the desired ``b.xd``, ``b.vd``, ``b.ad``,
the control ``b.u`` itself (for observers driven by u).  States: ``b.state("zhat", stiff=True,
scale=1e-5)`` with ``b.derivative(zhat, ...)``.  Options (structural, e.g. sgn vs tanh):
``b.option("robust", "sgn", choices=("sgn", "tanh"))``.  Known plant values as defaults:
``b.plant.value("sigma0")``.  A scenario names a user controller as
``[controller] type = "path/to/file.py:MyPD"``; in Python ``fl.simulate(sc, controller=MyPD)``.

The engine compiles the generated code once per structure (cached on disk); a parameter value
never recompiles.  The same expressions give the C code of the digital controller and the
symbolic proofs.
"""
from __future__ import annotations

from ..config import Section
from ..errors import ConfigError
from ..plugins import user_code
from ..symbolic.builder import Builder, Definition, PlantInfo
from .channels import DerivedChannels


def tracking_errors(x, v, xd, vd, ad, lam):
    """(e, ė, r, ẍ_r) of (3.2)–(3.5): e = x − x_d, ė = ẋ − ẋ_d, r = ė + λe, ẍ_r = ẍ_d − λė.

    Pure arithmetic: works on floats and on sympy symbols (the plant module compiles it).
    """
    e = x - xd
    ed = v - vd
    return e, ed, ed + lam * e, ad - lam * ed


class ControllerBuilder(Builder):
    """A :class:`Builder` with the controller conveniences (tracking errors, plant knowledge)."""

    def errors(self, lam):
        """(e, ė, r, ẍ_r) of (3.2)–(3.5) on the measured x, ẋ and the desired trajectory; λ is
        recorded (``extras["lambda"]``) so that a run's result carries the same r."""
        self.extras["lambda"] = lam
        return tracking_errors(self.x, self.v, self.xd, self.vd, self.ad, lam)

    @property
    def F_true(self):
        """Oracle: the plant's true friction force (N) — not measurable; flags the design."""
        return self.inputs.F_true

    @property
    def m_true(self):
        """Oracle: the plant's true mass (kg)."""
        return self.inputs.m_true


class Controller:
    """Base class of controllers (see the module docstring).

    Attributes
    ----------
    type : str
        Scenario name (``controller.type``).
    equations : str
        Chapter equation numbers of the law.
    description : str
        One line.
    derived : str or None
        The built-in channels it derives after a run, by name in
        :data:`frictionlab.controllers.channels.DERIVED` (a plugin overrides :meth:`channels`).
    """

    type: str = ""
    equations: str = ""
    description: str = ""
    derived: str | None = None

    def stored_channels(self):
        """What stands in for this controller's :meth:`channels` in a stored scenario
        (:mod:`frictionlab.sim.warm`): None when it derives none, the built-in
        :class:`~frictionlab.controllers.channels.DerivedChannels` it names, or False when a
        subclass computes them in its own method (such a scenario is not stored)."""
        if type(self).channels is not Controller.channels:
            return False
        return DerivedChannels(self.derived) if self.derived else None

    def define(self, b: ControllerBuilder) -> None:
        """Declare the law through ``b`` (a subclass writes it; the base class has none)."""
        raise ConfigError(f"{type(self).__name__} defines no law: subclass frictionlab.Controller and write "
                          f"define(self, b) (see help(frictionlab.Controller))")

    def channels(self, ch: dict, d: Definition) -> dict:
        """Extra result channels computed from the recorded ones (e.g. ‖W‖); default: the
        built-in function :attr:`derived` names (:mod:`frictionlab.controllers.channels`), or none."""
        return DerivedChannels(self.derived).channels(ch, d) if self.derived else {}

    def build(self, section: Section | dict | None = None, plant: PlantInfo | None = None,
              prefix: str = "ct_") -> Definition:
        """Run :meth:`define` on the values of ``section`` for ``plant``."""
        if not isinstance(section, Section):
            section = Section("controller", dict(section or {}))
        b = ControllerBuilder("controller", section, prefix=prefix, plant=plant)
        with user_code(self, "define"):
            self.define(b)
        return b.finish("controller", self.type or type(self).__name__, type(self))
