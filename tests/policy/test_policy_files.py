"""Policy files: reference CPG-RBFN-framework jobs and the project format (SPEC 2.7, 2.9)."""

import json
import math

import numpy as np
import pytest

from morf_drake.policy.files import (
    Policy,
    policy_from_reference,
    read_policy,
    read_reference_job,
    write_policy,
)
from morf_drake.systems.motor import MotorLayer


def test_reference_base_file_gives_60_weights_in_the_documented_layout(reference):
    path = reference / "cpg_rbfn_framework" / "RL_job_base.json"
    job = read_reference_job(path)
    assert job.encoding == "indirect"
    assert job.base_weights.shape == (3, 20)
    raw = json.loads(path.read_text())["ParameterSet"]
    assert len(raw) == 60
    # Index j*20 + i: row j = BC, CF, FT; column i = kernel.
    for j in range(3):
        for i in (0, 9, 19):
            assert job.base_weights[j, i] == raw[j * 20 + i]
    # CF carries the standing offset (≈ 2 rad summed over kernels), BC is centred.
    rows = job.base_weights.sum(axis=1)
    assert rows[1] > 1.0 > abs(rows[0])


def test_reference_module_file_gives_sensor_weights(reference):
    job = read_reference_job(reference / "cpg_rbfn_framework" / "RL_job_obstacle.json")
    assert job.sensor_weights.shape == (3, 20)
    assert np.any(job.sensor_weights != 0.0)
    policy = policy_from_reference(
        reference / "cpg_rbfn_framework" / "RL_job_base.json",
        {"obstacle": reference / "cpg_rbfn_framework" / "RL_job_obstacle.json"},
    )
    np.testing.assert_array_equal(policy.modules["obstacle"], job.sensor_weights)


def test_project_policy_round_trip_is_lossless(tmp_path):
    rng = np.random.default_rng(0)
    for enc, shape in (
        ("indirect", (3, 20)),
        ("semi_indirect", (3, 3, 20)),
        ("direct", (6, 3, 20)),
    ):
        policy = Policy(
            base_weights=rng.normal(size=shape),
            encoding=enc,
            sigma2=0.05,
            phi=0.015 * math.pi,
            modules={"tilt": rng.normal(size=shape) * 1e-7, "obstacle": rng.normal(size=shape)},
            metadata={"seed": 3, "note": "unit test", "returns": [1.5, 2.25]},
        )
        path = write_policy(tmp_path / enc / "policy.json", policy)
        back = read_policy(path)
        assert back.encoding == enc and back.num_kernels == 20
        assert back.sigma2 == policy.sigma2 and back.phi == policy.phi
        np.testing.assert_array_equal(back.base_weights, policy.base_weights)
        assert set(back.modules) == {"tilt", "obstacle"}
        for k in back.modules:
            np.testing.assert_array_equal(back.modules[k], policy.modules[k])
        assert back.metadata == policy.metadata


def test_policy_applies_to_a_motor_layer():
    rng = np.random.default_rng(1)
    policy = Policy(
        base_weights=rng.normal(size=(3, 20)), modules={"tilt": rng.normal(size=(3, 20))}
    )
    m = MotorLayer(modules=("tilt",))
    ctx = m.CreateDefaultContext()
    policy.apply(m, ctx)
    np.testing.assert_array_equal(m.get_base_weights(ctx), policy.base_weights)
    np.testing.assert_array_equal(m.get_module_weights(ctx, "tilt"), policy.modules["tilt"])
    with pytest.raises(ValueError, match="does not match the layer"):
        policy.apply(
            MotorLayer(encoding="direct"), MotorLayer(encoding="direct").CreateDefaultContext()
        )


def test_missing_file_names_the_path(tmp_path):
    missing = tmp_path / "nope" / "RL_job_base.json"
    with pytest.raises(FileNotFoundError, match=str(missing)):
        read_reference_job(missing)
    with pytest.raises(FileNotFoundError, match=str(missing)):
        read_policy(missing)


def test_wrong_sizes_name_the_path_and_field(tmp_path):
    bad = tmp_path / "short.json"
    bad.write_text(json.dumps({"ParameterSet": [0.0] * 59, "checked": "indirect"}))
    with pytest.raises(ValueError, match=r"short.json: field ParameterSet must hold 60 numbers"):
        read_reference_job(bad)
    bad.write_text(json.dumps({"SensorParameterSet": [0.0] * 60}))
    with pytest.raises(ValueError, match="field ParameterSet is missing"):
        read_reference_job(bad)
    bad.write_text(json.dumps({"ParameterSet": [0.0] * 60, "checked": "weird"}))
    with pytest.raises(ValueError, match="field checked must be one of"):
        read_reference_job(bad)
    bad.write_text("{not json")
    with pytest.raises(ValueError, match="not valid JSON"):
        read_reference_job(bad)
    good = Policy(base_weights=np.zeros((3, 20))).to_dict()
    good["base_weights"] = np.zeros((3, 19)).tolist()
    bad.write_text(json.dumps(good))
    with pytest.raises(ValueError, match=r"short.json: base_weights must have shape \(3, 20\)"):
        read_policy(bad)
    good["format"] = "something-else"
    bad.write_text(json.dumps(good))
    with pytest.raises(ValueError, match="field format must be"):
        read_policy(bad)
    with pytest.raises(ValueError, match=r"sigma2 must be in \(0, inf\)"):
        Policy(base_weights=np.zeros((3, 20)), sigma2=0.0)
