"""The report's own sections, which need nothing but the run folder: header, tree, timeline, problems, figures, log."""
