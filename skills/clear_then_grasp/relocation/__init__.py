"""Paper B's relocation (Sec. III): where an interfering obstacle goes.

- :mod:`.apf`: the artificial potential field (Eq. 1-3) on a grid over the table: attraction,
  repulsion and total maps;
- :mod:`.placement`: the free cells (caller's validity mask, no overlap with other objects) and
  the three placement policies on them: ``apf`` (the field's minimum), ``random``, ``nearest``.

Nothing is imported here: the modules are loaded when used.
"""
