"""The benchmark interface and the executive's own benchmarks."""
