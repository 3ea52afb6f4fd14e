"""Loading a tree: YAML with locations, the tree spec, parameters and subtrees resolved, checks against the registry.

``yamlsource`` (YAML with line and column of every value) -> ``parse`` (the file's sections into a
:class:`~.spec.TreeSpec`) -> ``resolve`` (parameters, bindings, subtree includes into a
:class:`~.resolved.ResolvedTree`) -> ``check`` (node types, ports, types, data flow) -> ``load``
(all of it, with every diagnostic at once). ``locate`` finds a tree by file or stem,
``vocabulary`` and ``ptypes`` are the words and port types the format knows.
"""
