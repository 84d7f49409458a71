"""Command-line interface: a thin layer that parses, calls the API and prints.

Each command group lives next to the code it drives and exposes ``register(subparsers)``;
the handler it sets (``func``) receives the parsed namespace and returns an exit code.
Only the module of the command being run is imported (``frictionlab --help`` lists the commands
from :data:`COMMANDS` without importing numba, sympy, dask or matplotlib).

Everything that goes wrong is one line on stderr, never a traceback:

* any :class:`~frictionlab.errors.FrictionlabError` → ``frictionlab: error: …``, exit 2; a user's
  plugin that fails (:class:`~frictionlab.errors.PluginError`) names its file and line there, and
  ``--debug`` (anywhere on the line) or ``FRICTIONLAB_DEBUG=1`` prints the traceback before it;
* an output path that cannot be written → the same, checked before any work starts
  (:data:`OUTPUTS`, :func:`frictionlab.outpath.check_output`);
* Ctrl-C → ``frictionlab: interrupted``, exit 130 (also inside compiled loops,
  :mod:`frictionlab.interrupt`);
* a closed stdout (``frictionlab run … --json | head -c 1``) → quiet, exit 141.
"""
from __future__ import annotations

import argparse
import importlib
import os
import sys

from .errors import FrictionlabError

#: every sub-command: its module (with ``register(subparsers)``) and its one-line help — the
#: help texts must equal the ones the modules register (tests/test_cli_startup.py checks it)
COMMANDS = {
    "models": ("frictionlab.models.cli", "list the friction models with equations, units and defaults"),
    "plot-model": ("frictionlab.models.cli", "plot a model's friction characteristic F(v) (and hysteresis), computed by its generated kernels"),
    "experiment": ("frictionlab.experiments.cli", "run a canonical friction experiment (LuGre (4.1) by default)"),
    "run": ("frictionlab.sim.cli", "simulate one scenario (built-in name or TOML path)"),
    "scenarios": ("frictionlab.sim.cli", "list the built-in scenarios"),
    "plot": ("frictionlab.sim.cli", "plot a saved run (RUN.npz or a run --out folder): error, control, "
                                    "estimates, friction"),
    "reproduce": ("frictionlab.report.cli", "re-run the chapter's Section 4: figures 4.1-4.21, metrics, claims, "
                                            "report.html"),
    "identify": ("frictionlab.identify.cli", "identify friction parameters from measured data (IDIM-LS, Stribeck, "
                                             "LuGre)"),
    "replay": ("frictionlab.servo.cli", "replay a servo model (servo.toml) on measured servo logs: simulated angle "
                                        "and error per log"),
    "sweep": ("frictionlab.sweep.cli", "parameter grid or Monte Carlo robustness study on Dask (resumable)"),
    "study": ("frictionlab.study.cli", "studies over many simulations (sample-rate, emps, tuned)"),
    "tune": ("frictionlab.tune.cli", "tune a design's gains for its own loop (optuna; nominal or robust over Monte "
                                     "Carlo plants)"),
    "export": ("frictionlab.export.cli", "export a scenario's digital controller (C) or its LuGre plant (MuJoCo)"),
}
#: kept for code that listed the command modules
COMMAND_MODULES = list(dict.fromkeys(m for m, _ in COMMANDS.values()))

#: what each command writes: (argument, "dir" | "file", accepted suffixes, default when not given)
OUTPUTS = {
    "run": [("out", "dir", None, None)],
    "reproduce": [("out", "dir", None, None)],
    "experiment": [("out", "dir", None, "frictionlab-output/experiments")],
    "plot-model": [("out", "file", (".png", ".pdf", ".svg"), None)],
    "plot": [("out", "file", (".png", ".pdf", ".svg"), None)],
    "sweep": [("out", "dir", None, None)],
    "identify": [("out", "dir", None, None), ("save", "file", (".toml",), None)],
    "export": [("out", "dir", None, None)],
    "replay": [("out", "dir", None, None)],
    "export mujoco": [("out", "file", (".xml",), None)],   # a sub-command's own outputs: "command target"
    "study": [("out", "dir", None, None)],
    "tune": [("out", "dir", None, None)],
}


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2 — never a usage dump with a traceback
        self.exit(2, f"{self.prog}: error: {message}\n")


def _command_of(argv) -> str | None:
    """The sub-command named in ``argv`` (the first word that is not an option), if any."""
    for a in argv:
        if a == "--":
            return None
        if not a.startswith("-"):
            return a if a in COMMANDS else None
    return None


def build_parser(command: str | None = "*") -> argparse.ArgumentParser:
    """The argument parser.

    ``command``: import and register only the module of this command (the others appear in the
    listing with their help text only); ``"*"`` (default) registers every command fully.
    """
    p = _Parser(prog="frictionlab", description="Friction models, identification and adaptive friction "
                                                "compensation for servo mechanisms.")
    from . import __version__

    p.add_argument("--version", action="version", version=f"frictionlab {__version__}")
    p.add_argument("--debug", action="store_true",
                   help="on an error, also print the traceback (of a plugin: of the user's code); "
                        "also FRICTIONLAB_DEBUG=1 (may be given anywhere on the line)")
    sub = p.add_subparsers(dest="command", parser_class=_Parser, metavar="COMMAND")
    wanted = list(COMMAND_MODULES) if command == "*" else ([COMMANDS[command][0]] if command in COMMANDS else [])
    for name in wanted:
        importlib.import_module(name).register(sub)
    for name, (_mod, help_) in COMMANDS.items():
        if name not in sub.choices:
            sub.add_parser(name, help=help_, add_help=False)
    # list the commands in the order of COMMANDS whatever was registered first
    order = list(COMMANDS)
    sub._choices_actions.sort(key=lambda a: order.index(a.dest) if a.dest in order else len(order))
    return p


def parse_set(pairs: list[str] | None) -> dict:
    """Parse ``--set key=value`` pairs; values are read as TOML scalars when possible."""
    import tomllib

    out = {}
    for item in pairs or []:
        if "=" not in item:
            from .errors import ConfigError

            raise ConfigError(f"--set expects key=value, got {item!r}")
        k, v = item.split("=", 1)
        try:
            out[k.strip()] = tomllib.loads(f"v = {v}")["v"]
        except tomllib.TOMLDecodeError:
            out[k.strip()] = v
        except ValueError as exc:   # an integer beyond Python's 4300-digit conversion limit
            from .errors import ConfigError, short

            raise ConfigError(f"--set {short(k.strip())}: the value ({len(v)} characters) is not a usable "
                              f"number ({str(exc).split(':')[0]})") from None
    return out


def check_outputs(args) -> None:
    """Check every output path of the parsed command before it starts (one line if one is bad)."""
    from .outpath import check_output

    sub = f"{args.command} {getattr(args, 'target', None)}"
    for attr, kind, suffixes, default in OUTPUTS.get(sub, OUTPUTS.get(args.command, ())):
        value = getattr(args, attr, None)
        if value is None:
            value = default
        fmt = getattr(args, "format", None)
        if value is not None and kind == "file" and suffixes and fmt and not os.path.splitext(str(value))[1]:
            value = f"{value}.{fmt}"        # --format names the suffix a bare --out gets
        if value is not None:
            check_output(value, kind, f"--{attr}", suffixes)
    if getattr(args, "plot", False) and getattr(args, "out", None) is None:
        check_output(".", "dir", "--plot (writes into the current folder)")


def _quiet_stdout() -> None:
    """After a broken pipe: send the rest of stdout to /dev/null so the exit flush is silent."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):
        pass


def main(argv: list[str] | None = None) -> int:
    """Run the CLI on ``argv`` (default ``sys.argv[1:]``); returns the exit code.

    Called without ``argv`` (the ``frictionlab`` console script), Ctrl-C also ends compiled
    loops at once (:func:`frictionlab.interrupt.enable`).
    """
    if argv is None:
        from . import interrupt

        interrupt.enable()
    argv = list(sys.argv[1:] if argv is None else argv)
    argv, debug = _debug_flag(argv)
    args = None
    try:
        parser = build_parser(_command_of(argv))
        args = parser.parse_args(argv)
        if not getattr(args, "func", None):
            parser.print_help()
            return 2
        check_outputs(args)
        from .interrupt import command_running

        with command_running():
            rc = int(args.func(args) or 0)
        if _interrupted():   # a Ctrl-C that a finalizer swallowed (see interrupt._on_sigint)
            raise KeyboardInterrupt
        return rc
    except FrictionlabError as exc:
        if debug:
            _print_traceback(exc)
        print(f"frictionlab: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"frictionlab: interrupted{getattr(args, 'interrupt_note', '')}", file=sys.stderr)
        return 130
    except BrokenPipeError:
        _quiet_stdout()
        return 141
    except Exception:
        # the fallout of a Ctrl-C that landed where Python could not raise it: in a ctypes
        # callback during numba's compilation (llvmlite's object-cache notify) the interrupt is
        # "ignored" and the compiler then fails ("no compiled object yet"); the user pressed
        # Ctrl-C, so that is what the command ends with
        if _interrupted():
            print(f"frictionlab: interrupted{getattr(args, 'interrupt_note', '')}", file=sys.stderr)
            return 130
        raise


def _debug_flag(argv: list) -> tuple[list, bool]:
    """``argv`` without ``--debug`` (before a ``--``), and whether a traceback is wanted
    (``--debug`` or ``FRICTIONLAB_DEBUG`` set to anything but "", "0")."""
    end = argv.index("--") if "--" in argv else len(argv)
    debug = "--debug" in argv[:end]
    rest = [a for a in argv[:end] if a != "--debug"] + argv[end:]
    return rest, debug or os.environ.get("FRICTIONLAB_DEBUG", "") not in ("", "0")


def _print_traceback(exc: BaseException) -> None:
    """The traceback for ``--debug``: of the user's code for a plugin's failure (its cause)."""
    import traceback

    cause = getattr(exc, "error", None) or exc
    traceback.print_exception(type(cause), cause, cause.__traceback__, file=sys.stderr)


def _interrupted() -> bool:
    mod = sys.modules.get("frictionlab.interrupt")
    return bool(mod is not None and mod.requested())


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
