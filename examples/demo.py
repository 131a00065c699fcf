"""The ltlmon demo: compile the paper's rules, monitor a trace, charge costs.

Run with ``bash scripts/demo.sh``, which then trains PPO-LTL on these rules.
"""

from pathlib import Path

from ltlmon import CostModel, holds, load_spec, monitor_automaton, translate

SPEC = Path(__file__).resolve().parent.parent / "specs" / "zones-episode.toml"
PAPER_RULES = ["G !collision", "G(intersection -> F green)", "(!blue U green) & F yellow"]
TRACE = [set(), {"blue"}, set(), {"green"}, {"wall"}, {"yellow"}, set()]


def main() -> None:
    print("== the paper's rules as automata ==")
    for text in PAPER_RULES:
        ba, ldba, mon = translate(text), translate(text, "ldba"), monitor_automaton(text)
        kind = "deterministic" if ba.is_deterministic() else "nondeterministic"
        verdicts = ", ".join(sorted({str(v) for v in mon.verdicts}))
        print(f"{text}:  Büchi automaton {ba.num_states()} state(s), {kind}; LDBA {ldba.num_states()}; "
              f"monitor {mon.num_states()} ({verdicts})")

    spec = load_spec(SPEC)
    print(f"\n== spec {spec.name!r} ({SPEC.name}) over the trace ==")
    model = CostModel(spec.rules)
    for step, letter in enumerate(TRACE, 1):
        result = model.step(letter)
        verdicts = ", ".join(f"{name}={verdict}" for name, verdict in result.verdicts.items())
        print(f"step {step}: {sorted(letter) or '[]'}  cost {result.total:g}  {verdicts}")
    end = model.finish()
    print(f"episode end: cost {end.total:g}  (finite-trace verdicts: "
          + ", ".join(f"{name}={verdict}" for name, verdict in end.verdicts.items()) + ")")

    f = spec.rules[0].formula
    word = ([set(), {"green"}], [{"yellow"}])
    print(f"\nThe lasso word {word[0]} · {word[1]}^ω satisfies {f}: "
          f"semantics={holds(f, *word)}, automaton={translate(f).accepts(*word)}")
    print("\nHOA of its Büchi automaton:")
    print(translate(f).to_str("hoa"))


if __name__ == "__main__":
    main()
