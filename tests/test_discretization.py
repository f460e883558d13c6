"""Known answers for the bins, the source's discretize_state, and the vectorized Discretizer."""

import numpy as np
import pytest

from helpers import SOURCE_HIGH, SOURCE_LOW, Discretizer, create_bins, discretize_state


def test_create_bins_is_the_source_linspace():
    bins = create_bins(10)
    assert len(bins) == 4
    for edges, lo, hi in zip(bins, SOURCE_LOW, SOURCE_HIGH, strict=True):
        np.testing.assert_array_equal(edges, np.linspace(lo, hi, 10))
    assert SOURCE_HIGH[2] == 0.418


def test_discretize_state_known_answers():
    bins = create_bins(10)
    # 0 lies between edges 4 (-0.53) and 5 (+0.53) of every variable: digitize gives 5, minus 1.
    assert discretize_state(np.zeros(4), bins) == (4, 4, 4, 4)
    # Far below the lowest edge: clipped to 0. Far above the highest: clipped to 9.
    assert discretize_state([-100, -100, -100, -100], bins) == (0, 0, 0, 0)
    assert discretize_state([100, 100, 100, 100], bins) == (9, 9, 9, 9)
    assert all(isinstance(i, int) for i in discretize_state(np.zeros(4), bins))


@pytest.mark.parametrize("k", range(10))
def test_discretize_state_at_and_around_each_edge(k):
    bins = create_bins(10)
    edge = bins[0][k]
    below = np.nextafter(edge, -np.inf)
    state_at = [edge, 0.0, 0.0, 0.0]
    state_below = [below, 0.0, 0.0, 0.0]
    # At edge k, digitize counts k + 1 edges <= x; the index is k (bins are closed on the left).
    assert discretize_state(state_at, bins)[0] == k
    # Just below edge k the value still belongs to the interval before it (clipped at 0).
    assert discretize_state(state_below, bins)[0] == max(k - 1, 0)


def _edge_probes(bins):
    """Every edge, its neighbours in floating point, and values far outside."""
    values = []
    for edges in bins:
        col = np.concatenate([edges, np.nextafter(edges, -np.inf), np.nextafter(edges, np.inf), [-1e6, 1e6, 0.0]])
        values.append(col)
    n = max(len(v) for v in values)
    return np.stack([np.resize(v, n) for v in values], axis=1)


@pytest.mark.parametrize("num_bins", [2, 3, 10, 17])
def test_discretizer_reproduces_the_source_exactly(num_bins, rng):
    bins = create_bins(num_bins)
    d = Discretizer.from_source_bins(bins)
    assert d.shape == (num_bins,) * 4
    random_states = rng.uniform(-6, 6, size=(2000, 4)).astype(np.float32)
    probes = np.concatenate([_edge_probes(bins), random_states.astype(np.float64)])
    expected = np.array([discretize_state(s, bins) for s in probes])
    np.testing.assert_array_equal(d.indices(probes), expected)
    for s, e in zip(probes[:200], expected[:200], strict=True):
        assert d.indices(s) == tuple(e)
    # float32 observations, as CartPole returns them, give the same answer as float64.
    np.testing.assert_array_equal(d.indices(random_states), expected[len(probes) - 2000 :])


def test_uniform_bins_known_answers():
    d = Discretizer.uniform(low=[-1.0], high=[1.0], bins=[4])
    np.testing.assert_allclose(d.cuts[0], [-0.5, 0.0, 0.5])
    values = {-2.0: 0, -0.5: 1, -0.49: 1, 0.0: 2, 0.49: 2, 0.5: 3, 0.7: 3, 5.0: 3}
    for x, i in values.items():
        assert d.indices([x]) == (i,), x
    np.testing.assert_array_equal(d.indices(np.array(list(values)).reshape(-1, 1))[:, 0], list(values.values()))


def test_one_bin_ignores_a_variable():
    d = Discretizer.uniform(low=[-1, -1], high=[1, 1], bins=[1, 3])
    assert d.shape == (1, 3)
    assert d.indices([123.0, 0.0]) == (0, 1)


def test_flat_index_is_row_major(rng):
    d = Discretizer.uniform(low=[-2.4, -3, -0.21, -2], high=[2.4, 3, 0.21, 2], bins=[3, 4, 6, 5])
    obs = rng.uniform(-3, 3, size=(500, 4))
    idx = d.indices(obs)
    expected = np.ravel_multi_index(idx.T, d.shape)
    np.testing.assert_array_equal(d.flat_index(obs), expected)
    assert [d.flat_index(o) for o in obs[:50]] == expected[:50].tolist()
    assert d.n_states == 3 * 4 * 6 * 5
    assert set(np.unique(d.flat_index(obs))) <= set(range(d.n_states))


def test_docstring_example():
    d = Discretizer.uniform(low=[-1, -1], high=[1, 1], bins=[2, 4])
    assert d.indices([0.1, -0.6]) == (1, 0)
    assert d.flat_index([0.1, -0.6]) == 4


@pytest.mark.parametrize(
    ("kwargs", "error", "words"),
    [
        ({"low": [0], "high": [1], "bins": [0]}, ValueError, "bins[0] must be at least 1, got 0"),
        ({"low": [0], "high": [1], "bins": [-3]}, ValueError, "got -3"),
        ({"low": [0], "high": [1], "bins": [2.5]}, TypeError, "whole number"),
        ({"low": [1], "high": [1], "bins": [2]}, ValueError, "low[0] must be below high[0]"),
        ({"low": [2], "high": [1], "bins": [2]}, ValueError, "low=2 >= high=1"),
        ({"low": [0, 0], "high": [1], "bins": [2]}, ValueError, "one entry per state variable"),
        ({"low": [np.nan], "high": [1], "bins": [2]}, ValueError, "finite"),
    ],
)
def test_uniform_rejects_bad_settings(kwargs, error, words):
    with pytest.raises(error) as info:
        Discretizer.uniform(**kwargs)
    assert words in str(info.value)


def test_create_bins_rejects_too_few():
    with pytest.raises(ValueError, match="num_bins must be at least 2, got 1"):
        create_bins(1)
    with pytest.raises(TypeError, match="whole number"):
        create_bins("10")


@pytest.mark.parametrize("bad", [[0.0, np.nan, 0.0, 0.0], [0.0, 0.0, np.inf, 0.0]])
def test_nan_or_infinite_observation_is_refused(bad):
    d = Discretizer.from_source_bins(create_bins())
    with pytest.raises(ValueError, match="NaN or infinity"):
        d.indices(np.array(bad))
    with pytest.raises(ValueError, match="NaN or infinity"):
        d.flat_index(bad)
    with pytest.raises(ValueError, match="NaN or infinity"):
        discretize_state(bad, create_bins())
    with pytest.raises(ValueError, match="NaN"):
        d.indices(np.array([bad, bad]))


@pytest.mark.parametrize("bad", [[0.0, 0.0, 0.0], [0.0] * 5])
def test_wrong_length_observation_is_refused(bad):
    d = Discretizer.from_source_bins(create_bins())
    with pytest.raises(ValueError, match=f"must hold 4 numbers.*got {len(bad)}"):
        d.flat_index(bad)
    with pytest.raises(ValueError, match="must hold 4 numbers"):
        discretize_state(bad, create_bins())
    with pytest.raises(ValueError, match=r"shape \(batch, 4\)"):
        d.indices(np.zeros((3, len(bad))))


def test_non_numeric_observation_is_refused():
    d = Discretizer.from_source_bins(create_bins())
    with pytest.raises(TypeError, match="numbers"):
        d.indices(["a", "b", "c", "d"])
    with pytest.raises(TypeError, match="sequence"):
        d.indices(3.0)


def test_cuts_must_increase():
    with pytest.raises(ValueError, match="strictly increasing"):
        Discretizer([[0.0, 0.0]])
    with pytest.raises(TypeError, match="one sequence of cut points"):
        Discretizer(np.zeros(3))


def test_the_reset_pair_gets_a_hint():
    d = Discretizer.from_source_bins(create_bins())
    pair = (np.zeros(4, np.float32), {})
    for call in (d.indices, d.flat_index, lambda o: discretize_state(o, create_bins())):
        with pytest.raises(TypeError, match=r"obs, info = env.reset"):
            call(pair)


def test_the_float32_fast_path_matches_the_source(rng):
    bins = create_bins(10)
    d = Discretizer.from_source_bins(bins)
    probes = np.concatenate([_edge_probes(bins), rng.uniform(-6, 6, size=(500, 4))]).astype(np.float32)
    for obs in probes:
        assert d.flat_index(obs) == np.ravel_multi_index(discretize_state(obs, bins), d.shape)


def test_a_list_of_observations_is_a_batch():
    d = Discretizer.uniform(low=[-1, -1], high=[1, 1], bins=[2, 3])
    batch = [[0.5, 0.9], [-0.5, -0.9]]
    np.testing.assert_array_equal(d.flat_index(batch), [5, 0])
    np.testing.assert_array_equal(d.indices(batch), [[1, 2], [0, 0]])


def test_bad_source_bins():
    with pytest.raises(ValueError, match="strictly increasing"):
        Discretizer.from_source_bins([[1.0, 0.0, 2.0]])
    with pytest.raises(TypeError, match="list of edge arrays"):
        discretize_state([0.0] * 4, 5)
    with pytest.raises(TypeError, match="sequences of numbers"):
        Discretizer.uniform(low=["a"], high=[1], bins=[2])
