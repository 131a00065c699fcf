"""Batched monitors: the numpy, torch and JAX banks agree step for step with
Monitor and with each other; the array export round-trips and steps as Monitor."""

import numpy as np
import pytest

import ltlmon
from ltlmon import Monitor, Rule, VectorCostModel, translate
from ltlmon.runtime.arrays import ldba_arrays, load_arrays, monitor_arrays, rule_arrays
from ltlmon.runtime.bank import MonitorBank

FORMULAS = ["G !collision", "(!blue U green) & F yellow", "G(a -> F[0..3] b)", "G(grant -> O req)",
            "F yellow", "G(a -> X !a)"]
RULES = [Rule("crash", "G !collision"), Rule("zones", "(!blue U green) & F yellow", weight=0.5),
         Rule("respond", "G(a -> F[0..3] b)", on_violation="stay"), Rule("reach", "F yellow", at_end="charge"),
         Rule("grant", "G(grant -> O req)", pending=0.01)]


def episodes(atoms, envs, steps, seed):
    """Random letters per step and the environments reset before each step."""
    rng = np.random.default_rng(seed)
    for t in range(steps):
        yield rng.integers(0, 1 << len(atoms), envs), rng.random(envs) < (0.1 if t else 0.0)


@pytest.mark.parametrize("backend", ["numpy", "torch"])
def test_bank_agrees_with_monitors_step_for_step(backend):
    if backend == "torch":
        pytest.importorskip("torch")
    envs = 6
    bank = MonitorBank(FORMULAS, envs, backend=backend)
    monitors = [[Monitor(f) for f in FORMULAS] for _ in range(envs)]
    position = {a: i for i, a in enumerate(bank.atoms)}
    for letters, reset in episodes(bank.atoms, envs, 120, 1):
        bank.reset(reset)
        verdicts = np.asarray(bank.step(letters).tolist())
        for e in range(envs):
            true = {a for a in bank.atoms if letters[e] >> position[a] & 1}
            for k, m in enumerate(monitors[e]):
                if reset[e]:
                    m.reset()
                assert ltlmon.VERDICT_CODES.index(m.step({a for a in true if a in m.atoms})) == verdicts[e, k]
                assert m.state == int(bank.states[e, k])


def test_torch_bank_takes_bool_labels_packed_on_the_device():
    torch = pytest.importorskip("torch")
    bank = MonitorBank(["G !a", "F b"], 3, backend="torch")
    labels = torch.tensor([[True, False], [False, True], [False, False]])
    assert bank.step(labels).tolist() == [[2, 0], [0, 1], [0, 0]]


@pytest.mark.parametrize("backend", ["torch", "jax"])
def test_cost_backends_agree_with_the_numpy_cost_model(backend):
    envs = 5
    reference = VectorCostModel(RULES, envs)
    if backend == "torch":
        torch = pytest.importorskip("torch")
        other = VectorCostModel(RULES, envs, backend="torch")
        run = lambda letters, reset: (other.reset(torch.as_tensor(reset)), other.step(torch.as_tensor(letters)))[1]  # noqa: E731
        finish = lambda: other.finish()  # noqa: E731
    else:
        jax = pytest.importorskip("jax")
        import jax.numpy as jnp
        from ltlmon.runtime import bank_jax
        tables, costs = bank_jax.cost_tables(RULES)
        state = {"carry": bank_jax.cost_init(tables, envs)}
        jstep = jax.jit(bank_jax.cost_step)

        def run(letters, reset):
            carry = bank_jax.cost_reset(tables, state["carry"], jnp.asarray(reset))
            state["carry"], out = jstep(tables, costs, carry, jnp.asarray(letters, dtype=jnp.int32))
            return (*out, bank_jax.states(tables, state["carry"].rows))

        finish = lambda: bank_jax.cost_finish(tables, costs, state["carry"])  # noqa: E731
    for letters, reset in episodes(reference.atoms, envs, 150, 2):
        reference.reset(reset)
        expected = reference.step(letters)
        got = run(letters, reset)
        for x, y in zip(expected, got):
            np.testing.assert_allclose(np.asarray(x, dtype=float), np.asarray(y, dtype=float), rtol=1e-6)
    for x, y in zip(reference.finish(), finish()):
        np.testing.assert_allclose(np.asarray(x, dtype=float), np.asarray(y, dtype=float), rtol=1e-6)


@pytest.mark.parametrize("formula", FORMULAS + ["G(p0 -> X[2] p1) & (p2 U p3)"])
@pytest.mark.parametrize("dense", [True, False])
def test_exported_arrays_step_as_the_monitor(formula, dense, tmp_path):
    arrays = monitor_arrays(formula, dense=dense)
    m = Monitor(formula)
    rng = np.random.default_rng(0)
    q = 0
    for letter in rng.integers(0, 1 << len(arrays.atoms), 200):
        q = arrays.step(q, int(letter))
        m.advance(int(letter))
        assert q == m.state
        assert arrays.verdict[q] == ltlmon.VERDICT_CODES.index(m.verdict)
        assert (arrays.finite[q] == 1) == (m.finish() is ltlmon.Verdict.SATISFIED)
    arrays.save(tmp_path / "m.npz")
    header, (back,) = load_arrays(tmp_path / "m.npz")
    assert header["layout"] == "ltlmon-arrays" and header["atoms"] == list(arrays.atoms)
    for name, value in arrays.fields().items():
        np.testing.assert_array_equal(back[name], value)


def test_distances_to_violation_and_satisfaction():
    arrays = monitor_arrays("G(a -> F[0..3] b) & F c")
    m = ltlmon.monitor_automaton("G(a -> F[0..3] b) & F c", finite=True)
    # brute force: breadth-first over letters from each state
    for q in range(arrays.num_states):
        for goal, dist in ((2, arrays.to_violation), (1, arrays.to_satisfaction)):
            frontier, seen, d = {q}, {q}, 0
            found = -1
            while frontier:
                if any(arrays.verdict[s] == goal for s in frontier):
                    found = d
                    break
                frontier = {int(arrays.next[s, x]) for s in frontier for x in range(arrays.next.shape[1])} - seen
                seen |= frontier
                d += 1
            assert dist[q] == found
    assert arrays.sink[[q for q, v in enumerate(m.verdicts) if v is ltlmon.Verdict.VIOLATED]].all()


def test_rule_arrays_carry_the_charging_policy(tmp_path):
    arrays = rule_arrays(RULES)
    assert arrays.names == [r.name for r in RULES] and list(arrays.weight) == [1.0, 0.5, 1.0, 1.0, 1.0]
    assert list(arrays.reset_on_violation) == [True, True, False, True, True]
    assert list(arrays.charge_at_end) == [False, False, False, True, False]
    arrays.save(tmp_path / "rules.npz")
    header, per_rule = load_arrays(tmp_path / "rules.npz")
    assert [r["name"] for r in header["rules"]] == arrays.names and len(per_rule) == len(RULES)
    assert header["rules"][1]["positions"] == [arrays.atoms.index(a) for a in arrays.monitors[1].atoms]


@pytest.mark.parametrize("formula", ["F G a | G F b", "G F a -> G F b", "F G a & G F b", "F(a & X G !b)"])
@pytest.mark.parametrize("jumps", ["letter", "epsilon"])
def test_ldba_arrays_accept_what_the_formula_means(formula, jumps):
    from hypothesis import given, settings
    from strategies import lassos
    from ltlmon.automata.automaton import Automaton, Edge
    arrays = ldba_arrays(translate(formula, "ldba", jumps=jumps))
    alphabet = ltlmon.Alphabet(arrays.atoms)
    n, width = arrays.next.shape
    # every letter-table state has at most one successor per letter: nondeterminism is in the ε column
    edges = []
    for q in range(n):
        row = []
        for t in set(int(x) for x in arrays.next[q] if x >= 0):
            for marked in (False, True):
                letters = [x for x in range(width) if arrays.next[q, x] == t and arrays.accepting[q, x] == marked]
                if letters:
                    guard = alphabet.empty
                    for x in letters:
                        guard |= alphabet.letter_guard(x)
                    row.append(Edge(t, guard, int(marked)))
        edges.append(row)
    back = Automaton(alphabet, edges, num_sets=1, epsilon=[[int(t) for t in js if t >= 0] for js in arrays.epsilon])

    @settings(max_examples=40, deadline=None)
    @given(lassos(arrays.atoms))
    def check(word):
        prefix, loop = word
        assert back.accepts(prefix, loop) == ltlmon.holds(formula, prefix, loop)

    check()
