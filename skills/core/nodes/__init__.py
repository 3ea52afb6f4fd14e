"""Node bases (:mod:`.base`) and the node types every robot task uses (:mod:`.motion`, :mod:`.suction`)."""
