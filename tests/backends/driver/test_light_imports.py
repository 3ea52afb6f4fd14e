"""The driver kit needs no simulator: importing it loads no heavy library (a stub driver must not pull in pybullet)."""

from __future__ import annotations

import subprocess
import sys

HEAVY = ("pybullet", "ompl", "ruckig", "open3d", "torch", "clutterbt.backends.sim")


def test_importing_the_driver_kit_imports_no_heavy_library() -> None:
    code = f"import sys\nimport clutterbt.backends.driver\nprint(','.join(m for m in {HEAVY!r} if m in sys.modules))\n"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""
    assert out.stderr == ""
