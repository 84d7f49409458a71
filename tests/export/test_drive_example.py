"""examples/drive: the 1 kHz interrupt-style loop around fl_step builds with the strict flags and
tracks as the closed form says.

The design is baseline/pd, (3.4)-(3.5) with m_ff = m = 1 kg, lambda = 5 1/s, k1 = 50 N*s/m, on the
example's axis stub m x'' = u - b x' (b = 2 N*s/m, not compensated) following x_d = 0.5 sin(2 pi t) m.
With m_ff = m the filtered error obeys m r' = -k1 r - b x' and e' + lambda e = r, so
    |e| <= b max|x'| / (k1 lambda)                    (first-order low passes have peak gain 1)
with max|x'| = pi m/s (the sine's), and the sinusoidal steady state is
    |e| = b A w / (k1 |1 + j w m/k1| |j w + lambda|) = 0.015527 m.
The sampled loop (1 kHz, backward-difference velocity, 1.5 samples of effective delay against
the loop's fastest time constant m/k1 = 20 ms) may differ from the continuous steady state by
a few per cent: the test allows 5 %.
"""
import math
import subprocess
from pathlib import Path

import pytest

from frictionlab.export import export_c
from frictionlab.export.build import find_cc
from frictionlab.export.c import CFLAGS

pytestmark = pytest.mark.skipif(find_cc() is None, reason="no C compiler (cc, gcc, clang or $CC) to build the example")

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "drive"
M, B, K1, LAM, A, W = 1.0, 2.0, 50.0, 5.0, 0.5, 2.0 * math.pi


def _build_and_run(tmp_path, real):
    gen = tmp_path / real
    export_c("baseline/pd", gen, real=real, **{"simulation.loop": "sampled", "simulation.Ts": 1e-3})
    exe = tmp_path / f"drive_{real}"
    r = subprocess.run([find_cc(), *CFLAGS, f"-I{gen}", "-o", str(exe), str(EXAMPLE / "main.c"),
                        str(gen / "fl_controller.c"), "-lm"], capture_output=True, text=True)
    assert r.returncode == 0 and not r.stderr.strip(), r.stderr
    out = subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout
    assert "1000 Hz" in out and f"m = {M:g} kg, b = {B:g} N*s/m" in out
    return float(out.split("max_abs_e")[1].split()[0])


@pytest.mark.parametrize("real", ["double", "float"])
def test_drive_example_tracks_within_the_closed_form(tmp_path, real):
    e = _build_and_run(tmp_path, real)
    bound = B * A * W / (K1 * LAM)                                           # 0.0251 m
    steady = B * A * W / (K1 * abs(1 + 1j * W * M / K1) * abs(1j * W + LAM))  # 0.01553 m
    assert steady == pytest.approx(0.0155275, rel=1e-5)
    assert e < bound
    assert e == pytest.approx(steady, rel=0.05)


def test_example_readme_names_the_build_line():
    text = (EXAMPLE / "README.md").read_text()
    assert "cc -std=c99 -Wall -Wextra -Werror -O2 -Igen -o drive main.c gen/fl_controller.c -lm" in text
    assert "simulation.Ts=1e-3" in text
