"""Perception primitives both papers' pipelines use: small vector helpers (:mod:`.vec`)."""
