"""Paper A's node types: perception (:mod:`.perception`) and handling (:mod:`.handling`), registered by :mod:`.catalog`."""
