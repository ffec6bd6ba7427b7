"""Parametric studies: study files, points, executors, the result store, analysis, reports.

* :mod:`~morf_drake.study.spec` — study files (typed YAML) and their points
* :mod:`~morf_drake.study.worker` — one point: scenario, Diagram reuse, metrics
* :mod:`~morf_drake.executors` — serial, local processes, Dask
* :mod:`~morf_drake.study.store` — results.csv, units, provenance, time series
* :mod:`~morf_drake.study.engine` — :func:`run_study` (resume, progress)
* :mod:`~morf_drake.study.statistics` — curves, knee, φ*(β), comparisons
* :mod:`~morf_drake.study.report` — report.md with tables and figures
* :mod:`~morf_drake.cli.study` — the ``study`` and ``sweep`` subcommands
"""
