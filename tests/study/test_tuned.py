"""study tuned: each design tuned for its drive, default vs tuned with verdicts, resumable."""
import pytest

from frictionlab.cli import main
from frictionlab.study import tuned


def test_designs_are_the_28_servo_scenarios():
    names = tuned.designs()
    assert len(names) == 28 and all(n.startswith(("servo/1khz/", "servo/10khz/")) for n in names)
    assert not any("saturating" in n for n in names)


def test_tuned_pd_beats_its_default_and_resumes(tmp_path):
    rows = tuned.run_study(tmp_path, ["servo/10khz/pd"], trials=4, t_end=3.0, seed=2)
    (r,) = rows
    assert r["default"][1] == "ok" and r["default"][0] == pytest.approx(0.004375849017202647, rel=1e-6)  # the pin
    assert r["tuned"][0] <= r["default"][0] and r["tuned"][1] == "ok"
    md = (tmp_path / "tuned.md").read_text()
    assert "| pd | 4.38 |" in md
    # a second run with more trials resumes the same journal
    tuned.run_study(tmp_path, ["servo/10khz/pd"], trials=6, t_end=3.0, seed=2)
    import optuna
    from optuna.storages import JournalStorage
    from optuna.storages.journal import JournalFileBackend

    (folder,) = (tmp_path / "tune").iterdir()
    storage = JournalStorage(JournalFileBackend(str(folder / "tune.journal")))
    assert len(optuna.load_study(study_name="tune", storage=storage).trials) == 6


def test_bad_design_is_one_line(capsys):
    assert main(["study", "tuned", "--only", "paper/lip-3", "--out", "x", "--no-progress"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not a servo/ design" in err[0]
