"""From monitor verdicts to per-rule costs (docs/costs.md).

A :class:`Rule` is a formula with a weight.  Each environment step, every
rule's monitor reads that step's propositions; rule ``k`` costs ``weight_k``
on the step where its verdict becomes ``violated``.  Then, by default, the
monitor restarts from its initial state so that later violations cost again
(``on_violation="reset"``); with ``"stay"`` it stays violated and costs
nothing more.  A rule may also cost ``pending`` on every step on which its
verdict is still undecided (useful for goals such as ``F goal``).

End of episode (``at_end="charge"``): when the episode ends (termination or
truncation) the caller calls ``finish()`` before ``reset()``; a rule costs
its weight once more if the finite trace of the episode violates it under
LTLf (:mod:`ltlmon.algorithms.ltlf`) and no violation of it was charged in the episode.
So ``F goal`` costs when the goal was never reached, ``G !hit`` never costs at
the end (a hit was already charged).  With ``on_violation="reset"`` a charged
violation restarted the monitor; the trace since that restart is not judged
at the end: one charge per episode is enough for the end test.  Rules with
``at_end="ignore"`` (the default) keep the plain LTL3 machine, so their
state counts (one-hot observation sizes) are as before; ``"charge"`` rules
step the combined LTL3 × LTLf machine, which can have more states.

:class:`CostModel` does this for one environment, :class:`VectorCostModel`
for many at once (numpy).  Reported states are the monitor states after the
step (after the restart, if one happened): what a policy should observe.
"""

from __future__ import annotations

import functools
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

from ..algorithms.monitor import MonitorAutomaton, Verdict, monitor_automaton
from ..errors import EmptyTraceError, TranslationError
from ..logic.formula import Formula
from ..logic.parser import as_formula
from .letters import Letter, LetterEncoder, project_letters
from .bank import MonitorBank
from .monitor import Monitor

ON_VIOLATION = ("reset", "stay")
AT_END = ("ignore", "charge")


@dataclass(frozen=True)
class Rule:
    """A named LTL rule with its cost parameters.

    ``weight``: cost of one violation (w_k); ``limit``: the cost limit d_k a
    constrained learner should respect (not used to compute costs);
    ``on_violation``: ``"reset"`` or ``"stay"``; ``pending``: cost per step
    while the verdict is undecided; ``description``: free text;
    ``at_end``: ``"ignore"`` or ``"charge"`` (the weight, once, at episode
    end if the episode's finite trace violates the rule under LTLf and no
    violation of it was charged in the episode; see the module docstring).
    ``source`` and ``line``: where the rule was defined (set by the spec
    loader), so that an error translating its formula names the file, line
    and rule; they take no part in comparisons.
    """

    name: str
    formula: str | Formula
    weight: float = 1.0
    limit: float = 0.0
    on_violation: str = "reset"
    pending: float = 0.0
    description: str = ""
    at_end: str = "ignore"
    source: str | None = field(default=None, compare=False, repr=False)
    line: int | None = field(default=None, compare=False, repr=False)

    def __post_init__(self) -> None:
        if self.on_violation not in ON_VIOLATION:
            raise ValueError(f"rule {self.name!r}: on_violation must be one of {ON_VIOLATION}, "
                             f"not {self.on_violation!r}")
        if self.at_end not in AT_END:
            raise ValueError(f"rule {self.name!r}: at_end must be one of {AT_END}, not {self.at_end!r}")
        for what in ("weight", "limit", "pending"):
            value = getattr(self, what)
            if not isinstance(value, (int, float)) or isinstance(value, bool) or value != value or value < 0:
                raise ValueError(f"rule {self.name!r}: {what} must be a non-negative number, not {value!r}")

    @property
    def origin(self) -> str | None:
        """``file:line: rule 'name'``, where the rule was defined (None when not from a file)."""
        if self.source is None:
            return None
        where = f"{self.source}:{self.line}" if self.line else self.source
        return f"{where}: rule {self.name!r}"

    def monitor(self) -> MonitorAutomaton:
        """The rule's minimal LTL3 monitor; with ``at_end="charge"`` the minimal
        machine of the LTL3 and LTLf verdicts together.  A formula that cannot be
        translated raises its :class:`TranslationError`, prefixed with the rule's
        file and line when it has them."""
        try:
            return monitor_automaton(self.formula, finite=self.at_end == "charge")
        except TranslationError as err:
            if self.origin is None:
                raise
            raise type(err)(f"{self.origin}: cannot translate the formula: {err}") from None


def compile_rules(rules: Iterable[Rule]) -> list[MonitorAutomaton]:
    """Each rule's :meth:`Rule.monitor`, translating each distinct formula (with its
    ``at_end`` kind) once: a spec of thousands of rules over a few formulas loads in
    the time of those few.  Rules with the same formula share one (read-only) machine."""
    machines: dict[tuple[Formula, bool], MonitorAutomaton] = {}
    result = []
    for rule in rules:
        key = (as_formula(rule.formula), rule.at_end == "charge")
        if key not in machines:
            machines[key] = rule.monitor()
        result.append(machines[key])
    return result


@dataclass(frozen=True)
class CostStep:
    """What one step of a :class:`CostModel` produced (or its :meth:`~CostModel.finish`:
    then ``verdicts`` are LTLf verdicts)."""

    total: float
    costs: dict[str, float]
    verdicts: dict[str, Verdict]
    states: dict[str, int]
    violations: tuple[str, ...] = field(default=())


class CostModel:
    """Per-rule costs for one environment (pure Python).

    Letters are mappings atom → bool, sets of true atoms, or bitmasks over
    :attr:`atoms` (the union of the rules' atoms, in order of appearance).
    A letter may name the rules' atoms and ``propositions`` (a spec's declared
    propositions, a labeler's outputs: known, read by no rule, ignored); any
    other name is a :class:`~ltlmon.errors.LetterError` with a close-match
    hint, so that a typo never reads as false.  Atoms that some rule uses must
    be present in a mapping unless ``missing_as_false``.
    """

    def __init__(self, rules: Sequence[Rule], missing_as_false: bool = False,
                 propositions: Iterable[str] = ()):
        if not rules:
            raise ValueError("a CostModel needs at least one rule")
        names = [r.name for r in rules]
        duplicates = sorted({n for n in names if names.count(n) > 1})
        if duplicates:
            raise ValueError(f"duplicate rule names: {duplicates}")
        self.rules = tuple(rules)
        self.monitors = [Monitor(machine) for machine in compile_rules(rules)]
        atoms: dict[str, None] = {}
        for m in self.monitors:
            atoms.update(dict.fromkeys(m.atoms))
        self.atoms = tuple(atoms)
        self.encoder = LetterEncoder(self.atoms, missing_as_false=missing_as_false, ignored=propositions)
        # bit positions of each monitor's atoms inside a letter over self.atoms
        position = {a: i for i, a in enumerate(self.atoms)}
        projections: dict[tuple[int, ...], object] = {}  # one per distinct set of positions
        for m in self.monitors:
            key = tuple(position[a] for a in m.atoms)
            if key not in projections:
                projections[key] = _projection(list(key), len(self.atoms))
        # per rule: its monitor's unchecked step, restart and verdict table, and the projection
        self._fast = [(r, m.advance, m.reset, m.machine.verdicts,
                       projections[tuple(position[a] for a in m.atoms)])
                      for r, m in zip(self.rules, self.monitors)]
        # the same for step_events: whether a state is violated, and the policy
        self._events = [(advance, restart, [v is _VIOLATED for v in verdicts], project,
                         r.on_violation == "reset")
                        for r, advance, restart, verdicts, project in self._fast]
        self._violated = [False] * len(self.rules)
        self._charged = [False] * len(self.rules)  # a violation was charged since reset()

    @property
    def num_states(self) -> dict[str, int]:
        """Number of monitor states per rule (for one-hot observations)."""
        return {r.name: m.num_states for r, m in zip(self.rules, self.monitors)}

    def reset(self) -> None:
        """Restart every monitor (call at the start of each episode)."""
        for m in self.monitors:
            m.reset()
        self._violated = [False] * len(self.rules)
        self._charged = [False] * len(self.rules)

    def restart_monitors(self) -> None:
        """Put every monitor back to its initial state but keep the episode's bookkeeping
        (which "stay" rules were charged): the memoryless costs of a baseline that judges
        each step's labels alone, at most once per episode for a "stay" rule."""
        for m in self.monitors:
            m.reset()

    def snapshot(self) -> tuple:
        """The monitors' states and the per-episode flags (an opaque value for :meth:`restore`)."""
        return tuple(m.snapshot() for m in self.monitors), tuple(self._violated), tuple(self._charged)

    def restore(self, snapshot: tuple) -> None:
        """Return to a :meth:`snapshot` of this model or of one built from the same rules."""
        monitors, violated, charged = snapshot
        for m, state in zip(self.monitors, monitors, strict=True):
            m.restore(state)
        self._violated = list(violated)
        self._charged = list(charged)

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
        for k, (rule, advance, restart, verdict_of, project) in enumerate(self._fast):
            # one projection lookup and one table lookup per rule
            state = advance(project(code))
            verdict = verdict_of[state]
            cost = 0.0
            if verdict is _VIOLATED:
                if not self._violated[k]:
                    cost = rule.weight
                    violations.append(rule.name)
                    self._charged[k] = True
                if rule.on_violation == "reset":
                    restart()  # the restarted monitor has read nothing yet
                    state = 0
                else:
                    self._violated[k] = True
            elif verdict is _UNDECIDED:
                cost = rule.pending
            name = rule.name
            costs[name] = cost
            verdicts[name] = verdict.value
            states[name] = state
            total += cost
        return total, costs, verdicts, states, violations

    def step_events(self, code: int) -> list[int]:
        """:meth:`step_raw` for a letter already encoded over :attr:`atoms` (unchecked), returning
        only the indices of the rules violated on this step (each costs its ``weight``;
        ``pending`` costs are not reported: use :meth:`step_raw` for them), with the same
        bookkeeping and restarts; for callers that need no per-rule dicts, such as checking
        a long trace (the loop is :meth:`step_raw`'s, without the results)."""
        events = []
        violated = self._violated
        for k, (advance, restart, is_violated, project, resets) in enumerate(self._events):
            if is_violated[advance(project(code))]:
                if not violated[k]:
                    events.append(k)
                    self._charged[k] = True
                if resets:
                    restart()
                else:
                    violated[k] = True
        return events

    def finish(self) -> CostStep:
        """End-of-episode costs; call once when the episode ends, before :meth:`reset`.

        A rule with ``at_end="charge"`` costs its weight if no violation of it
        was charged since :meth:`reset` and the episode's trace violates it
        under LTLf.  ``verdicts`` holds the LTLf verdict of every rule whose
        machine has that output and whose monitor read a letter since its
        last (re)start; ``violations`` the rules charged now; ``states`` the
        current states.  Changes nothing.  Raises :class:`EmptyTraceError`
        if a charging rule has read nothing since :meth:`reset` (no step).
        """
        costs: dict[str, float] = {}
        verdicts: dict[str, Verdict] = {}
        violations = []
        total = 0.0
        for k, (rule, mon) in enumerate(zip(self.rules, self.monitors)):
            cost = 0.0
            if mon.has_finite_output and not mon.trace_is_empty:
                verdicts[rule.name] = mon.finish()
            if rule.at_end == "charge" and not self._charged[k]:
                if mon.trace_is_empty:  # not charged, so never restarted: no step since reset()
                    raise EmptyTraceError(f"rule {rule.name!r}: finish() before any step; "
                                          "LTLf has no verdict on the empty trace")
                if verdicts[rule.name] is _VIOLATED:
                    cost = rule.weight
                    violations.append(rule.name)
            costs[rule.name] = cost
            total += cost
        states = {r.name: m.state for r, m in zip(self.rules, self.monitors)}
        return CostStep(total, costs, verdicts, states, tuple(violations))


_VIOLATED, _UNDECIDED = Verdict.VIOLATED, Verdict.UNDECIDED


def _projection(positions: list[int], width: int):
    """A function from a letter over all atoms to the letter over one monitor's atoms."""
    if width <= 12:  # a lookup table of at most 4096 entries
        return [project_letters(code, positions) for code in range(1 << width)].__getitem__
    return functools.partial(project_letters, positions=positions)


class VectorCostModel:
    """Per-rule costs for ``num_envs`` environments, with numpy arrays (or torch
    tensors on ``device`` with ``backend="torch"``; see :class:`MonitorBank`).

    :meth:`step` takes one bitmask over :attr:`atoms` per environment and
    returns ``(costs, violated, verdicts, states)``, each of shape
    ``(num_envs, num_rules)``: float costs, boolean violation events, verdict
    codes (:data:`ltlmon.runtime.monitor.VERDICT_CODES`) and monitor states.
    :meth:`finish` gives the end-of-episode costs of the ``at_end="charge"`` rules.
    """

    def __init__(self, rules: Sequence[Rule], num_envs: int, *, backend: str = "numpy", device=None):
        import numpy as np

        self.rules = tuple(rules)
        machines = compile_rules(rules)
        self.bank = MonitorBank(machines, num_envs=num_envs, backend=backend, device=device)
        xp = self._xp = self.bank._xp
        self.atoms = self.bank.atoms
        self.num_envs = num_envs
        self._weight = xp.const(np.asarray([r.weight for r in rules], dtype=np.float64))
        self._pending = xp.const(np.asarray([r.pending for r in rules], dtype=np.float64))
        self._any_pending = any(r.pending for r in rules)
        self._reset_on_violation = xp.const(np.asarray([r.on_violation == "reset" for r in rules]))
        self._charge_at_end = xp.const(np.asarray([r.at_end == "charge" for r in rules]))
        flags = np.zeros((num_envs, len(rules)), dtype=bool)
        self._was_violated = xp.const(flags.copy())
        self._charged = xp.const(flags.copy())  # a violation charged since reset

    def encode(self, letters: Sequence[Letter]):
        """Bitmasks over :attr:`atoms`, one per environment."""
        return self.bank.encode(letters)

    def reset(self, mask=None) -> None:
        """Restart the monitors of all environments, or of those where ``mask`` is true."""
        self.bank.reset(mask)
        if mask is None:
            self._was_violated[:] = False
            self._charged[:] = False
        else:
            mask = self._xp.mask(mask, self.num_envs)
            self._was_violated[mask] = False
            self._charged[mask] = False

    def step(self, letters, check: bool = True):
        """One step of every environment; see the class docstring for the result.
        ``check=False``: the letters come from :meth:`encode` or an encoder over
        :attr:`atoms` (see :meth:`ltlmon.runtime.monitor.MonitorBank.step`)."""
        verdicts = self.bank.step(letters, check=check)
        violated_now = verdicts == 2
        # An event is a step on which the verdict becomes violated; with
        # "reset" every violated step is such a step (the monitor restarted).
        events = violated_now & ~self._was_violated
        self._charged |= events
        costs = events * self._weight
        if self._any_pending:
            costs += (verdicts == 0) * self._pending
        restart = events & self._reset_on_violation
        if bool(restart.any()):
            self.bank.restart(restart)
        # sticky, so that a "stay" rule costs once per episode even when restart_monitors()
        # took its monitor out of the violated sink (elsewhere violated is a sink anyway)
        self._was_violated = (self._was_violated | violated_now) & ~self._reset_on_violation
        return costs, events, verdicts, self.bank.states

    def step_from(self, states, letters, ended=None):
        """The costs and next monitor states of one step taken from ``states`` (local
        state numbers, shape ``(n, num_rules)``) on ``letters`` (``n`` bitmasks over
        :attr:`atoms`), as :meth:`step` would give them had the monitors been in those
        states; the model's own state is untouched and ``n`` need not be :attr:`num_envs`.

        What counterfactual experience needs: a step's letter replayed from monitor
        states the environment was not in.  A violated state of a ``"stay"`` rule counts
        as already charged, so stepping from it costs nothing; ``"reset"`` rules return to
        their initial state on a violation.  With the boolean ``ended`` (``n``,), the
        episode ends after the step: ``"charge"`` rules whose next state's LTLf verdict is
        violated cost their weight once more unless the step itself was charged or the
        state is a violated ``"stay"`` state (the path that led to ``states`` is not
        known, so an earlier charge of a ``"reset"`` rule is not either).
        Returns ``(costs, next_states)``.
        """
        import numpy as np

        if self.bank.backend != "numpy":
            raise NotImplementedError("VectorCostModel.step_from runs on the numpy backend only")
        states = np.asarray(states, dtype=np.int64)
        bank = self.bank
        nxt, verdicts = bank.successors(states, letters)      # checks the states' shape and range
        before = np.take(bank._verdict_at, bank._offset + states * bank._width) == 2
        violated = verdicts == 2
        stay = ~self._reset_on_violation
        events = violated & ~(before & stay)
        costs = events * self._weight
        if self._any_pending:
            costs = costs + (verdicts == 0) * self._pending
        nxt = np.where(events & self._reset_on_violation, 0, nxt)
        if ended is not None and bool(self._charge_at_end.any()):
            finite = np.take(bank._finite_at, bank._offset + nxt * bank._width)
            due = np.asarray(ended, dtype=bool)[:, None] & self._charge_at_end & ~events & ~(violated & stay)
            costs = costs + (due & (finite == 2)) * self._weight
        return costs, nxt

    def restart_monitors(self) -> None:
        """Put every monitor back to its initial state but keep the episode's bookkeeping
        (which "stay" rules were charged): the memoryless costs of a baseline that judges
        each step's labels alone, at most once per episode for a "stay" rule."""
        self.bank.reset()

    def finish(self, mask=None):
        """End-of-episode costs of the environments where the boolean ``mask``
        is true (all by default); call before :meth:`reset` of those.

        Returns ``(costs, charged, verdicts)`` of shape ``(num_envs,
        num_rules)``: float costs (a ``"charge"`` rule's weight where the
        episode's trace violates it under LTLf and no violation of it was
        charged since reset), the boolean charge events, and LTLf verdict
        codes (1 satisfied, 2 violated; 0 where there is none: environment
        outside ``mask``, rule with ``at_end="ignore"``, or monitor restarted
        on the last step).  Changes nothing.  Raises :class:`EmptyTraceError`
        if a selected environment took no step since reset.
        """
        import numpy as np

        bank = self.bank
        selected = self._xp.mask(mask, self.num_envs)
        verdicts = bank.finite_codes(selected)
        empty = bank.empty_traces
        due = selected[:, None] & self._charge_at_end & ~self._charged
        if bool((due & empty).any()):  # uncharged, so never restarted: no step since reset
            envs = sorted({int(e) for e in np.argwhere(self._xp.host(due & empty))[:, 0]})
            raise EmptyTraceError(f"finish() before any step in envs {envs[:5]}: "
                                  "LTLf has no verdict on the empty trace")
        charged = due & (verdicts == 2)
        return charged * self._weight, charged, verdicts
