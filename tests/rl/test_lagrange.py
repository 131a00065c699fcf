"""Exact numbers for cost GAE, the mixed advantage and the multiplier updates."""

import numpy as np
import pytest

pytest.importorskip("gymnasium")  # importing ltlmon_rl needs it

from ltlmon_rl.algos.lagrange import (  # noqa: E402
    GradientLagrange, PIDLagrange, gae, make_lagrange, mixed_advantage)


def test_gae_by_hand_with_an_episode_boundary():
    # one env, three steps, one rule; the episode ends after step 1 (a new one starts at t=2)
    costs = np.array([[[1.0]], [[0.0]], [[2.0]]])
    values = np.array([[[0.5]], [[0.25]], [[1.0]]])
    starts = np.array([[1.0], [0.0], [1.0]])
    last_values = np.array([[4.0]])
    dones = np.array([0.0])
    gamma, lam = 0.5, 0.5
    adv, ret = gae(costs, values, starts, last_values, dones, gamma, lam)
    # t=2: delta = 2 + 0.5*4 - 1 = 3, adv = 3
    # t=1: next step starts an episode: delta = 0 - 0.25 = -0.25, adv = -0.25
    # t=0: delta = 1 + 0.5*0.25 - 0.5 = 0.625, adv = 0.625 + 0.25*(-0.25) = 0.5625
    assert adv[:, 0, 0].tolist() == [0.5625, -0.25, 3.0]
    assert ret[:, 0, 0].tolist() == [1.0625, 0.0, 4.0]


def test_gae_terminal_done_stops_bootstrapping():
    adv, _ = gae(np.array([[1.0]]), np.array([[0.0]]), np.array([[1.0]]), np.array([10.0]), np.array([1.0]),
                 0.9, 0.9)
    assert adv.tolist() == [[1.0]]


def test_mixed_advantage_without_standardisation():
    reward = np.array([1.0, 2.0])
    cost = np.array([[1.0, 0.0], [0.0, 3.0]])
    lam = np.array([0.5, 1.0])
    mixed = mixed_advantage(reward, cost, lam, standardize=False)
    # (1 - 0.5*1 - 0) / 2.5 = 0.2 ; (2 - 0 - 3) / 2.5 = -0.4
    assert mixed.tolist() == pytest.approx([0.2, -0.4])


def test_mixed_advantage_standardises_the_reward_and_centres_each_cost():
    reward = np.array([0.0, 10.0])          # -> [-1, 1]
    cost = np.array([[5.0], [7.0]])         # -> [-1, 1]: centred, not scaled
    mixed = mixed_advantage(reward, cost, np.array([1.0]))
    assert mixed.tolist() == pytest.approx([0.0, 0.0])
    assert mixed_advantage(reward, cost, np.array([0.0])).tolist() == pytest.approx([-1.0, 1.0])
    # a rarely violated rule: tiny cost advantages stay tiny instead of being blown up to unit variance
    quiet = np.array([[1e-3], [-1e-3]])
    assert mixed_advantage(reward, quiet, np.array([1.0])).tolist() == pytest.approx([-0.5005, 0.5005])


def test_dual_ascent_rises_falls_clips_and_caps():
    m = GradientLagrange([1.0, 0.5], lr=0.5, lambda_max=2.0)
    assert m.update([3.0, 0.5]).tolist() == [1.0, 0.0]     # rises where J > d
    assert m.update([0.0, 0.0]).tolist() == [0.5, 0.0]     # falls, clipped at 0
    assert m.update([0.0, 0.0]).tolist() == [0.0, 0.0]
    for _ in range(10):
        m.update([10.0, 10.0])
    assert m.values.tolist() == [2.0, 2.0]                 # the cap
    with pytest.raises(ValueError, match="expected 2 costs"):
        m.update([1.0])


def test_pid_variant():
    m = PIDLagrange([1.0], kp=1.0, ki=0.5, kd=2.0, lambda_max=100.0)
    # e=2, I=2, no derivative yet: 1*2 + 0.5*2 = 3
    assert m.update([3.0]).tolist() == [3.0]
    # e=4, I=6, rise = 2: 4 + 3 + 4 = 11
    assert m.update([5.0]).tolist() == [11.0]
    # e=-1, I=5, falling cost gives no derivative push: -1 + 2.5 = 1.5
    assert m.update([0.0]).tolist() == [1.5]
    # far below the limit: the integral is clipped at 0, lambda at 0
    for _ in range(10):
        m.update([0.0])
    assert m.integral.tolist() == [0.0] and m.values.tolist() == [0.0]


def test_bad_configuration():
    with pytest.raises(ValueError, match="unknown multiplier update 'newton'"):
        make_lagrange([1.0], ["a"], method="newton")
    with pytest.raises(ValueError, match="lambda_max must be positive"):
        GradientLagrange([1.0], lambda_max=0)
    with pytest.raises(ValueError, match="lambda_lr must be non-negative"):
        GradientLagrange([1.0], lr=-1.0)
    with pytest.raises(ValueError, match=r"lambda_lr given for unknown rules \['c'\]"):
        make_lagrange([1.0, 1.0], ["a", "b"], lr={"c": 1.0})
    with pytest.raises(ValueError, match="needs one value per rule"):
        make_lagrange([1.0, 1.0], ["a", "b"], lr=[1.0])


def test_learning_rate_per_rule():
    m = make_lagrange([0.0, 0.0, 0.0], ["a", "b", "c"], lr={"a": 1.0, "c": 0.0})
    assert m.lr.tolist() == [1.0, 0.5, 0.0]  # b keeps the default 0.5
    assert m.update([0.5, 0.5, 0.5]).tolist() == [0.5, 0.25, 0.0]
    assert make_lagrange([0.0, 0.0], ["a", "b"], lr=[0.1, 0.2]).lr.tolist() == [0.1, 0.2]


@pytest.mark.parametrize("method", ["gradient", "pid"])
def test_state_dict_continues_exactly(method):
    costs = [[0.3, 0.0], [0.6, 0.1], [0.2, 0.4]]
    a = make_lagrange([0.1, 0.2], ["x", "y"], method=method)
    for c in costs:
        a.update(c)
    b = make_lagrange([0.1, 0.2], ["x", "y"], method=method)
    b.load_state_dict(a.state_dict())
    assert a.update([0.9, 0.9]).tolist() == b.update([0.9, 0.9]).tolist()
