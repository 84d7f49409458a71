"""The sweep's output folder: spec.json, inputs.parquet, one Parquet part per finished batch.

Layout of ``DIR``::

    spec.json           normalised spec, its SHA-256, run count, frictionlab version
    inputs.parquet      every run's inputs, generated up front
    runs/part-*.parquet one file per finished batch, written atomically (temp file + rename)
    results.parquet     all rows, sorted by run (written at the end; rebuilt on --resume)
    summary.csv/.md     metric distributions and failure rate
    figures/            histograms / heat maps, worst runs' e(t)

A part file is either complete or absent, so after a kill at any moment the runs present in
``runs/`` are exactly the finished ones; ``--resume`` runs the others.

A folder in use is locked (``sweep.lock``: owner PID, host, process start time); a second sweep
or ``--resume`` on it is refused while the owner lives, and a lock whose owner is gone (killed)
is detected as stale and taken over.  A new folder is built under a temporary name and renamed
into place once its spec record is complete, so a start that fails leaves nothing behind.  On
resume every part is checked against ``inputs.parquet`` (its run indices and input values): a
part from another sweep is set aside (``*.foreign``) and its runs are run again.
"""
from __future__ import annotations

import json
import os
import shutil
import socket
import time
import uuid
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import ConfigError
from ..config import short
from .spec import SweepSpec, _json_default
from .. import __version__

RUNS_DIR = "runs"
SPEC_FILE = "spec.json"
RESULTS_FILE = "results.parquet"
INPUTS_FILE = "inputs.parquet"
LOCK_FILE = "sweep.lock"
#: a lock file without readable content older than this (s) is stale (its writer died mid-write)
LOCK_GRACE_S = 30.0


def _proc_start(pid: int) -> str | None:
    """The kernel's start time of process ``pid`` (field 22 of /proc/PID/stat), None if unknown."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
        return stat.rsplit(")", 1)[1].split()[19]
    except (OSError, IndexError):
        return None


def _alive(owner: dict) -> bool:
    """Whether the lock's owner still runs (same host: PID exists with the same start time)."""
    if owner.get("host") != socket.gethostname():
        return True  # cannot tell for another machine: assume in use
    pid = owner.get("pid")
    if not isinstance(pid, int) or pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        pass
    start = _proc_start(pid)
    return owner.get("start") is None or start is None or start == owner.get("start")


def acquire_lock(folder: Path, note=None) -> Path:
    """Create ``folder/sweep.lock`` for this process, or raise ConfigError if a live sweep holds it.

    A lock whose owner is gone (killed, crashed) is stale: it is replaced, with a ``note``.
    """
    path = Path(folder) / LOCK_FILE
    me = {"pid": os.getpid(), "host": socket.gethostname(), "start": _proc_start(os.getpid()),
          "since": time.strftime("%Y-%m-%d %H:%M:%S")}
    for _ in range(3):
        try:
            fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        except FileExistsError:
            try:
                owner = json.loads(path.read_text())
            except (OSError, ValueError):
                owner = None
            if owner is None:
                try:
                    young = time.time() - path.stat().st_mtime < LOCK_GRACE_S
                except OSError:
                    continue
                if young:
                    raise ConfigError(f"{folder} is being opened by another sweep (lock {path.name} just created); "
                                      f"try again in a moment") from None
            elif _alive(owner):
                where = "" if owner.get("host") == me["host"] else f" on {owner.get('host')}"
                raise ConfigError(f"{folder} is in use by another sweep (PID {owner.get('pid')}{where}, since "
                                  f"{owner.get('since')}); wait for it to finish or stop it"
                                  + (f" (if it is gone, delete {path})" if where else "")) from None
            if note is not None:
                note(f"removed the stale lock of {folder} (PID {owner.get('pid') if owner else '?'} is gone)")
            try:
                path.unlink()
            except FileNotFoundError:
                pass
            continue
        with os.fdopen(fd, "w") as f:
            json.dump(me, f)
        return path
    raise ConfigError(f"{folder}: could not take the sweep lock {path}")


def release_lock(path: Path) -> None:
    """Remove the lock if this process still owns it."""
    try:
        owner = json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return
    if owner.get("pid") == os.getpid() and owner.get("host") == socket.gethostname():
        Path(path).unlink(missing_ok=True)


def _atomic_write_parquet(df: pd.DataFrame, path: Path) -> Path:
    tmp = path.with_name(f".tmp-{uuid.uuid4().hex}-{path.name}")
    df.to_parquet(tmp, index=False)
    with open(tmp, "rb") as f:  # make the bytes durable before the name appears
        os.fsync(f.fileno())
    os.replace(tmp, path)
    return path


def _atomic_write_text(text: str, path: Path) -> None:
    tmp = path.with_name(f".tmp-{uuid.uuid4().hex}-{path.name}")
    tmp.write_text(text)
    os.replace(tmp, path)


class SweepStore:
    """Read and write one sweep folder.

    Parameters
    ----------
    out : str or Path
        The folder (created if missing).
    """

    def __init__(self, out):
        self.out = Path(out)
        self.runs = self.out / RUNS_DIR
        self.lock, self.created = None, False

    # ---------------------------------------------------------------- set-up / resume checks
    @contextmanager
    def session(self, spec: SweepSpec, inputs: pd.DataFrame, resume: bool, note=None):
        """Lock and open the folder for ``spec`` (see :meth:`open`); release the lock at the end.

        If this call created the folder and fails (or is interrupted) before any run was
        recorded, the folder is removed again: the same command can simply be repeated.
        """
        self.open(spec, inputs, resume, note)
        try:
            yield self
        except BaseException:
            if self.created and not self.part_files():
                shutil.rmtree(self.out, ignore_errors=True)
                self.lock = None
            raise
        finally:
            if self.lock is not None:
                release_lock(self.lock)
                self.lock = None

    def open(self, spec: SweepSpec, inputs: pd.DataFrame, resume: bool, note=None) -> None:
        """Create the folder for ``spec`` (atomically, locked) or check and lock the one there.

        Raises
        ------
        ConfigError
            The folder is in use by a live sweep; holds another sweep (different hash) or a corrupt
            spec record; holds one and ``resume`` is off; or is a non-empty folder of other files.
        """
        self.lock, self.created = None, False
        spec_path = self.out / SPEC_FILE
        if self.out.exists() and not self.out.is_dir():
            raise ConfigError(f"--out {self.out} exists and is not a folder")
        if not spec_path.exists():
            if self.out.exists():
                if any(self.runs.glob("part-*.parquet")):
                    raise ConfigError(f"--out {self.out} holds run files but no {SPEC_FILE}; choose another folder")
                others = [p.name for p in self.out.iterdir() if not p.name.startswith(".frictionlab-new-")]
                if others:
                    raise ConfigError(f"--out {self.out} is a folder of other files ({', '.join(sorted(others)[:3])}"
                                      f"{', …' if len(others) > 3 else ''}), not a sweep; choose a new or empty folder")
            self._create(spec, inputs, note)
            return
        self.lock = acquire_lock(self.out, note)
        try:
            try:
                old = json.loads(spec_path.read_text())
                if not isinstance(old, dict) or "hash" not in old:
                    raise ValueError("no hash")
            except (OSError, ValueError) as exc:
                raise ConfigError(f"{spec_path}: the spec record is corrupt ({exc}); this sweep cannot be resumed — "
                                  f"use another --out") from None
            if not resume:
                raise ConfigError(f"--out {self.out} already holds a sweep; pass --resume to continue it "
                                  f"or choose another folder")
            if old.get("hash") != spec.hash:
                raise ConfigError(f"--resume: the spec differs from the one in {spec_path} "
                                  f"(hash {str(old.get('hash'))[:12]} there, {spec.hash[:12]} now; the spec file or its "
                                  f"base scenario changed)")
            if not self._inputs_match(inputs):
                _atomic_write_parquet(inputs, self.out / INPUTS_FILE)
                if note is not None:
                    note(f"{self.out / INPUTS_FILE} was unreadable or differed from the spec: rewritten from the spec")
            self.runs.mkdir(parents=True, exist_ok=True)
            for tmp in self.runs.glob(".tmp-*"):  # left by a kill during a write
                tmp.unlink(missing_ok=True)
        except BaseException:
            release_lock(self.lock)
            self.lock = None
            raise

    def _create(self, spec: SweepSpec, inputs: pd.DataFrame, note) -> None:
        """Build the folder under a temporary sibling name, then rename it into place."""

        parent = self.out.parent
        parent.mkdir(parents=True, exist_ok=True)
        tmp = parent / f".frictionlab-new-{self.out.name}-{uuid.uuid4().hex[:8]}"
        try:
            (tmp / RUNS_DIR).mkdir(parents=True)
            acquire_lock(tmp)
            meta = {"hash": spec.hash, "n_runs": spec.n_runs, "frictionlab": __version__,
                    "source": spec.source, "spec": spec.to_dict()}
            try:
                _atomic_write_parquet(inputs, tmp / INPUTS_FILE)
            except Exception as exc:  # noqa: BLE001 - e.g. a column pyarrow cannot store
                raise ConfigError(f"cannot write the sweep inputs ({type(exc).__name__}: {str(exc)[:160]})") from None
            _atomic_write_text(json.dumps(meta, indent=1, default=_json_default), tmp / SPEC_FILE)
            if self.out.exists():
                self.out.rmdir()  # empty (checked by open)
            os.rename(tmp, self.out)
        except OSError as exc:
            shutil.rmtree(tmp, ignore_errors=True)
            if self.out.exists() and (self.out / SPEC_FILE).exists():
                raise ConfigError(f"--out {self.out}: another sweep created this folder at the same time") from None
            raise ConfigError(f"--out {self.out}: cannot create the sweep folder ({exc.strerror or exc})") from None
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            raise
        self.lock, self.created = self.out / LOCK_FILE, True

    def _inputs_match(self, inputs: pd.DataFrame) -> bool:
        try:
            old = pd.read_parquet(self.out / INPUTS_FILE)
        except Exception:  # noqa: BLE001
            return False
        return list(old.columns) == list(inputs.columns) and len(old) == len(inputs) and all(
            _same(old[c].to_numpy(), inputs[c].to_numpy()) for c in inputs.columns)

    # ---------------------------------------------------------------- parts
    def write_part(self, rows: pd.DataFrame) -> Path:
        """Write one finished batch as ``runs/part-<first run>-<id>.parquet`` (atomic)."""
        first = int(rows["run"].min())
        return _atomic_write_parquet(rows, self.runs / f"part-{first:08d}-{uuid.uuid4().hex[:8]}.parquet")

    def part_files(self) -> list[Path]:
        return sorted(self.runs.glob("part-*.parquet"))

    def load_rows(self) -> pd.DataFrame:
        """All rows in ``runs/``, one per run index (first occurrence kept), sorted by run.

        A part file that cannot be read (should not happen: writes are atomic) is moved aside
        as ``*.corrupt`` and its runs count as missing.
        """
        frames = []
        for p in self.part_files():
            try:
                frames.append(pd.read_parquet(p))
            except Exception:  # noqa: BLE001 - any unreadable file: set aside, rerun its runs
                p.rename(p.with_suffix(".corrupt"))
        if not frames:
            return pd.DataFrame({"run": pd.Series([], dtype="int64")})
        df = pd.concat([_renamed(f) for f in frames], ignore_index=True)
        return df.drop_duplicates("run", keep="first").sort_values("run", kind="stable").reset_index(drop=True)

    def done_runs(self, inputs: pd.DataFrame | None = None, note=None) -> set[int]:
        """Run indices already recorded.

        With ``inputs`` (the sweep's ``inputs.parquet``) every part is checked first: its runs must
        exist and their input values equal those of ``inputs``; a part that does not match (from
        another sweep, or edited) is set aside as ``*.foreign`` with a ``note`` and its runs count as
        missing.  An unreadable part is set aside as ``*.corrupt``.
        """
        out = set()
        ref = inputs.set_index("run") if inputs is not None else None
        for p in self.part_files():
            try:
                df = pd.read_parquet(p) if ref is not None else pd.read_parquet(p, columns=["run"])
            except Exception:  # noqa: BLE001
                p.rename(p.with_suffix(".corrupt"))
                if note is not None:
                    note(f"{p.name} is unreadable: set aside as .corrupt, its runs will run again")
                continue
            if ref is not None:
                why = _part_mismatch(df, ref)
                if why:
                    p.rename(p.with_suffix(".foreign"))
                    if note is not None:
                        note(f"{p.name} does not belong to this sweep ({why}): set aside as .foreign, its runs "
                             f"will run again")
                    continue
            out.update(int(r) for r in df["run"])
        return out

    def consolidate(self, columns: list[str] | None = None) -> pd.DataFrame:
        """Write ``results.parquet`` from the parts (atomic) and return it."""
        df = self.load_rows()
        if columns:
            df = df[[c for c in columns if c in df.columns] + [c for c in df.columns if c not in columns]]
        _atomic_write_parquet(df, self.out / RESULTS_FILE)
        return df


def _renamed(df: pd.DataFrame) -> pd.DataFrame:
    """A part written before the message column was renamed: its ``error`` column is the ``message``."""
    if "error" in df.columns and "message" not in df.columns:
        return df.rename(columns={"error": "message"})
    return df


def _same(a, b) -> bool:
    """Element-wise equality of two input columns (NaN equals NaN)."""
    if a.shape != b.shape:
        return False
    try:
        eq = a == b
        if a.dtype.kind == "f" or b.dtype.kind == "f":
            eq = eq | (pd.isna(a) & pd.isna(b))
        return bool(np.all(eq))
    except (TypeError, ValueError):
        return False


def _part_mismatch(df: pd.DataFrame, ref: pd.DataFrame) -> str:
    """Why the rows of a part do not match the sweep's inputs ('' when they do)."""
    if "run" not in df:
        return "no run column"
    runs = df["run"].to_numpy()
    if len(runs) == 0:
        return "no rows"
    missing = [int(r) for r in runs if r not in ref.index]
    if missing:
        return f"run {missing[0]} is not in inputs.parquet"
    for c in ref.columns:
        if c not in df:
            return f"it has no column {c!r}"
        a, b = df[c].to_numpy(), ref.loc[runs, c].to_numpy()
        if not _same(a, b):
            k = int(np.flatnonzero(~np.asarray([_same(np.array([x]), np.array([y])) for x, y in zip(a, b)]))[0])
            return f"run {int(runs[k])}: {c} = {short(a[k])} there, {short(b[k])} in inputs.parquet"
    return ""
