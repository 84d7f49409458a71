"""Run code in a fresh interpreter (what a new process imports, and what it prints)."""
import subprocess
import sys


def run_fresh(code: str, timeout: float = 300) -> str:
    """stdout of ``python -c code``; fails the test with its stderr if it does not exit 0."""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=timeout)
    assert out.returncode == 0, out.stderr
    return out.stdout
