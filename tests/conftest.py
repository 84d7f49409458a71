"""Shared fixtures. ``err``: the harness of issue 12 — bad input → exit 2, one line naming the key or path."""
import pytest

from frictionlab.cli import main
from frictionlab.sim import warm


def cli_error(capsys, argv, *needles, code=2):
    """Run the CLI in-process; assert exit ``code``, exactly one stderr line, containing ``needles``."""
    rc = main([str(a) for a in argv])
    cap = capsys.readouterr()
    lines = cap.err.strip().splitlines()
    assert rc == code, (rc, cap.err, cap.out[-500:])
    assert len(lines) == 1, cap.err
    assert lines[0].startswith("frictionlab: error:"), lines[0]
    assert "Traceback" not in cap.err
    for n in needles:
        assert n in lines[0], (n, lines[0])
    assert len(lines[0]) < 400, lines[0]
    return lines[0]


@pytest.fixture
def err(capsys):
    return lambda argv, *needles, **kw: cli_error(capsys, argv, *needles, **kw)


@pytest.fixture(autouse=True)
def _own_warm_records(tmp_path_factory, monkeypatch):
    """Each test keeps the scenario records of frictionlab.sim.warm in a folder of its own, with
    the per-process cap reset: a test runs a scenario on the stored path only when it ran that
    very scenario itself before (whatever ran earlier in the process)."""
    folder = tmp_path_factory.mktemp("setups")
    monkeypatch.setattr(warm, "_folder", lambda: folder)
    monkeypatch.setattr(warm, "_REMEMBERED", [])
