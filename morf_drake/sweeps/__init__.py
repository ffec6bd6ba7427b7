"""Parametric studies: study files, points, executors, the result store, analysis, reports.

* :mod:`~morf_drake.sweeps.study` — study files (typed YAML) and their points
* :mod:`~morf_drake.sweeps.worker` — one point: scenario, Diagram reuse, metrics
* :mod:`~morf_drake.sweeps.executors` — serial, local processes, Dask
* :mod:`~morf_drake.sweeps.store` — results.csv, units, provenance, time series
* :mod:`~morf_drake.sweeps.engine` — :func:`run_study` (resume, progress)
* :mod:`~morf_drake.sweeps.analysis` — curves, knee, φ*(β), comparisons
* :mod:`~morf_drake.sweeps.report` — report.md with tables and figures
* :mod:`~morf_drake.sweeps.cli` — the ``study`` and ``sweep`` subcommands
"""
