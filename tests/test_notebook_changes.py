"""Every change a notebook invites, applied: the notebook still runs to the end, with notes, not errors.

Each case edits a notebook the way a student would (a value in its "what you may change" block,
or the experiment a "Try it" cell suggests), runs it in a fresh kernel as a student's kernel runs
(no strict-claims variable), and requires that no cell ends in an error and nothing is written to
stderr. A case that changes the settings must also see the notebook say so. What each run printed
as notes is written to ``test-artifacts/notebook-changes.txt``.

The shipped notebooks themselves run under nbval with every claim strict (tests/conftest.py).
"""

from __future__ import annotations

import re
import time
from dataclasses import dataclass
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

from helpers.claims import STRICT_CLAIMS_VARIABLE

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = ROOT / "notebooks"
ARTIFACTS = ROOT / "test-artifacts"


@dataclass(frozen=True)
class Change:
    """One experiment: text replaced in a cell, and/or a code cell added at the end."""

    notebook: str
    name: str
    edits: tuple[tuple[str, str], ...] = ()
    cell: str = "what you may change"  # a text that picks the one cell the edits apply to
    append: str = ""  # a code cell added after the "Try it" heading (or at the end)
    changes_settings: bool = True

    @property
    def id(self) -> str:
        return f"{self.notebook[:3].rstrip('_')}-{re.sub(r'[^a-z0-9]+', '-', self.name.lower()).strip('-')}"


CHANGES = [
    # 01: the suggestions of its Try it, and a seed of our own.
    Change("01_environment", "lean rule on the angle only", (("LEAN_WEIGHT = 0.5", "LEAN_WEIGHT = 0.0"),)),
    Change("01_environment", "lean rule weight 2", (("LEAN_WEIGHT = 0.5", "LEAN_WEIGHT = 2.0"),)),
    Change(
        "01_environment",
        "a policy that looks only at the cart",
        append="def cart_policy(observation):\n    return int(observation[0] < 0)\n\n\n"
        "cart_runs = [play_episode(env, cart_policy, seed=SEED + i) for i in range(20)]\n"
        "print(np.mean([run['return'] for run in cart_runs]))",
        changes_settings=False,
    ),
    Change(
        "01_environment",
        "ten random episodes, another seed",
        (("N_EPISODES = 1000", "N_EPISODES = 10"), ("SEED = 0", "SEED = 5")),
    ),
    Change("01_environment", "another seed", (("SEED = 0", "SEED = 123"),)),
    # 03: its one setting, the seed.
    Change("03_agent", "seed 1", (("SEED = 0", "SEED = 1"),)),
    Change("03_agent", "seed 42", (("SEED = 0", "SEED = 42"),)),
    # 04: its settings block's example, the explorer's two questions, and changes of our own.
    Change(
        "04_training",
        "more episodes, slower decay",
        (("SEED = 0", "config = config.replace(episodes=500, epsilon_decay=0.99)\nSEED = 0"),),
    ),
    Change(
        "04_training",
        "explorer: epsilon floor 0.1",
        append="explorer = TrainingExplorer(config, seed=SEED)\nexplorer.epsilon_min.value = 0.1\n"
        "explorer.train(background=False)\nprint(explorer.result.evaluation)",
        changes_settings=False,
    ),
    Change(
        "04_training",
        "explorer: 20 pole-angle bins",
        append="explorer = TrainingExplorer(config, seed=SEED)\nexplorer.bins[2].value = 20\n"
        "explorer.train(background=False)\nprint(explorer.result.evaluation)",
        changes_settings=False,
    ),
    Change("04_training", "another seed", (("SEED = 0", "SEED = 3"),)),
    Change("04_training", "the source preset", (('config = get_preset("tuned")', 'config = get_preset("source")'),)),
    Change(
        "04_training",
        "few episodes",
        (('config = get_preset("tuned")', 'config = get_preset("tuned").replace(episodes=30)'),),
    ),
    Change(
        "04_training",
        "linear schedule, no discount",
        (
            (
                'config = get_preset("tuned")',
                'config = get_preset("tuned").replace(epsilon_schedule="linear", epsilon_decay_episodes=150, '
                "gamma=1.0)",
            ),
        ),
    ),
    # 05: the half-trained agent its settings block suggests, and changes of our own.
    Change(
        "05_evaluation",
        "a half-trained agent",
        (('config = get_preset("tuned")', 'config = get_preset("tuned").replace(episodes=100)'),),
    ),
    Change("05_evaluation", "the source preset", (('config = get_preset("tuned")', 'config = get_preset("source")'),)),
    Change("05_evaluation", "another seed", (("SEED = 0", "SEED = 8"),)),
    Change(
        "05_evaluation",
        "no exploration, one frame",
        (("EXPLORATION_EPSILON = 0.1", "EXPLORATION_EPSILON = 0.0"), ("FRAMES_TO_SHOW = 6", "FRAMES_TO_SHOW = 1")),
    ),
    # 06: its settings block's suggestion, "change SEED and compare", and changes of our own.
    Change(
        "06_visualizing",
        "a slower decay",
        (('config = get_preset("tuned")', 'config = get_preset("tuned").replace(epsilon_decay=0.99)'),),
    ),
    Change("06_visualizing", "a seed among SEEDS", (("SEED = 0", "SEED = 2"),)),
    Change(
        "06_visualizing",
        "a seed outside SEEDS, one seed",
        (("SEED = 0", "SEED = 9"), ("SEEDS = (0, 1, 2, 3, 4)", "SEEDS = (7,)")),
    ),
    Change("06_visualizing", "the source preset", (('config = get_preset("tuned")', 'config = get_preset("source")'),)),
    Change(
        "06_visualizing",
        "other windows, one episode watched",
        (
            ("WINDOW = 20", "WINDOW = 300"),
            ("WINDOWS_TO_COMPARE = (5, 20, 50)", "WINDOWS_TO_COMPARE = (10, 40)"),
            ("EPISODES_TO_WATCH = 5", "EPISODES_TO_WATCH = 1"),
        ),
    ),
    # 07: its settings block's and its Try it's suggestions, and changes of our own.
    Change(
        "07_complete_project",
        "tuned with fewer episodes",
        (('tuned = get_preset("tuned")', 'tuned = get_preset("tuned").replace(episodes=150)'),),
    ),
    Change(
        "07_complete_project",
        "tuned with far fewer episodes",
        (('tuned = get_preset("tuned")', 'tuned = get_preset("tuned").replace(episodes=60)'),),
    ),
    Change(
        "07_complete_project",
        "tuned with the source's cap",
        (('tuned = get_preset("tuned")', 'tuned = get_preset("tuned").replace(max_steps=200)'),),
    ),
    Change(
        "07_complete_project",
        "tuned with the source's ties",
        (('tuned = get_preset("tuned")', 'tuned = get_preset("tuned").replace(tie_break="first")'),),
    ),
    Change("07_complete_project", "other and more seeds", (("SEEDS = (0, 1, 2)", "SEEDS = (10, 11, 12, 13)"),)),
    Change(
        "07_complete_project",
        "the source preset twice",
        (('tuned = get_preset("tuned")', 'tuned = get_preset("source")'),),
    ),
    Change(
        "07_complete_project",
        "small bands",
        (("BAND_SEEDS = range(20)", "BAND_SEEDS = range(5)"), ("BAND_BUDGET = 50_000", "BAND_BUDGET = 1_000")),
    ),
    Change(
        "07_complete_project",
        "save and load the source agent",
        append="source_run = results['source'][0]\n"
        "save_agent(source_run.agent, folder / 'source_again', config=source)\n"
        "again = evaluate(env, load_agent(folder / 'source_again'), episodes=source_run.evaluation.episodes,\n"
        "                 seed=source_run.evaluation.first_seed)\n"
        "print(again.mean_return, source_run.evaluation.mean_return)",
        changes_settings=False,
    ),
    Change(
        "07_complete_project",
        "the source preset from a terminal",
        append="out = folder / 'runs' / 'source-0'\n"
        "run = ['run', '--preset', 'source', '--seed', '0', '--out', str(out)]\n"
        "for args in (run, ['evaluate', str(out / 'agent')]):\n"
        "    done = subprocess.run([sys.executable, '-m', 'helpers', *args], capture_output=True, text=True)\n"
        "    assert done.returncode == 0, done.stderr\n"
        "    print(done.stdout)",
        changes_settings=False,
    ),
    # 10: its Try it's suggestions.
    Change("10_conclusion", "another seed", (("SEED = 0", "SEED = 4"),)),
    Change("10_conclusion", "the source preset", (('config = get_preset("tuned")', 'config = get_preset("source")'),)),
    Change(
        "10_conclusion",
        "help and the terminal",
        append="import subprocess\nimport sys\nimport tempfile\n\nhelp(run_experiment)\n"
        "with tempfile.TemporaryDirectory() as out:\n"
        "    done = subprocess.run([sys.executable, '-m', 'helpers', 'run', '--preset', 'tuned', '--seed', '0',\n"
        "                           '--out', out], capture_output=True, text=True)\n"
        "assert done.returncode == 0, done.stderr\nprint(done.stdout)",
        changes_settings=False,
    ),
    # 02: the weaker agent its settings block suggests, the other preset, another seed, fewer episodes.
    Change(
        "02_discretization",
        "a weaker agent",
        (('config = get_preset("tuned")', 'config = get_preset("tuned").replace(episodes=100)'),),
    ),
    Change(
        "02_discretization", "the source preset", (('config = get_preset("tuned")', 'config = get_preset("source")'),)
    ),
    Change("02_discretization", "another seed", (("SEED = 0", "SEED = 11"),)),
    Change(
        "02_discretization",
        "few episodes watched",
        (("N_RANDOM_EPISODES = 1000", "N_RANDOM_EPISODES = 20"), ("N_GREEDY_EPISODES = 10", "N_GREEDY_EPISODES = 1")),
    ),
]


@pytest.fixture(scope="module", autouse=True)
def _fresh_log():
    (ARTIFACTS / "notebook-changes.txt").unlink(missing_ok=True)


def _apply(nb: nbformat.NotebookNode, change: Change) -> None:
    if change.edits:
        cells = [c for c in nb.cells if c.cell_type == "code" and change.cell in c.source]
        assert len(cells) == 1, f"{change.notebook}: {len(cells)} cells contain {change.cell!r}"
        for old, new in change.edits:
            assert cells[0].source.count(old) == 1, f"{change.notebook}: {old!r} is not in its cell exactly once"
            cells[0].source = cells[0].source.replace(old, new)
    if change.append:
        headings = [i for i, c in enumerate(nb.cells) if c.cell_type == "markdown" and c.source.startswith("## Try it")]
        at = headings[-1] + 1 if headings else len(nb.cells)
        nb.cells.insert(at, nbformat.v4.new_code_cell(change.append))


def _text(output: nbformat.NotebookNode) -> str:
    if output.output_type == "stream":
        return output.text
    if output.output_type == "error":
        return "\n".join(output.traceback)
    return str(output.get("data", {}).get("text/plain", ""))


@pytest.mark.slow
@pytest.mark.parametrize("change", CHANGES, ids=lambda c: c.id)
def test_a_changed_notebook_runs_to_the_end(change, monkeypatch):
    path = NOTEBOOKS / f"{change.notebook}.ipynb"
    nb = nbformat.read(path, as_version=4)
    _apply(nb, change)
    monkeypatch.delenv(STRICT_CLAIMS_VARIABLE, raising=False)  # the kernel starts as a student's does
    client = NotebookClient(
        nb, timeout=600, kernel_name="python3", allow_errors=True, resources={"metadata": {"path": str(NOTEBOOKS)}}
    )
    start = time.perf_counter()
    client.execute()
    seconds = time.perf_counter() - start

    problems, notes = [], []
    for index, cell in enumerate(nb.cells):
        for output in cell.get("outputs", []):
            text = _text(output)
            if output.output_type == "error":
                problems.append(f"cell {index} failed: {output.ename}: {output.evalue}\n{text[-1500:]}")
            elif output.output_type == "stream" and output.name == "stderr":
                problems.append(f"cell {index} wrote to stderr: {text[:500]}")
            notes += [line for line in text.splitlines() if line.startswith("ⓘ")]
    ARTIFACTS.mkdir(exist_ok=True)
    with open(ARTIFACTS / "notebook-changes.txt", "a", encoding="utf-8") as log:
        log.write(f"\n## {change.id} ({seconds:.1f} s)\n" + "".join(f"{note}\n" for note in notes))
    assert not problems, f"{change.notebook} with '{change.name}':\n" + "\n".join(problems)
    if change.changes_settings:
        assert any(note.startswith("ⓘ Your settings:") for note in notes), "the notebook did not see the change"
