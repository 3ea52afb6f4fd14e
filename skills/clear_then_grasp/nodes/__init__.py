"""Paper B's node types (registered through the ``clear_then_grasp`` ``clutterbt.nodes`` entry point)."""
