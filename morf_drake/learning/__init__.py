"""morf_drake.learning: PIBB, rewards, roll-outs and policy files.

The public API of a learning run from Python::

    from morf_drake.learning import learn, load_task, read_learning_csv, read_policy

    task = load_task("base_walking", ["pibb.iterations=3"])   # a bundled task + overrides
    outcome = learn(task, "results/base", workers=2)   # learning.csv, policy.json, …
    curve = read_learning_csv(outcome.out_dir / "learning.csv")
    policy = read_policy(outcome.out_dir / "policy.json")

With ``workers`` > 1 the roll-outs run in spawned processes, which re-import
the calling script: keep a script's top-level code under
``if __name__ == "__main__":`` (``workers=1`` runs them in this process).

``learn``, ``load_task``, ``read_learning_csv``, ``Pibb`` and ``PibbSettings``
are imported on first use (they pull in the scenario and simulation code).
"""

from morf_drake.policy.files import (
    Policy,
    ReferenceJob,
    policy_from_reference,
    read_policy,
    read_reference_job,
    write_policy,
)

#: Names imported lazily: name -> module.
_LAZY = {
    "learn": "morf_drake.learning.train",
    "LearnOutcome": "morf_drake.learning.train",
    "read_learning_csv": "morf_drake.learning.table",
    "load_task": "morf_drake.learning.task",
    "LearningTask": "morf_drake.learning.task",
    "Pibb": "morf_drake.learning.pibb",
    "PibbSettings": "morf_drake.learning.pibb",
}


def __getattr__(name: str):
    if name in _LAZY:
        # why: importing morf_drake.learning (every submodule does, and so do the roll-out
        # workers) stays light; these names pull in the scenario and simulation code
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'morf_drake.learning' has no attribute {name!r}")


__all__ = [
    "LearnOutcome",
    "LearningTask",
    "Pibb",
    "PibbSettings",
    "Policy",
    "ReferenceJob",
    "learn",
    "load_task",
    "policy_from_reference",
    "read_learning_csv",
    "read_policy",
    "read_reference_job",
    "write_policy",
]
