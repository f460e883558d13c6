"""The headless run, as a user types it: python -m helpers ..."""

import json
import subprocess
import sys

import pytest

from helpers import evaluate, load_agent, make_env


def helpers_cli(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "helpers", *args], capture_output=True, text=True, cwd=cwd, timeout=600
    )


@pytest.mark.slow
def test_tuned_run_saves_an_agent_that_solves_cartpole_v1(tmp_path):
    out = tmp_path / "tuned"
    proc = helpers_cli("run", "--preset", "tuned", "--seed", "0", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""  # no warnings, no SDL noise
    assert "solved" in proc.stdout
    assert sorted(p.name for p in out.iterdir()) == ["agent.json", "agent.npz", "learning_curve.png", "summary.json"]
    assert (out / "learning_curve.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # Load it back and play 100 fresh episodes, on seeds the run never used.
    agent = load_agent(out / "agent")
    result = evaluate(make_env("CartPole-v1"), agent, episodes=100, seed=987_654)
    assert result.mean_return >= 475, str(result)
    assert json.loads((out / "summary.json").read_text())["solved"] is True


@pytest.mark.slow
def test_source_run_reproduces_the_source_result(tmp_path):
    out = tmp_path / "source"
    proc = helpers_cli("run", "--preset", "source", "--seed", "0", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["training_episodes"] == 2000
    assert summary["evaluation_mean_return"] < 0.5 * 475
    assert summary["solved"] is False
    agent = load_agent(out / "agent")
    assert agent.q_table.shape == (10, 10, 10, 10, 2)
    # The source's decay stops at the first value at or below its 0.01 minimum: 0.995**919.
    assert agent.epsilon == pytest.approx(0.995**919) and agent.epsilon < 0.01


def test_short_run_and_evaluate_command(tmp_path):
    out = tmp_path / "short"
    proc = helpers_cli("run", "--preset", "tuned", "--episodes", "5", "--eval-episodes", "3", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["training_episodes"] == 5 and summary["evaluation_episodes"] == 3
    proc = helpers_cli("evaluate", str(out / "agent"), "--episodes", "3")
    assert proc.returncode == 0 and "over 3 episodes" in proc.stdout


def test_help_explains_every_option():
    proc = helpers_cli("run", "--help")
    assert proc.returncode == 0
    for option in ("--preset", "--seed", "--episodes", "--eval-episodes", "--out", "--progress"):
        assert option in proc.stdout
    assert "source" in proc.stdout and "tuned" in proc.stdout


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["run", "--preset", "fast"], "invalid choice: 'fast'"),
        (["run", "--seed", "-1"], "expected a number >= 0, got -1"),
        (["run", "--seed", "abc"], "expected a whole number, got 'abc'"),
        (["run", "--episodes", "0"], "expected a number >= 1, got 0"),
        (["run", "--colour", "red"], "unrecognized arguments: --colour"),
        ([], "the following arguments are required: COMMAND"),
    ],
)
def test_bad_options_exit_with_status_2(args, words):
    proc = helpers_cli(*args)
    assert proc.returncode == 2
    assert words in proc.stderr
    assert "Traceback" not in proc.stderr


def test_evaluate_a_missing_agent_exits_with_status_2(tmp_path):
    proc = helpers_cli("evaluate", str(tmp_path / "nothing"))
    assert proc.returncode == 2
    assert "no saved agent at" in proc.stderr and "Traceback" not in proc.stderr


def test_evaluate_refuses_an_environment_that_does_not_fit(tmp_path):
    out = tmp_path / "short"
    assert helpers_cli("run", "--episodes", "1", "--eval-episodes", "1", "--out", str(out)).returncode == 0
    for env_id, words in (("CartPole-v9", "cannot create the environment"), ("MountainCar-v0", "actions but")):
        proc = helpers_cli("evaluate", str(out / "agent"), "--env", env_id, "--episodes", "1")
        assert proc.returncode == 2 and words in proc.stderr and "Traceback" not in proc.stderr


def test_out_that_cannot_be_created(tmp_path):
    (tmp_path / "file").write_text("x")
    proc = helpers_cli("run", "--episodes", "1", "--out", str(tmp_path / "file" / "inside"))
    assert proc.returncode == 2 and "cannot create the folder" in proc.stderr and "Traceback" not in proc.stderr


def test_out_must_be_a_folder(tmp_path):
    (tmp_path / "file").write_text("x")
    proc = helpers_cli("run", "--episodes", "1", "--out", str(tmp_path / "file"))
    assert proc.returncode == 2 and "is not a folder" in proc.stderr
