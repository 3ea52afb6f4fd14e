"""The ``clutterbt`` command line."""
