"""``morf-drake run --interactive``: an interactive session, then the run's outputs.

:func:`run_interactive` starts a Meshcat server, builds the scenario with the
session's controls (:class:`~morf_drake.interactive.session.InteractiveSession`),
runs it until the user stops it and writes the outputs a run writes
(:func:`morf_drake.run.write_run_outputs`), describing what happened: the
session's supply steps, blocks and module switches become the written
scenario's schedules, and ``interactive_events.csv`` lists every control
change.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from morf_drake.interactive.session import InteractiveOptions, InteractiveSession
from morf_drake.monitor import RunAborted
from morf_drake.run import RunResult, check_output_paths, output_meshcat, write_run_outputs
from morf_drake.scenario import Scenario
from morf_drake.simulation import simulate

#: The file in the output folder that lists the session's control changes.
EVENTS_FILE = "interactive_events.csv"


def run_interactive(
    scenario: Scenario,
    out_dir: Path,
    html: Path | None = None,
    options: InteractiveOptions | None = None,
) -> RunResult:
    """Run an interactive Meshcat session of ``scenario`` and write its outputs into ``out_dir``.

    ``options`` (default :class:`InteractiveOptions()`): the real-time rate,
    an end time, the replay folder (default ``out_dir``), scripting. The
    live Meshcat server stays up in :attr:`RunResult.meshcat`.
    """
    out_dir = Path(out_dir)
    html = Path(html) if html is not None else None
    check_output_paths(out_dir, html)
    mc = output_meshcat(html, True)
    options = options if options is not None else InteractiveOptions()
    if options.replay_dir is None:
        options = replace(options, replay_dir=out_dir)
    session = InteractiveSession(scenario, mc, options)
    built = session.build()
    aborted = None
    try:
        table = simulate(built, progress=False, run_loop=session.loop)
    except RunAborted as e:
        # Outputs cover the session up to its last healthy check; the summary says so.
        aborted, table = e, e.table
    # The outputs describe what happened: the session's changes as schedules.
    built.scenario = session.recorded_scenario(float(table["time"][-1]))
    built.perturbation_times = sorted({t for t, _, _ in session.events})
    return write_run_outputs(
        built,
        table,
        out_dir,
        html,
        mc,
        aborted,
        extra=lambda folder: session.write_events(folder / EVENTS_FILE),
    )


__all__ = ["EVENTS_FILE", "run_interactive"]
