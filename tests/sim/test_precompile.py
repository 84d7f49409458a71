"""``make install`` compiles the steppers once (frictionlab.sim.precompile): its runs must cover
every stepper a built-in scenario runs, and the fixed-grid one."""
from frictionlab.scenarios.loader import builtin_names, compile_scenario, scenario
from frictionlab.sim import precompile


def _stepper(setup) -> str:
    """The compiled entry point a run of ``setup`` calls (frictionlab.sim.run, steppers.driver.run)."""
    s = setup.sim
    if s["loop"] != "continuous":
        return "sampled"
    return "dense" if s["step"] == "adaptive" and s["integrator"] in ("radau", "auto") else "grid"


def test_the_install_runs_cover_every_stepper_of_the_builtin_scenarios():
    used = {_stepper(compile_scenario(scenario(n))) for n in builtin_names()}
    covered = {_stepper(compile_scenario(scenario(n).with_overrides(ov))) for n, _, ov in precompile.RUNS}
    assert used <= covered
    assert covered == {"dense", "sampled", "grid"}


def test_a_model_is_evaluated_as_plot_model_does():
    # 9 velocities of the sampled state update, 5 output times of the prescribed motion
    assert precompile._model_curves("lugre") == 9 + 5
