"""A new user's mistakes at the command line: one line, exit 2, nothing written; Ctrl-C and Ctrl-D.

Each bad input runs through the command line's ``main`` in the test's process,
with file-descriptor capture (everything written to stdout/stderr, by any
handler); one of them also runs through ``python -m morf_drake.cli`` in a
subprocess (the process's real exit status and stderr, including anything
Python itself would print). The Ctrl-C/Ctrl-D cases use real processes (a
signal, a terminal). With stderr redirected and the progress option on, a run
that got as far as simulating would say so on stderr ("simulating ..."), so
"exactly one line" also shows that the error came before any simulation.
"""

import io
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from morf_drake.cli.main import EXIT_INTERRUPTED, EXIT_USAGE, main


def _cli(*args, cwd=None, timeout=120):
    return subprocess.run(
        [sys.executable, "-m", "morf_drake.cli", *map(str, args)],
        capture_output=True,
        text=True,
        timeout=timeout,
        cwd=cwd,
    )


def _tree(folder: Path) -> set[str]:
    return {str(p.relative_to(folder)) for p in folder.rglob("*")}


def _bad_inputs(tmp: Path):
    (tmp / "a_file").write_text("not a folder")
    out = tmp / "out"
    return {
        "set_yaml": (
            ["run", "quickstart", "--out", out, "--set", "controller.phi0=[0.3"],
            "controller.phi0",
        ),
        "out_is_a_file": (["run", "quickstart", "--out", tmp / "a_file"], "--out"),
        "html_unwritable": (
            ["run", "quickstart", "--out", out, "--html", tmp / "a_file" / "replay.html"],
            "--html",
        ),
        "diagram_depth": (
            ["diagram", "quickstart", "--svg", tmp / "d.svg", "--depth", "-1"],
            "--depth",
        ),
        "duration": (["run", "quickstart", "--out", out, "--duration", "-3"], "--duration"),
    }


def _main(args, capfd) -> subprocess.CompletedProcess:
    """``main(args)`` in this process, as a finished process: exit status, stdout, stderr."""
    capfd.readouterr()
    try:
        rc = main([str(a) for a in args])
    except SystemExit as e:  # argparse's own errors
        rc = e.code
    out, err = capfd.readouterr()
    return subprocess.CompletedProcess(args, rc, out, err)


def _check_one_line_exit_2(r, case, named):
    assert r.returncode == EXIT_USAGE, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert named in lines[0] and "error" in lines[0]
    assert "Traceback" not in r.stderr and r.stdout == ""
    if case == "duration":
        # A bad --duration is blamed on --duration, not on --set.
        assert "--set" not in r.stderr and "-3" in r.stderr


@pytest.mark.parametrize(
    "case", ["set_yaml", "out_is_a_file", "html_unwritable", "diagram_depth", "duration"]
)
def test_bad_input_is_one_line_exit_2_and_writes_nothing(case, tmp_path, capfd):
    args, named = _bad_inputs(tmp_path)[case]
    before = _tree(tmp_path)
    _check_one_line_exit_2(_main(args, capfd), case, named)
    assert _tree(tmp_path) == before


def test_bad_input_through_the_python_process(tmp_path):
    """The process's exit status and its whole stderr, for one bad input."""
    args, named = _bad_inputs(tmp_path)["html_unwritable"]
    before = _tree(tmp_path)
    _check_one_line_exit_2(_cli(*args), "html_unwritable", named)
    assert _tree(tmp_path) == before


def test_ctrl_c_during_a_run_is_clean_and_leaves_no_output(tmp_path):
    out = tmp_path / "run"
    proc = subprocess.Popen(
        [sys.executable, "-m", "morf_drake.cli", "run", "quickstart", "--out", str(out),
         "--html", str(out / "replay.html")],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        # Ctrl-C as in a terminal, also when pytest itself was started in the
        # background (which a shell does with SIGINT ignored, inherited here).
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )  # fmt: skip
    try:
        # The one line a redirected run prints when its simulation starts.
        assert proc.stderr.readline().startswith("morf-drake: simulating")
        time.sleep(0.5)
        proc.send_signal(signal.SIGINT)
        stdout, stderr = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == EXIT_INTERRUPTED
    assert stderr.strip().splitlines() == ["morf-drake: interrupted; no outputs written"]
    assert "Traceback" not in stderr and stdout == ""
    assert _tree(tmp_path) == set()


def test_ctrl_c_while_writing_outputs_keeps_the_previous_run(tmp_path, monkeypatch, capsys):
    out = tmp_path / "run"
    args = ["run", "morf_open_loop", "--out", str(out), "--duration", "0.3", "--no-progress"]
    assert main(args) == 0
    old = {p.name: p.read_bytes() for p in out.iterdir()}

    def interrupted(*_args, **_kwargs):
        raise KeyboardInterrupt

    import morf_drake.run as run_app

    monkeypatch.setattr(run_app, "overview_figure", interrupted)
    capsys.readouterr()
    assert main([*args[:5], "0.5", "--no-progress"]) == EXIT_INTERRUPTED
    assert "Traceback" not in capsys.readouterr().err
    # The earlier run's files as they were, and no staging folder left behind.
    assert {p.name: p.read_bytes() for p in out.iterdir()} == old
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


class _Terminal(io.StringIO):
    def isatty(self):
        return True


@pytest.mark.parametrize("key", [EOFError, KeyboardInterrupt], ids=["ctrl-d", "ctrl-c"])
def test_ctrl_d_or_ctrl_c_at_the_meshcat_prompt_exits_cleanly(key, tmp_path, monkeypatch, capsys):
    asked = []

    def press(prompt=""):
        asked.append(prompt)
        raise key

    monkeypatch.setattr(sys, "stdin", _Terminal())
    monkeypatch.setattr("builtins.input", press)
    out = tmp_path / "o"
    rc = main(["run", "morf_open_loop", "--out", str(out), "--duration", "0.2", "--meshcat",
               "--no-progress"])  # fmt: skip
    assert rc == 0
    assert asked and "press Enter" in asked[0]
    assert "Traceback" not in capsys.readouterr().err
    assert (out / "summary.json").is_file()


def test_ctrl_d_on_a_real_terminal_at_the_meshcat_prompt(tmp_path):
    import os
    import pty

    master, slave = pty.openpty()
    out = tmp_path / "o"
    proc = subprocess.Popen(
        [sys.executable, "-m", "morf_drake.cli", "run", "morf_open_loop", "--out", str(out),
         "--duration", "0.2", "--meshcat", "--no-progress"],
        stdin=slave, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    os.close(slave)
    try:
        seen = ""
        while "press Enter" not in seen:
            chunk = proc.stdout.read(1)
            assert chunk, f"no prompt; stderr: {proc.stderr.read()}"
            seen += chunk
        os.write(master, b"\x04")  # Ctrl-D at the start of a line: end of input
        stdout, stderr = proc.communicate(timeout=60)
    finally:
        proc.kill()
        os.close(master)
    assert proc.returncode == 0, stderr
    assert "Traceback" not in stderr
    assert (out / "summary.json").is_file()


def test_warnings_before_a_fatal_error_are_part_of_its_one_line(tmp_path, monkeypatch, capfd):
    """Two current steps after a 5 s run's end warn; a later failure is still one line."""
    cli_main = sys.modules[main.__module__]  # the module (``morf_drake.cli.main`` is the function)

    def refuse(_scenario):
        raise ValueError("a builder option is wrong")

    monkeypatch.setattr(cli_main, "build_scenario", refuse)
    svg = tmp_path / "d.svg"
    rc = main(["diagram", "sled_light_dil", "--svg", str(svg), "--set", "duration=5"])
    out, err = capfd.readouterr()
    lines = err.strip().splitlines()
    assert rc == EXIT_USAGE and not out and not svg.exists()
    assert len(lines) == 1, err
    assert lines[0].startswith("morf-drake: error: a builder option is wrong (after 2 warnings: ")
    assert "current[0].time = 60 s" in lines[0] and "current[1].time = 120 s" in lines[0]
    # Without the failure the same warnings are printed, one line each.
    monkeypatch.undo()
    assert main(["diagram", "sled_light_dil", "--svg", str(svg), "--set", "duration=5"]) == 0
    _, err = capfd.readouterr()
    warned = [ln for ln in err.splitlines() if ln.startswith("morf-drake: warning: ")]
    assert len(warned) == 2, err
