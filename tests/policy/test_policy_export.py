"""Export to the reference JSON format: read back, the motor output is identical."""

import json

import numpy as np
import pytest

from morf_drake.cli.learn import run_policy  # noqa: F401 (the CLI entry exists)
from morf_drake.paths import reference_dir
from morf_drake.policy.files import (
    Policy,
    export_reference_job,
    read_reference_job,
    write_policy,
)
from morf_drake.systems.motor import MotorLayer


def _motor_outputs(encoding, base, modules=None, sensor=None):
    layer = MotorLayer(
        20, encoding, tuple(modules or {}), base_weights=base, module_weights=modules
    )
    ctx = layer.CreateDefaultContext()
    rng = np.random.default_rng(0)
    outs = []
    for _ in range(5):
        layer.kernels_input_port.FixValue(ctx, rng.random(20))
        layer.kernels_delayed_input_port.FixValue(ctx, rng.random(20))
        for name in modules or {}:
            layer.set_sensor(ctx, name, sensor)
        outs.append(np.array(layer.joint_targets_output_port.Eval(ctx)))
    return np.array(outs)


@pytest.mark.parametrize("encoding", ["indirect", "semi_indirect"])
def test_export_read_back_gives_the_identical_motor_output(tmp_path, encoding):
    rng = np.random.default_rng(3)
    shape = (3, 20) if encoding == "indirect" else (3, 3, 20)
    policy = Policy(base_weights=rng.normal(0, 0.2, shape), encoding=encoding)
    path = export_reference_job(policy, tmp_path / "job.json")
    job = read_reference_job(path)
    assert job.encoding == encoding
    np.testing.assert_array_equal(job.base_weights, policy.base_weights)
    np.testing.assert_array_equal(
        _motor_outputs(encoding, job.base_weights), _motor_outputs(encoding, policy.base_weights)
    )


def test_module_export_writes_sensor_parameter_set(tmp_path):
    rng = np.random.default_rng(4)
    policy = Policy(
        base_weights=rng.normal(0, 0.2, (3, 20)),
        modules={"obstacle": rng.normal(0, 0.2, (3, 20))},
    )
    path = export_reference_job(policy, tmp_path / "job.json", module="obstacle")
    job = read_reference_job(path)
    np.testing.assert_array_equal(job.sensor_weights, policy.modules["obstacle"])
    sensor = np.array([0.7, 0.7, 0.0, 0.0, 0.0, 0.0])
    mods = {"obstacle": job.sensor_weights}
    np.testing.assert_array_equal(
        _motor_outputs("indirect", job.base_weights, mods, sensor),
        _motor_outputs("indirect", policy.base_weights, dict(policy.modules), sensor),
    )
    data = json.loads(path.read_text())
    assert "noise_sensor_0" in data and "noise_0" not in data
    with pytest.raises(ValueError, match="--module must be one of"):
        export_reference_job(policy, tmp_path / "x.json", module="tilt")
    with pytest.raises(ValueError, match="direct cannot be exported"):
        export_reference_job(Policy(np.zeros((6, 3, 20)), encoding="direct"), tmp_path / "d.json")


def test_exported_file_has_the_reference_fields_and_shapes(tmp_path):
    ref = reference_dir()
    base_job = ref / "cpg_rbfn_framework" / "RL_job_base.json" if ref else None
    if base_job is None or not base_job.is_file():
        pytest.skip("reference material (shared/reference) absent: cannot compare fields")
    reference = json.loads(base_job.read_text())
    policy = Policy(
        base_weights=read_reference_job(base_job).base_weights, metadata={"iteration": 75}
    )
    data = json.loads(export_reference_job(policy, tmp_path / "job.json").read_text())
    assert set(data) == set(reference)
    for key, value in reference.items():
        assert type(data[key]) is type(value), key
        if isinstance(value, list):
            assert len(data[key]) == len(value), key
    assert data["ParameterSet"] == reference["ParameterSet"]  # lossless, same index convention
    assert data["checked"] == reference["checked"]


def test_cli_export(tmp_path):
    from morf_drake.cli import main

    policy = Policy(base_weights=np.full((3, 20), 0.1), metadata={"iteration": 3})
    src = write_policy(tmp_path / "policy.json", policy)
    out = tmp_path / "ref.json"
    assert main(["policy", "export", str(src), "--format", "reference", "--out", str(out)]) == 0
    assert read_reference_job(out).base_weights.tolist() == policy.base_weights.tolist()
    assert json.loads(out.read_text())["iteration"] == 3
    with pytest.raises(SystemExit) as e:
        main(["policy", "export", str(src), "--format", "other", "--out", str(out)])
    assert e.value.code == 2
