"""`morf-drake bench`: the entry point finds the benchmark scripts, runs them, writes JSON;
the timing harness they share (``benchmarks/harness.py``)."""

import json

import numpy as np
import pytest

from morf_drake.bench import available, load
from morf_drake.cli import main


def test_bench_lists_the_speed_benchmarks():
    names = available()
    assert {"plant_floor", "scenario_speed"} <= set(names)


def test_unknown_benchmark_is_a_one_line_error(capsys):
    assert main(["bench", "no_such_bench"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no_such_bench" in err[0] and "plant_floor" in err[0]


def test_scenario_speed_writes_json(tmp_path, capsys):
    assert (
        main(
            ["bench", "scenario_speed", "--duration", "0.1", "--reps", "1", "--out", str(tmp_path)]
        )
        == 0
    )
    data = json.loads((tmp_path / "scenario_speed.json").read_text())
    assert data["duration"] == 0.1 and data["reps"] == 1
    assert data["scenarios"]["quickstart"]["wall"] > 0
    assert "| quickstart |" in capsys.readouterr().out


def test_plant_floor_measures_floor_builtin_pd_and_a_controller(tmp_path, capsys):
    """The floor benchmark builds all its variants on the current robot API and writes JSON."""
    out = tmp_path / "plant_floor.json"
    args = ["--duration", "0.2", "--reps", "1", "--steps", "0.004"]
    args += ["--controllers", "quickstart", "--json", str(out)]
    load("plant_floor").main(args)
    text = capsys.readouterr().out
    for variant in ("floor", "builtin_pd", "quickstart", "quickstart replay"):
        assert f"| {variant} |" in text
    assert out.is_file()


def test_controller_overhead_times_a_scenario_against_its_replay(tmp_path, capsys):
    out = tmp_path / "controller_overhead.json"
    args = ["--duration", "0.1", "--reps", "2", "--steps", "0.016666666666666666"]
    args += ["--controllers", "quickstart", "--json", str(out)]
    load("controller_overhead").main(args)
    data = json.loads(out.read_text())
    row = data["steps"]["16.7 ms"]
    assert set(row) == {
        "quickstart A",
        "quickstart B",
        "quickstart replay A",
        "quickstart replay B",
    }
    assert row["quickstart A"]["ratio_to_replay"] > 0 and row["quickstart replay B"]["min"] > 0
    s = row["quickstart A"]["ratio_to_replay_spread"]
    assert s["low"] <= s["ratio"] <= s["high"]
    text = capsys.readouterr().out
    assert "| 16.7 ms | quickstart A |" in text
    assert "| 16.7 ms | A/A: quickstart B / quickstart A (estimator segments) |" in text


def test_plant_floor_prints_the_a_a_row_and_each_ratio_with_its_range(tmp_path, capsys):
    """Rounds are interleaved; every variant gets one sample per round; minima and ranges."""
    out = tmp_path / "plant_floor.json"
    args = ["--duration", "0.1", "--reps", "3", "--steps", "0.016666666666666666"]
    args += ["--controllers", "--estimator", "min", "--json", str(out)]
    load("plant_floor").main(args)
    text = capsys.readouterr().out
    for how in ("min", "segments"):
        assert f"| 16.7 ms | A/A: floor (again) / floor (estimator {how}) |" in text
    data = json.loads(out.read_text())
    assert data["estimator"] == "min" and data["reps"] == 3
    runs = data["steps"]["16.7 ms"]["runs"]
    assert set(runs) == {"floor", "floor (again)", "builtin_pd"}
    for r in runs.values():
        samples = r["total"]["cpu_samples"]
        assert len(samples) == 3 and r["total"]["cpu"] == min(samples)
        # pieces: setup, one AdvanceTo per simulated second (here one), rest, post
        assert len(r["pieces"]) == 3 and all(len(p) == 4 for p in r["pieces"])
        assert [sum(p) for p in r["pieces"]] == pytest.approx(samples)
        assert r["total"]["cpu_segments"] <= r["total"]["cpu"]
    aa = runs["floor (again)"]["cpu_ratio_to_floor_total_spread"]
    assert aa["low"] <= aa["ratio"] <= aa["high"]
    assert aa["ratio"] == runs["floor (again)"]["total"]["cpu"] / runs["floor"]["total"]["cpu"]
    assert runs["floor (again)"]["a_a"]["min"]["ratio"] == aa["ratio"]


def test_plant_floor_segments_estimator_sums_each_pieces_minimum(tmp_path):
    out = tmp_path / "plant_floor.json"
    args = ["--duration", "2", "--reps", "2", "--steps", "0.016666666666666666"]
    args += ["--controllers", "--estimator", "segments", "--json", str(out)]
    load("plant_floor").main(args)
    data = json.loads(out.read_text())
    assert data["estimator"] == "segments"
    for r in data["steps"]["16.7 ms"]["runs"].values():
        pieces = r["pieces"]  # setup, 2 s in two AdvanceTo calls, rest, post
        assert len(pieces) == 2 and all(len(p) == 5 for p in pieces)
        assert r["total"]["cpu"] == pytest.approx(
            sum(min(col) for col in zip(*pieces, strict=True))
        )


def test_plant_floor_rebuild_times_a_fresh_build_each_round(tmp_path, monkeypatch):
    pf = load("plant_floor")
    built = []
    make_run = pf.make_run
    monkeypatch.setattr(pf, "make_run", lambda v, *a: built.append(v.label) or make_run(v, *a))
    out = tmp_path / "plant_floor.json"
    args = ["--duration", "0.05", "--reps", "2", "--steps", "0.016666666666666666"]
    pf.main([*args, "--controllers", "--rebuild", "--json", str(out)])
    # three variants, each built once before the rounds and once per round
    assert sorted(built) == sorted(["floor", "floor (again)", "builtin_pd"] * 3)
    assert json.loads(out.read_text())["rebuild"] is True


def test_ratio_spread_is_the_ratio_of_minima_with_halves_and_bootstrap():
    harness = load("harness")
    num = np.array([2.0, 1.2, 1.5, 1.1, 3.0, 1.3])
    den = np.array([1.0, 1.1, 1.0, 2.0, 1.0, 1.0])
    s = harness.ratio_spread(num, den, np.random.default_rng(0))
    assert s["ratio"] == 1.1
    assert s["even"] == 1.5 / 1.0 and s["odd"] == 1.1 / 1.0
    assert s["low"] <= 1.1 <= s["high"] and s["high"] >= 1.5
    assert s["low"] <= s["bootstrap"][0] <= s["bootstrap"][1] <= s["high"]


def test_a_target_straddled_by_the_range_is_unresolved():
    harness = load("harness")
    assert harness.met({"ratio": 1.05, "low": 1.02, "high": 1.08}, 1.10) == "True"
    assert harness.met({"ratio": 1.05, "low": 1.02, "high": 1.12}, 1.10) == "True (unresolved)"
    assert harness.met({"ratio": 1.15, "low": 1.12, "high": 1.18}, 1.10) == "False"


def test_harness_estimators_sum_piece_minima_or_take_the_whole_minimum():
    harness = load("harness")
    p = np.array([[1.0, 5.0], [3.0, 2.0]])
    assert harness.ESTIMATORS["segments"](p) == 3.0 and harness.ESTIMATORS["min"](p) == 5.0
    sample = {"setup": (0, 0.5), "advance": (0, 2.5), "post": (0, 0.25), "segments": [1.0, 1.25]}
    assert harness.pieces(sample) == [0.5, 1.0, 1.25, 0.25, 0.25]
    assert harness.pieces(0.5) == [0.5] and harness.pieces([1, 2]) == [1.0, 2.0]
    # rounds that differ in pieces: whole runs only
    assert harness.pieces_array([[1.0, 2.0], [4.0]]).tolist() == [[3.0], [4.0]]


def test_harness_measure_interleaves_rounds_and_prints_ranges_and_the_a_a_row(capsys):
    harness = load("harness")
    calls = []
    times = {"a": [[1.0, 2.0]] * 4, "a again": [[1.0, 2.0]] * 4, "b": [[2.0, 3.0], [3.0, 2.0]] * 2}

    def variant(name):
        it = iter([[9.0, 9.0], *times[name]])  # the first (warm-up) run is not counted
        return lambda: calls.append(name) or next(it)

    m = harness.measure(
        {k: variant(k) for k in times}, 4, baseline="a", again=("a again", "a"), seed=1
    )
    # one warm-up each, then every variant once per round in a shuffled order
    assert sorted(calls[:3]) == ["a", "a again", "b"]
    rounds = [calls[3 + 3 * r : 6 + 3 * r] for r in range(4)]
    assert all(sorted(r) == ["a", "a again", "b"] for r in rounds)
    assert len({tuple(r) for r in rounds}) > 1
    b = m["variants"]["b"]
    assert b["estimate"] == 4.0 and b["min"] == 5.0 and b["median"] == 5.0
    assert b["range"]["low"] <= 4.0 <= b["range"]["high"]
    assert m["ratios"]["b / a"]["ratio"] == 4.0 / 3.0 and "a again / a" in m["ratios"]
    assert m["a_a"]["segments"]["ratio"] == 1.0 == m["a_a"]["min"]["ratio"]
    harness.print_table(m, label="x")
    text = capsys.readouterr().out
    assert "| x | b | 4.0000 [4.0000–5.0000] | 5.0000 / 5.0000 | 5.0000 | 5.0000 |" in text
    assert "| x | **b / a** | **1.333 [" in text
    assert "| x | A/A: a again / a (estimator min) | 1.000 [1.000–1.000] |" in text
    with pytest.raises(ValueError, match="rounds"):
        harness.measure({"a": lambda: 1.0}, 0)


def test_plant_floor_variants_pair_each_controller_with_its_replay():
    pf = load("plant_floor")
    labels = [v.label for v in pf.variants(1 / 60, ["morf_reference_policy"], ["cxx"])]
    assert labels == [
        "floor",
        "floor (again)",
        "builtin_pd",
        "morf_reference_policy",
        "morf_reference_policy [cxx layers]",
        "morf_reference_policy replay",
    ]
    v = pf.variants(1 / 60, ["quickstart"])[3]
    assert pf.Variant.from_json(v.to_json()) == v
    # At MORF's default step the floor with the former plant settings is measured too.
    at_default = pf.variants(pf.MORF_TIME_STEP, [])
    assert [v.kind for v in at_default] == ["floor", "floor", "former_floor", "builtin_pd"]


def test_isolated_worker_runs_its_variant_in_another_process(tmp_path):
    pf = load("plant_floor")
    worker = pf.Worker(pf.Variant("floor", "floor", 1 / 60), 0.05, None, tmp_path)
    try:
        assert worker.run is not None, worker.why
        first, second = worker.sample(), worker.sample()
        for s in (first, second):
            assert set(s) == {"setup", "advance", "post", "total", "segments"}
            assert s["advance"][1] > 0 and sum(s["segments"]) <= s["advance"][1]
    finally:
        worker.close()
    assert worker.proc.returncode == 0


def test_callgrind_total_reads_the_summary_line(tmp_path):
    pf = load("plant_floor")
    cg = tmp_path / "callgrind.out"
    cg.write_text("# callgrind format\nevents: Ir\nfn=x\n0 5\nsummary: 123456\ntotals: 123456\n")
    assert pf.callgrind_total(cg) == 123456
    cg.write_text("events: Ir\n")
    with pytest.raises(ValueError, match="summary"):
        pf.callgrind_total(cg)
    cmd = pf.callgrind_command(tmp_path / "out")
    assert "--toggle-collect=*Simulator*AdvanceTo*" in cmd and "--collect-atstart=no" in cmd


@pytest.mark.parametrize(
    "args, field",
    [
        (["--reps", "0"], "--reps"),
        (["--duration", "-1"], "--duration"),
        (["--steps", "0"], "--steps"),
        (["--rebuild", "--isolate"], "--rebuild"),
    ],
)
def test_plant_floor_rejects_bad_options(args, field, capsys):
    with pytest.raises(SystemExit) as exc:
        load("plant_floor").main(args)
    assert exc.value.code == 2
    assert field in capsys.readouterr().err


def test_benchmarks_import_each_other_as_siblings_without_touching_the_path():
    """Shared code lives in harness.py (or a sibling script), imported as a module."""
    from morf_drake.bench import benchmarks_dir

    for path in sorted(benchmarks_dir().glob("*.py")):
        text = path.read_text(encoding="utf-8")
        assert "sys.path" not in text, path.name
        assert "spec_from_file_location" not in text or path.name == "figure_cost.py", path.name
    assert load("controller_overhead").plant_floor is load("plant_floor")


def test_learn_reports_each_iteration_batch_for_the_learning_benchmark(tmp_path):
    """``learn(batch_times=...)``: the public hook benchmarks/learning.py times a run with."""
    import time

    from morf_drake.learning.task import load_task
    from morf_drake.learning.train import learn

    task = load_task(
        "base_walking", ["pibb.iterations=1", "pibb.rollouts=2", "rollout.duration=1.5"]
    )
    marks: list = []
    t0 = time.perf_counter()
    out = learn(task, tmp_path / "run", workers=1, progress=False, batch_times=marks)
    assert out.iterations_done == 2 and len(marks) == 2
    assert t0 < marks[0][0] < marks[0][1] <= marks[1][0] < marks[1][1] < time.perf_counter()
