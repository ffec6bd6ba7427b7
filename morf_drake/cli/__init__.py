"""The ``morf-drake`` command line (:func:`main`); subcommands in :mod:`morf_drake.cli.main`."""

from morf_drake.cli.main import main

__all__ = ["main"]
