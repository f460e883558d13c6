"""helpers.tabular: SARSA, Q-learning, Expected SARSA and Double Q-learning on small tables (notebook 08b).

* :mod:`helpers.tabular.methods`: one short class per method, over whole-number states, beside the
  pure functions that compute each method's target.
* :mod:`helpers.tabular.examples`: the book's Example 6.6 (cliff walking, on Gymnasium's
  ``CliffWalking-v1``) and Example 6.7 (maximization bias), hundreds or thousands of runs at once.

Following Sutton and Barto, *Reinforcement Learning: An Introduction* (2nd edition), sections 6.4
to 6.7.
"""

from helpers.tabular.examples import (
    CLIFF_ENV_ID,
    CLIFF_MAX_STEPS,
    CLIFF_SHAPE,
    CliffWalkingResult,
    EpisodeLog,
    GreedyPath,
    MaximizationBiasResult,
    TabularEnv,
    TabularMDP,
    cliff_grid,
    cliff_walking,
    cliff_walking_mdp,
    greedy_path,
    make_cliff_env,
    maximization_bias,
    maximization_bias_mdp,
    run_episodes,
)
from helpers.tabular.methods import (
    DoubleQLearning,
    ExpectedSarsa,
    QLearning,
    Sarsa,
    TabularAgent,
    double_q_target,
    epsilon_greedy_action,
    epsilon_greedy_probabilities,
    expected_sarsa_target,
    q_learning_target,
    sarsa_target,
)

__all__ = [
    "CLIFF_ENV_ID",
    "CLIFF_MAX_STEPS",
    "CLIFF_SHAPE",
    "CliffWalkingResult",
    "DoubleQLearning",
    "EpisodeLog",
    "ExpectedSarsa",
    "GreedyPath",
    "MaximizationBiasResult",
    "QLearning",
    "Sarsa",
    "TabularAgent",
    "TabularEnv",
    "TabularMDP",
    "cliff_grid",
    "cliff_walking",
    "cliff_walking_mdp",
    "double_q_target",
    "epsilon_greedy_action",
    "epsilon_greedy_probabilities",
    "expected_sarsa_target",
    "greedy_path",
    "make_cliff_env",
    "maximization_bias",
    "maximization_bias_mdp",
    "q_learning_target",
    "run_episodes",
    "sarsa_target",
]
