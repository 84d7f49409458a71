"""The lazy command table of the CLI matches the modules' own registration."""
import argparse
import importlib

from frictionlab import cli

from .fresh_python import run_fresh


def test_command_table_matches_the_registered_commands():
    for mod in cli.COMMAND_MODULES:
        p = argparse.ArgumentParser()
        sub = p.add_subparsers(dest="command")
        importlib.import_module(mod).register(sub)
        for action in sub._choices_actions:
            assert action.dest in cli.COMMANDS, f"{mod} registers {action.dest!r}, missing from cli.COMMANDS"
            m, help_ = cli.COMMANDS[action.dest]
            assert m == mod and help_ == action.help, (action.dest, help_, action.help)
    full = cli.build_parser("*")
    listed = [a.dest for a in full._subparsers._group_actions[0]._choices_actions]
    assert listed == list(cli.COMMANDS)


def test_help_imports_no_heavy_module():
    code = ("import sys, io, contextlib\nfrom frictionlab.cli import main\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n"
            "    try:\n        main(['--help'])\n    except SystemExit:\n        pass\n"
            "heavy = [m for m in ('numba', 'sympy', 'numpy', 'scipy', 'dask', 'distributed', 'matplotlib', 'pandas')"
            " if m in sys.modules]\nprint(','.join(heavy))")
    heavy = run_fresh(code, timeout=120).strip()
    assert heavy == "", f"`frictionlab --help` imported {heavy}"


def test_scenarios_lists_every_builtin_with_its_whole_description(capsys):
    import frictionlab as fl

    assert cli.main(["scenarios"]) == 0
    out = capsys.readouterr().out
    names = [line.split()[0] for line in out.splitlines() if line and not line.startswith(" ")]
    # the self-contained scenarios and the data scenarios (emps/…), in path order
    from frictionlab.scenarios.loader import data_scenario_names
    assert names == sorted(fl.builtin_names() + data_scenario_names())
    text = " ".join(line[25:].strip() for line in out.splitlines())
    for name in fl.builtin_names():
        desc = " ".join(fl.scenario(name).get("meta.description", "").split())
        assert desc in text, name   # nothing cut mid-word
    for name in data_scenario_names():   # these need their data to load; the listing says which
        line = next(ln for ln in out.splitlines() if ln.startswith(name + " "))
        assert "[reads DATA_EMPS.mat" in line, line


def test_models_table_keeps_every_description_whole(capsys):
    from frictionlab.models.cli import describe_models

    assert cli.main(["models"]) == 0
    out = capsys.readouterr().out
    cells = " ".join(part.strip() for line in out.splitlines() for part in line.split("│")[4:5])
    for m in describe_models():
        assert " ".join(m["description"].rstrip(".").split()) in " ".join(cells.split()), m["name"]
        for p in m["parameters"]:
            assert f"{p['name']} [{p['unit'] or '-'}]" in out      # units survive rich's markup


def test_a_run_on_the_engine_imports_no_reference_or_table_library():
    """`frictionlab run` on the engine never needs scipy.integrate/optimize/signal/stats, pandas,
    matplotlib or dask: each would add to every run's start-up (docs/engine.md, "Start-up")."""
    code = ("import sys, io, contextlib\nfrom frictionlab.cli import main\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n    rc = main(['run', 'paper/lugre-1', '--json'])\n"
            "heavy = [m for m in ('scipy.integrate', 'scipy.optimize', 'scipy.signal', 'scipy.stats', 'pandas',"
            " 'matplotlib', 'dask', 'distributed', 'optuna') if m in sys.modules]\nprint(rc, ','.join(heavy))")
    stdout = run_fresh(code, timeout=600)
    assert stdout.split() == ["0"], f"`frictionlab run` imported {stdout.strip()}"
