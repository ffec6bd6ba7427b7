"""Studies: a base (a scenario or a learning task) × named conditions × seeds → a table → a report.

* :mod:`~morf_drake.study.spec` — the one loader: study files of both kinds
  (simulation studies: :class:`~morf_drake.study.spec.Study`; learning
  studies: :class:`~morf_drake.study.spec.LearningStudy`), their points
* :mod:`~morf_drake.study.worker` — a simulation trial: one point's scenario, Diagram reuse,
  metrics
* :mod:`~morf_drake.study.learning` — a learning trial: one PIBB learning run per condition ×
  seed (parallel inside), evaluated; running and reporting a learning study
* :mod:`~morf_drake.study.engine` — :func:`~morf_drake.study.engine.run_study`: a simulation
  study's points on the executors (resume, progress)
* :mod:`~morf_drake.study.store` — results.csv, summary.csv, curves.csv, units, provenance,
  time series
* :mod:`~morf_drake.study.statistics` — statistics over a table: curves, knee, φ*(β),
  comparisons, learning curves (mean ± SD itself: :mod:`morf_drake.sample_stats`)
* :mod:`~morf_drake.study.report` — report.md with tables, figures and "published vs ours"
* :mod:`~morf_drake.cli.study` — the ``study`` (either kind) and ``sweep`` subcommands
"""
