"""Physics profiles: one sim option, ``physics``, that names a documented set of the sim's physics options.

``physics=reference`` is the plain simulation every table was measured with: 240 Hz, 50 solver
iterations, early sleep and coasting on, nothing frozen (the defaults of
:class:`~clutterbt.backends.sim.backend.SimOptions`). ``physics=fast`` trades exactness of the
contact model for speed where the validation benchmark (``clutterbt bench physics-profile``,
docs/benchmarks.md) found that the outcome distributions of whole episodes agree:

==================  =========  =====  ==========================================================
option              reference  fast   why it is safe (see docs/backends.md for the measurements)
==================  =========  =====  ==========================================================
physics_hz          240        120    the blocks are 20-67 mm and move < 0.5 m/s when pushed: < 4 mm a step; the motors track to ~1e-4 rad either way
solver_iterations   50         30     with early sleep a stirred pile is put to sleep once still for 0.5 s, so the pile no longer needs 50 iterations to damp its jitter below Bullet's sleep speed
freeze_far          false      true   a block at rest 6 cm from everything that moves cannot be reached within one 50 ms check
coast               true       true   (as reference)
early_sleep         true       true   (as reference)
==================  =========  =====  ==========================================================

The scene is generated under the profile's contact model too (the backend configures the client's
rate and iterations before :func:`~clutterbt.backends.sim.scenes.build_bin_world` settles the
pile), so a ``fast`` episode's scene is a ``fast`` scene: the same seed gives a similar pile, not
the same one, and the two profiles are compared as distributions over seeds.

Options given beside ``physics`` override the profile's (``physics=fast,freeze_far=false``); the
backend's ``info()`` reports the profile and the options in force.
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType
from typing import Any

__all__ = ["DEFAULT_PROFILE", "PROFILES", "expand_profile"]

DEFAULT_PROFILE = "reference"
"""The profile when the ``physics`` option is not given."""

PROFILES: Mapping[str, Mapping[str, Any]] = MappingProxyType(
    {
        "reference": MappingProxyType({}),
        "fast": MappingProxyType({"physics_hz": 120.0, "solver_iterations": 20, "freeze_far": True, "coast": True, "early_sleep": True}),
    }
)
"""Each profile's options (empty: the backend's defaults)."""


def expand_profile(options: Mapping[str, Any]) -> tuple[str, dict[str, Any]]:
    """(the profile's name, ``options`` with the profile's settings under them and ``physics`` removed).

    Raises:
        ValueError: an unknown profile (naming the profiles there are).
    """
    raw = options.get("physics")
    name = DEFAULT_PROFILE if raw is None else str(raw).strip().lower()
    if name not in PROFILES:
        raise ValueError(f"option physics must be one of {', '.join(PROFILES)}, got {raw!r}")
    rest = {k: v for k, v in options.items() if k != "physics"}
    return name, {**PROFILES[name], **rest}
