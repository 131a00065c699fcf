"""From monitor verdicts to per-rule costs (design notes, section 6).

A :class:`Rule` is a formula with a weight.  Each environment step, every
rule's monitor reads that step's propositions; rule ``k`` costs ``weight_k``
on the step where its verdict becomes ``violated``.  Then, by default, the
monitor restarts from its initial state so that later violations cost again
(``on_violation="reset"``); with ``"stay"`` it stays violated and costs
nothing more.  A rule may also cost ``pending`` on every step on which its
verdict is still undecided (useful for goals such as ``F goal``).

:class:`CostModel` does this for one environment, :class:`VectorCostModel`
for many at once (numpy).  Reported states are the monitor states after the
step (after the restart, if one happened): what a policy should observe.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

from .formula import Formula
from .monitor import MonitorAutomaton, Verdict, monitor_automaton
from .runtime import Letter, LetterEncoder, Monitor, MonitorBank

ON_VIOLATION = ("reset", "stay")


@dataclass(frozen=True)
class Rule:
    """A named LTL rule with its cost parameters.

    ``weight``: cost of one violation (w_k); ``limit``: the cost limit d_k a
    constrained learner should respect (not used to compute costs);
    ``on_violation``: ``"reset"`` or ``"stay"``; ``pending``: cost per step
    while the verdict is undecided; ``description``: free text.
    """

    name: str
    formula: str | Formula
    weight: float = 1.0
    limit: float = 0.0
    on_violation: str = "reset"
    pending: float = 0.0
    description: str = ""

    def __post_init__(self) -> None:
        if self.on_violation not in ON_VIOLATION:
            raise ValueError(f"rule {self.name!r}: on_violation must be one of {ON_VIOLATION}, "
                             f"not {self.on_violation!r}")
        for what in ("weight", "limit", "pending"):
            value = getattr(self, what)
            if not isinstance(value, (int, float)) or isinstance(value, bool) or value != value or value < 0:
                raise ValueError(f"rule {self.name!r}: {what} must be a non-negative number, not {value!r}")

    def monitor(self) -> MonitorAutomaton:
        """The rule's minimal LTL3 monitor."""
        return monitor_automaton(self.formula)


@dataclass(frozen=True)
class CostStep:
    """What one step of a :class:`CostModel` produced."""

    total: float
    costs: dict[str, float]
    verdicts: dict[str, Verdict]
    states: dict[str, int]
    violations: tuple[str, ...] = field(default=())


class CostModel:
    """Per-rule costs for one environment (pure Python).

    Letters are mappings atom → bool, sets of true atoms, or bitmasks over
    :attr:`atoms` (the union of the rules' atoms, in order of appearance).
    Atoms that no rule uses are ignored; atoms that some rule uses must be
    present in a mapping unless ``missing_as_false``.
    """

    def __init__(self, rules: Sequence[Rule], missing_as_false: bool = False):
        if not rules:
            raise ValueError("a CostModel needs at least one rule")
        names = [r.name for r in rules]
        duplicates = sorted({n for n in names if names.count(n) > 1})
        if duplicates:
            raise ValueError(f"duplicate rule names: {duplicates}")
        self.rules = tuple(rules)
        self.monitors = [Monitor(r.monitor()) for r in rules]
        atoms: dict[str, None] = {}
        for m in self.monitors:
            atoms.update(dict.fromkeys(m.atoms))
        self.atoms = tuple(atoms)
        self.encoder = LetterEncoder(self.atoms, allow_unknown=True, missing_as_false=missing_as_false)
        # bit positions of each monitor's atoms inside a letter over self.atoms
        position = {a: i for i, a in enumerate(self.atoms)}
        self._fast = [(r, m, _projection([position[a] for a in m.atoms], len(self.atoms)))
                      for r, m in zip(self.rules, self.monitors)]
        self._violated = [False] * len(self.rules)

    @property
    def num_states(self) -> dict[str, int]:
        """Number of monitor states per rule (for one-hot observations)."""
        return {r.name: m.num_states for r, m in zip(self.rules, self.monitors)}

    def reset(self) -> None:
        """Restart every monitor (call at the start of each episode)."""
        for m in self.monitors:
            m.reset()
        self._violated = [False] * len(self.rules)

    def snapshot(self) -> tuple[tuple[int, ...], tuple[bool, ...]]:
        """The monitors' states and which rules stay violated (for :meth:`restore`)."""
        return tuple(m._state for m in self.monitors), tuple(self._violated)

    def restore(self, snapshot: tuple[tuple[int, ...], tuple[bool, ...]]) -> None:
        """Return to a :meth:`snapshot` of this model or of one built from the same rules."""
        states, violated = snapshot
        for m, state in zip(self.monitors, states, strict=True):
            m._state = state
        self._violated = list(violated)

    def step(self, letter: Letter) -> CostStep:
        """Step every rule's monitor on ``letter``."""
        total, costs, verdicts, states, violations = self.step_raw(letter)
        return CostStep(total, costs, {n: Verdict(v) for n, v in verdicts.items()}, states, tuple(violations))

    def step_raw(self, letter: Letter) -> tuple[float, dict[str, float], dict[str, str], dict[str, int], list[str]]:
        """:meth:`step` without the result object (the hot path of the RL wrapper):
        ``(total, costs, verdict strings, states, violated rule names)``."""
        code = self.encoder.encode(letter)
        costs, verdicts, states, violations = {}, {}, {}, []
        total = 0.0
        for k, (rule, mon, project) in enumerate(self._fast):
            # one projection lookup and one table lookup per rule
            state = mon._table[mon._state * mon._width + project(code)]
            verdict = mon._verdicts[state]
            cost = 0.0
            if verdict is _VIOLATED:
                if not self._violated[k]:
                    cost = rule.weight
                    violations.append(rule.name)
                if rule.on_violation == "reset":
                    state = 0
                else:
                    self._violated[k] = True
            elif verdict is _UNDECIDED:
                cost = rule.pending
            mon._state = state
            name = rule.name
            costs[name] = cost
            verdicts[name] = verdict.value
            states[name] = state
            total += cost
        return total, costs, verdicts, states, violations


_VIOLATED, _UNDECIDED = Verdict.VIOLATED, Verdict.UNDECIDED


def _projection(positions: list[int], width: int):
    """A function from a letter over all atoms to the letter over one monitor's atoms."""
    if width <= 12:  # a lookup table of at most 4096 entries
        table = []
        for code in range(1 << width):
            local = 0
            for i, g in enumerate(positions):
                if code >> g & 1:
                    local |= 1 << i
            table.append(local)
        return table.__getitem__

    def project(code: int) -> int:
        local = 0
        for i, g in enumerate(positions):
            if code >> g & 1:
                local |= 1 << i
        return local

    return project


class VectorCostModel:
    """Per-rule costs for ``num_envs`` environments, with numpy arrays.

    :meth:`step` takes one bitmask over :attr:`atoms` per environment and
    returns ``(costs, violated, verdicts, states)``, each of shape
    ``(num_envs, num_rules)``: float costs, boolean violation events, verdict
    codes (:data:`ltlmon.runtime.VERDICT_CODES`) and monitor states.
    """

    def __init__(self, rules: Sequence[Rule], num_envs: int):
        import numpy as np

        self.rules = tuple(rules)
        machines = [r.monitor() for r in rules]
        self.bank = MonitorBank(machines, num_envs=num_envs)
        self.atoms = self.bank.atoms
        self.num_envs = num_envs
        self._weight = np.asarray([r.weight for r in rules], dtype=np.float64)
        self._pending = np.asarray([r.pending for r in rules], dtype=np.float64)
        self._reset_on_violation = np.asarray([r.on_violation == "reset" for r in rules])
        self._was_violated = np.zeros((num_envs, len(rules)), dtype=bool)

    def encode(self, letters: Sequence[Letter]):
        """Bitmasks over :attr:`atoms`, one per environment."""
        return self.bank.encode(letters)

    def reset(self, mask=None) -> None:
        """Restart the monitors of all environments, or of those where ``mask`` is true."""
        self.bank.reset(mask)
        if mask is None:
            self._was_violated[:] = False
        else:
            self._was_violated[mask] = False

    def step(self, letters):
        """One step of every environment; see the class docstring for the result."""
        verdicts = self.bank.step(letters)
        violated_now = verdicts == 2
        # An event is a step on which the verdict becomes violated; with
        # "reset" every violated step is such a step (the monitor restarted).
        events = violated_now & ~self._was_violated
        costs = events * self._weight + (verdicts == 0) * self._pending
        restart = events & self._reset_on_violation
        if restart.any():
            self.bank.restart(restart)
        self._was_violated = violated_now & ~self._reset_on_violation
        return costs, events, verdicts, self.bank.states
