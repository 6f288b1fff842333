"""scripts/ab_latency.py: one checkout against itself gives the same setpoint in every frame (the
timings it prints are not asserted)."""

import subprocess
import sys

from ..conftest import REPO


def test_a_checkout_against_itself_agrees_on_every_frame():
    out = subprocess.run([sys.executable, str(REPO / "scripts" / "ab_latency.py"), str(REPO), str(REPO),
                          "--duration-s", "6"], capture_output=True, text=True, timeout=300)  # fmt: skip
    assert out.returncode == 0, out.stderr[-2000:]
    last = out.stdout.strip().splitlines()[-1]
    n = last.rsplit(" of ", 1)[1].split()[0]
    assert f"the same setpoint in {n} of {n} frames" in last and int(n) > 80
