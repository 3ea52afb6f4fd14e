"""clutterbt.skills: robot capabilities as pure algorithms plus thin behaviours (paper A and B skills)."""
