"""Cost of adding each shipped robot model to a plant: from its file vs from its text.

Prints, per model, the mean wall time of ``Parser.AddModels(file)`` and of
``morf_drake.robots.model_text.add_model_file`` (``AddModelsFromString`` on the
file's text, read once), over ``--repeats`` fresh plants each::

    python benchmarks/model_parse.py --repeats 20
"""

from __future__ import annotations

import argparse
import time

from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.systems.framework import DiagramBuilder

from morf_drake.paths import models_dir
from morf_drake.robots.model_text import add_model_file

MODELS = ("morf/morf.sdf", "sled_leg/sled_leg_light.sdf", "gummiarm/gummiarm.sdf")


def _mean_seconds(add, repeats: int) -> float:
    total = 0.0
    for _ in range(repeats):
        plant, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=1e-3), DiagramBuilder())
        parser = Parser(plant)
        start = time.perf_counter()
        add(parser)
        total += time.perf_counter() - start
    return total / repeats


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=20, help="plants per model and route")
    args = ap.parse_args(argv)
    if args.repeats < 1:
        ap.error(f"--repeats must be >= 1, got {args.repeats}")
    print(f"{'model':30s} {'AddModels(file) ms':>19s} {'from text ms':>13s} {'ratio':>6s}")
    for rel in MODELS:
        path = models_dir() / rel
        add_model_file(
            Parser(AddMultibodyPlant(MultibodyPlantConfig(), DiagramBuilder())[0]), path
        )
        file_s = _mean_seconds(lambda p, path=path: p.AddModels(str(path)), args.repeats)
        text_s = _mean_seconds(lambda p, path=path: add_model_file(p, path), args.repeats)
        print(f"{rel:30s} {file_s * 1e3:19.1f} {text_s * 1e3:13.1f} {file_s / text_s:6.1f}")


if __name__ == "__main__":
    main()
