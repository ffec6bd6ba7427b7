"""Bundled learning task files (``morf-drake learn NAME``)."""
