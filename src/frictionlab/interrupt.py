"""Ctrl-C that works inside compiled loops.

A numba loop does not return to the interpreter, so Python's SIGINT handler (which only sets a
flag) cannot raise ``KeyboardInterrupt`` until the loop ends — a long simulation ignored Ctrl-C.
While the command-line tool runs compiled code (:func:`compiled_section`), SIGINT is handled by a
small compiled C-level handler instead: it writes ``frictionlab: interrupted`` to stderr (only in
the process that enabled it; worker processes it started exit quietly) and ends the process at
once with exit code 130.  Outside compiled sections Ctrl-C is the usual ``KeyboardInterrupt``,
which the CLI turns into the same one line.

Only the CLI enables this (:func:`enable`, inherited by the worker processes it starts through
the environment variable :data:`ENV`); a library call never changes the process's signal
handling.
"""
from __future__ import annotations

import contextlib
import ctypes
import os
import signal
import sys
import threading

#: environment variable holding the PID of the CLI process that enabled hard interrupts
ENV = "FRICTIONLAB_INTERRUPT"
MESSAGE = b"frictionlab: interrupted\n"

_state = {"handlers": None, "failed": False}
_lock = threading.Lock()


def enable() -> None:
    """Let compiled sections of this process (and of the worker processes it starts) end on Ctrl-C.

    Also installs the Python-level SIGINT handler of :func:`requested` (main thread only)."""
    os.environ[ENV] = str(os.getpid())
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, _on_sigint)
        if sys.unraisablehook is not _unraisable:
            _state["unraisable"] = sys.unraisablehook
            sys.unraisablehook = _unraisable


def _unraisable(u) -> None:
    """sys.unraisablehook of the CLI: a Ctrl-C that lands where Python cannot raise it (a
    finalizer, a ctypes callback of numba's compiler) is reported as "Exception ignored …" with
    a traceback; it is the interrupt itself (remembered by :func:`_on_sigint`) or its fallout,
    so nothing is printed for it and the command ends with its one line.  Every other ignored
    exception goes to the previous hook.

    While a CLI command runs (:func:`command_running`), the ignored interrupt is sent again, as
    a real SIGINT 20 ms later (from a timer thread: by then the callback or finalizer has
    returned, and a real signal also wakes a main thread blocked in a wait), so that the command
    ends now and not when its work is done: ``reproduce --sample-rate`` interrupted while numba
    compiled a kernel outside a compiled section went on to start its worker pool and ran for
    minutes (seen in the suite on 2026-12-22).  If it lands in such a callback again, it is
    sent again."""
    if isinstance(u.exc_value, KeyboardInterrupt):
        _requested[0] = True
        if _state.get("command"):
            timer = threading.Timer(0.02, _resend)
            timer.daemon = True
            timer.start()
        return
    if _requested[0]:
        return
    (_state.get("unraisable") or sys.__unraisablehook__)(u)


def _resend() -> None:
    if _state.get("command"):     # the command may have ended meanwhile (then it ends with 130 anyway)
        os.kill(os.getpid(), signal.SIGINT)


@contextlib.contextmanager
def command_running():
    """Around a CLI command: an interrupt ignored in a callback is sent again (:func:`_unraisable`)."""
    _state["command"] = True
    try:
        yield
    finally:
        _state["command"] = False


_requested = [False]


def _on_sigint(sig, frame):
    """Python's default handler, remembering that Ctrl-C was pressed: a ``KeyboardInterrupt``
    raised while a finalizer runs (a Dask future's ``__del__``, say) is printed as "Exception
    ignored" and lost — :func:`requested` still says so, and the sweep loop and the CLI check it."""
    _requested[0] = True
    raise KeyboardInterrupt


def requested() -> bool:
    """Whether Ctrl-C was pressed since :func:`enable` (always False in a library process)."""
    return _requested[0]


def enabled() -> bool:
    return bool(os.environ.get(ENV)) and sys.platform.startswith("linux") and signal.SIGINT is not None


class _Sigaction(ctypes.Structure):
    # glibc's struct sigaction (x86-64 and aarch64): handler, 1024-bit mask, flags, restorer
    _fields_ = [("sa_handler", ctypes.c_void_p), ("sa_mask", ctypes.c_ulong * 16),
                ("sa_flags", ctypes.c_int), ("sa_restorer", ctypes.c_void_p)]


def _handlers():
    """(loud, quiet) compiled handler addresses and the libc sigaction function (built once)."""
    if _state["handlers"] is None:
        import numpy as np
        from numba import cfunc, types

        libc = ctypes.CDLL(None, use_errno=True)
        write = libc.write
        write.argtypes = (ctypes.c_int, ctypes.c_void_p, ctypes.c_size_t)
        write.restype = ctypes.c_ssize_t
        _exit = libc._exit
        _exit.argtypes = (ctypes.c_int,)
        _exit.restype = None
        msg = np.frombuffer(MESSAGE, dtype=np.uint8).copy()
        n = msg.size

        # not cached on disk: the libc addresses differ between processes
        @cfunc(types.void(types.int32))
        def loud(sig):  # pragma: no cover - runs in a signal context
            write(2, msg.ctypes.data, n)
            _exit(130)

        @cfunc(types.void(types.int32))
        def quiet(sig):  # pragma: no cover
            _exit(130)

        sigaction = libc.sigaction
        sigaction.argtypes = (ctypes.c_int, ctypes.POINTER(_Sigaction), ctypes.POINTER(_Sigaction))
        sigaction.restype = ctypes.c_int
        _state["handlers"] = (loud, quiet, sigaction)
    return _state["handlers"]


@contextlib.contextmanager
def compiled_section():
    """Within this block (a compiled loop), Ctrl-C ends the process with one line (CLI only)."""
    if not enabled() or _state["failed"] or signal.getsignal(signal.SIGINT) == signal.SIG_IGN:
        yield  # not the CLI, or a worker whose parent handles Ctrl-C (SIGINT ignored): leave it
        return
    try:
        with _lock:
            loud, quiet, sigaction = _handlers()
            owner = os.environ.get(ENV) == str(os.getpid())
            new, old = _Sigaction(), _Sigaction()
            new.sa_handler = (loud if owner else quiet).address
            if sigaction(signal.SIGINT, ctypes.byref(new), ctypes.byref(old)) != 0:
                raise OSError(ctypes.get_errno(), "sigaction failed")
    except Exception:  # noqa: BLE001 - no compiled handler: Ctrl-C works as before (after the loop)
        _state["failed"] = True
        yield
        return
    try:
        yield
    finally:
        sigaction(signal.SIGINT, ctypes.byref(old), None)


def stop_workers(ex) -> None:
    """Stop the :class:`concurrent.futures.ProcessPoolExecutor` ``ex`` now (on Ctrl-C or an
    error in the caller): terminate its processes and cancel what is queued, without waiting.

    A terminated worker may die half way through writing a result or while a task is still
    being fed to it; the pool's manager thread then waits for ever on the rest of that message
    (or its feeder thread on a full pipe), and the interpreter joins that thread at exit: the CLI
    printed its one line and hung (``reproduce --sample-rate --jobs 2`` under Ctrl-C, seen in the
    suite on 2026-12-22 and 2026-12-25).  So this process's writing end of the results pipe is
    closed (the pending read then ends with EOF and the manager winds the pool up as broken) and
    the task queue's feeder is not joined (the remedy of CPython's gh-94777, which CPython applies
    only when it finds a worker dead itself)."""
    for p in list((getattr(ex, "_processes", None) or {}).values()):
        p.terminate()
    calls = getattr(ex, "_call_queue", None)
    if calls is not None:
        calls.cancel_join_thread()
    results = getattr(ex, "_result_queue", None)
    writer = getattr(results, "_writer", None)
    if writer is not None:
        writer.close()
    ex.shutdown(wait=False, cancel_futures=True)
