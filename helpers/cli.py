"""The complete project, headless (source section 7; notebook 07 runs the same steps).

Examples::

    python -m helpers run --preset tuned --seed 0 --out runs/tuned-0
    python -m helpers run --preset source --seed 0 --out runs/source-0
    python -m helpers evaluate runs/tuned-0/agent --episodes 100 --seed 123
    python -m helpers student            # student copies of the notebooks, into student/

``run`` trains, evaluates greedily on CartPole-v1 (100 episodes, 500-step limit), and writes into
the output folder:

* ``agent.npz`` and ``agent.json``: the saved agent (load it with ``helpers.load_agent``);
* ``learning_curve.png``: returns per episode with their moving average;
* ``summary.json``: the figures printed at the end.

Bad options exit with status 2 and a message that says what was expected.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path

from helpers.config import PRESETS, get_preset
from helpers.persistence import load_agent, save_agent
from helpers.plotting import plot_learning_curve
from helpers.training import EVALUATION_SEED_OFFSET, evaluate, make_env, run_experiment


def _non_negative_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a number >= 0, got {value}")
    return value


def _positive_int(text: str) -> int:
    value = _non_negative_int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a number >= 1, got {value}")
    return value


def build_parser() -> argparse.ArgumentParser:
    """The ``python -m helpers`` argument parser."""
    parser = argparse.ArgumentParser(
        prog="python -m helpers",
        description="Train and evaluate the course's tabular Q-learning agent on CartPole-v1, headless.",
    )
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    run = commands.add_parser(
        "run",
        help="train, evaluate, and save the agent, its learning curve and a summary",
        description="Train a Q-learning agent with a preset, evaluate it greedily on CartPole-v1 "
        "(500-step limit, solved at a mean of 475 over 100 episodes), and save the results.",
    )
    run.add_argument(
        "--preset",
        choices=sorted(PRESETS),
        default="tuned",
        help="'tuned' solves CartPole-v1; 'source' is the original tutorial's exact settings (default: tuned)",
    )
    run.add_argument(
        "--seed",
        type=_non_negative_int,
        default=0,
        help="seed of the agent's random generator and of the first env.reset (default: 0)",
    )
    run.add_argument(
        "--episodes",
        type=_positive_int,
        default=None,
        help="training episodes (default: the preset's own, 2000 for source)",
    )
    run.add_argument(
        "--eval-episodes",
        type=_positive_int,
        default=None,
        help="greedy evaluation episodes (default: 100, what the solved criterion needs)",
    )
    run.add_argument(
        "--out",
        type=Path,
        default=None,
        help="folder for agent.npz, agent.json, learning_curve.png and summary.json (default: runs/PRESET-seedSEED)",
    )
    run.add_argument("--progress", action="store_true", help="show progress bars")

    ev = commands.add_parser(
        "evaluate",
        help="play a saved agent greedily and report its mean return",
        description="Load an agent saved by 'run' and play it greedily on fresh CartPole-v1 episodes.",
    )
    ev.add_argument("agent", type=Path, help="the saved agent: DIR/agent (or DIR/agent.npz / .json)")
    ev.add_argument("--episodes", type=_positive_int, default=100, help="evaluation episodes (default: 100)")
    ev.add_argument(
        "--seed",
        type=_non_negative_int,
        default=EVALUATION_SEED_OFFSET + 12345,
        help="seed of the first evaluation episode (default: a seed no training run uses)",
    )
    ev.add_argument("--env", default="CartPole-v1", help="Gymnasium environment id (default: CartPole-v1)")

    st = commands.add_parser(
        "student",
        help="write the student copies of the notebooks (solutions replaced by stubs, outputs cleared)",
        description="Write student copies: every ### BEGIN SOLUTION ... ### END SOLUTION block becomes "
        "'# YOUR CODE HERE' + 'raise NotImplementedError()', and all outputs are cleared.",
    )
    st.add_argument("--source", type=Path, default=Path("notebooks"), help="solution notebooks (default: notebooks)")
    st.add_argument("--out", type=Path, default=Path("student"), help="where to write the copies (default: student)")
    return parser


def _run(args: argparse.Namespace) -> int:
    config = get_preset(args.preset)
    changes = {}
    if args.episodes is not None:
        changes["episodes"] = args.episodes
    if args.eval_episodes is not None:
        changes["eval_episodes"] = args.eval_episodes
    config = config.replace(**changes) if changes else config
    out: Path = args.out if args.out is not None else Path("runs") / f"{args.preset}-seed{args.seed}"
    if out.exists() and not out.is_dir():
        print(f"error: --out {out} exists and is not a folder.", file=sys.stderr)
        return 2
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        print(f"error: cannot create the folder --out {out}: {exc.strerror or exc}.", file=sys.stderr)
        return 2

    print(f"Training preset {args.preset!r}, seed {args.seed}, {config.episodes} episodes ...", flush=True)
    result = run_experiment(config, args.seed, progress=args.progress)
    training, evaluation = result.training, result.evaluation
    summary = {
        "preset": args.preset,
        "seed": args.seed,
        "env_id": config.env_id,
        "training_episodes": training.episodes,
        "training_steps": training.total_steps,
        "training_seconds": round(training.wall_time_s, 3),
        "training_steps_per_second": round(training.steps_per_second),
        "last_100_training_mean": float(training.returns[-100:].mean()),
        "evaluation_episodes": evaluation.episodes,
        "evaluation_first_seed": evaluation.first_seed,
        "evaluation_mean_return": evaluation.mean_return,
        "evaluation_std_return": evaluation.std_return,
        "threshold": evaluation.threshold,
        "solved": evaluation.solved,
    }
    save_agent(result.agent, out / "agent", config=config, metadata=summary)
    fig = plot_learning_curve(
        training.returns, threshold=training.threshold, title=f"CartPole-v1, preset {args.preset!r}, seed {args.seed}"
    )
    fig.savefig(out / "learning_curve.png", dpi=100)
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")

    print(training)
    print(evaluation)
    print(f"Saved: {out / 'agent.npz'}, {out / 'agent.json'}, {out / 'learning_curve.png'}, {out / 'summary.json'}")
    return 0


def _evaluate(args: argparse.Namespace) -> int:
    try:
        agent = load_agent(args.agent)
    except (FileNotFoundError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    try:
        env = make_env(args.env)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    try:
        result = evaluate(env, agent, episodes=args.episodes, seed=args.seed)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    finally:
        env.close()
    print(result)
    return 0


def _student(args: argparse.Namespace) -> int:
    from helpers.student import write_student_copies

    try:
        written = write_student_copies(args.source, args.out)
    except (FileNotFoundError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"Wrote {len(written)} student notebooks to {args.out}/")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``python -m helpers``; returns the exit status."""
    args = build_parser().parse_args(argv)
    commands = {"run": _run, "evaluate": _evaluate, "student": _student}
    return commands[args.command](args)
