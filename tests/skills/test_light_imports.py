"""The node catalog stays light: registering the skills' node types loads no heavy library.

Every CLI command builds the node registry, so a module-level pybullet/ompl/torch import in a node
module would slow ``clutterbt validate`` and print pybullet's banner into its located error lines.
"""

from __future__ import annotations

import subprocess
import sys

HEAVY = ("pybullet", "ompl", "ruckig", "open3d", "torch")


def test_registering_the_skills_node_types_imports_no_heavy_library() -> None:
    code = (
        "import sys\n"
        "import clutterbt.skills.find_in_bin.nodes.perception, clutterbt.skills.find_in_bin.nodes.handling\n"
        "import clutterbt.skills.core.nodes.catalog, clutterbt.skills.clear_then_grasp.nodes.catalog\n"
        f"print(','.join(m for m in {HEAVY!r} if m in sys.modules))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""
    assert out.stderr == ""
