"""clutterbt.backends: the hardware-abstraction contract and its implementations."""
