"""A build's parameter object (DataclassModel.define → ModelParams.declared) is the object the
validating constructor gives for the same values, for every built-in model, and a build's rule
text is the same whether printed or remembered."""
import pytest

from frictionlab.config import Section
from frictionlab.errors import ConfigError
from frictionlab.models.api import DataclassModel
from frictionlab.models.registry import get_spec, model_names

BUILTIN = [n for n in model_names() if isinstance(get_spec(n), DataclassModel)]


@pytest.mark.parametrize("name", BUILTIN)
def test_the_builds_parameter_object_is_the_constructors(name):
    model = get_spec(name)
    cls = model.params_class
    numeric = {k: v for k, v in model.defaults.items() if isinstance(v, float) and v > 0}
    for values in ({}, {k: v * 1.25 for k, v in list(numeric.items())[:2]}):
        try:
            d = model.build(Section("friction", dict(values)))
        except ConfigError:
            continue                      # a scaled pair that breaks one of the model's rules
        obj = d.info["params_object"]
        built = cls(**{k: getattr(obj, k) for k in cls.FIELDS})
        assert type(obj) is cls and obj == built and repr(obj) == repr(built)
        for k, v in values.items():
            assert getattr(obj, k) == v


def test_lugre_rule_text_and_check_are_those_of_every_build():
    model = get_spec("lugre")
    first = model.build(Section("friction", {"fs": 1.4})).requires[0]
    again = model.build(Section("friction", {"fs": 1.6})).requires[0]
    assert first.text == again.text == "fs >= fc"
    with pytest.raises(ConfigError, match=r"friction.fs must be >= fc, got fs=0.5 < fc=1.0"):
        model.build(Section("friction", {"fs": 0.5}))
