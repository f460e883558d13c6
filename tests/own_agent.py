"""Notebook 04's exercise 3 answered as a student would, and the usual slips, for the tests.

The reference answer is read from the notebook itself (its solution cells), so the tests always
check the class the course teaches.
"""

from __future__ import annotations

import re
from pathlib import Path

import nbformat
import numpy as np

NOTEBOOK = Path(__file__).resolve().parents[1] / "notebooks" / "04_training.ipynb"


def reference_source() -> str:
    """``decay_epsilon`` and ``MyAgent`` as notebook 04's solutions write them, as one module."""
    cells = nbformat.read(NOTEBOOK, as_version=4).cells
    wanted = {"ex04-decay-epsilon", "ex04-agent-class"}
    parts = [c.source for c in cells if c.metadata.get("nbgrader", {}).get("grade_id") in wanted]
    assert len(parts) == 2, "notebook 04 lost one of its exercise cells"
    text = "import numpy as np\n\n\n" + "\n\n\n".join(parts) + "\n"
    return re.sub(r"^[ \t]*### (BEGIN|END) SOLUTION[ \t]*\n", "", text, flags=re.M)


def reference_class() -> type:
    namespace: dict = {}
    exec(compile(reference_source(), str(NOTEBOOK), "exec"), namespace)
    return namespace["MyAgent"]


MyAgent = reference_class()


class NeverExplores(MyAgent):
    def choose_action(self, state):
        return int(np.argmax(self.q_table[state]))


class BootstrapsOnTerminal(MyAgent):
    def update_q_value(self, state, action, reward, next_state, terminated):
        cell = state + (action,)
        target = reward + self.gamma * self.q_table[next_state].max()
        self.q_table[cell] += self.alpha * (target - self.q_table[cell])


class DecaysBelowTheFloor(MyAgent):
    def decay_epsilon(self):
        if self.epsilon > self.config.epsilon_min:  # the original tutorial's test-then-multiply
            self.epsilon *= self.config.epsilon_decay


class NoLearningRateDecay(MyAgent):
    decay_learning_rate = None


class OnlyATable:
    def __init__(self, config, rng, n_actions=2):
        self.discretizer = config.make_discretizer()
        self.q_table = np.zeros(self.discretizer.shape + (n_actions,))
