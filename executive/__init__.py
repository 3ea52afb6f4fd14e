"""clutterbt executive."""
