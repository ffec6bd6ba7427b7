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
"""

from morf_drake.learning.pibb import Pibb, PibbSettings
from morf_drake.learning.table import read_learning_csv
from morf_drake.learning.task import LearningTask, load_task
from morf_drake.learning.train import LearnOutcome, learn
from morf_drake.policy.files import (
    Policy,
    ReferenceJob,
    policy_from_reference,
    read_policy,
    read_reference_job,
    write_policy,
)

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
