"""clutterbt.trees: the shipped tree files (package data), addressable by stem."""
