"""Bundled study files (installed as ``morf_drake.studies``)."""
