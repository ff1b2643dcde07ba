"""A sample omnibench plugin: one detector, registered through the ``omnibench.detectors`` entry-point group."""
