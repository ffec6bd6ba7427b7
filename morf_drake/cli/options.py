"""Command-line options shared by the subcommands that run many trials (``study``, ``learn``)."""

from __future__ import annotations

import argparse


def add_executor_options(p: argparse.ArgumentParser) -> None:
    """``--out``, ``--workers``, ``--dask-local N`` | ``--scheduler ADDRESS``, ``--seeds``,
    ``--resume`` and ``--no-progress`` on ``p``."""
    p.add_argument("--out", required=True, help="output folder (created if needed)")
    p.add_argument(
        "--workers",
        type=int,
        help="local worker processes (default: one per core; 1 runs serially in this process)",
    )
    g = p.add_mutually_exclusive_group()
    g.add_argument(
        "--dask-local",
        type=int,
        metavar="N",
        default=0,
        help="run on a Dask LocalCluster of N worker processes on 127.0.0.1 "
        '(needs pip install "morf-drake[dask]")',
    )
    g.add_argument("--scheduler", default="", metavar="ADDRESS", help="join a Dask scheduler")
    p.add_argument("--seeds", type=int, help="trials per point (overrides the study's seeds)")
    p.add_argument(
        "--resume",
        action="store_true",
        help="complete the study in --out (re-running into the same folder also computes "
        "only the missing points)",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress line")


def add_conditions_option(p: argparse.ArgumentParser, help_text: str) -> None:
    """``--conditions NAME [NAME ...]`` on ``p`` (checked by
    :func:`morf_drake.study.spec.select_conditions`)."""
    p.add_argument("--conditions", nargs="+", metavar="NAME", help=help_text)


def set_help(p: argparse.ArgumentParser, dest: str, text: str) -> None:
    """Replace the help text of the option of ``p`` that stores into ``dest``."""
    for action in p._actions:
        if action.dest == dest:
            action.help = text
