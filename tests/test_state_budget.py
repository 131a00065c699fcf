"""The state budget: a construction past it stops with TooLarge, at every entry point,
instead of running for hours on a formula that needs exponentially many states."""

from __future__ import annotations

import pytest

import ltlmon
from ltlmon.automata.explore import Exploration
from ltlmon.cli import main

WINDOW = "G(a -> X[10] b)"  # the minimal monitor remembers the last 10 a's: 2**10 + 1 states


def test_the_default_budget_admits_a_window_of_ten_and_caps_every_exploration():
    assert ltlmon.monitor(WINDOW).num_states == 2**10 + 1
    assert Exploration().limit == ltlmon.DEFAULT_STATE_BUDGET
    assert Exploration(limit=5).limit == 5                           # a smaller local limit stays
    assert Exploration(limit=10**9).limit == ltlmon.DEFAULT_STATE_BUDGET


def test_past_the_budget_every_entry_point_raises_too_large_naming_the_budget():
    builds = [lambda: ltlmon.monitor(WINDOW), lambda: ltlmon.translate(WINDOW, "tgba"),
              lambda: ltlmon.monitor_automaton(WINDOW, finite=True),
              lambda: ltlmon.CostModel([ltlmon.Rule("w", WINDOW)])]
    for build in builds:
        with ltlmon.state_budget(300), pytest.raises(ltlmon.TooLarge, match="more than 300 states, the state budget"):
            build()


def test_the_budget_is_restored_after_the_block_and_none_lifts_it():
    with ltlmon.state_budget(300):
        with ltlmon.state_budget(None):
            assert Exploration().limit is None
            assert ltlmon.monitor("G(a -> X[9] b)").num_states == 2**9 + 1
        assert Exploration().limit == 300
    assert Exploration().limit == ltlmon.DEFAULT_STATE_BUDGET


def test_a_local_limit_below_the_budget_keeps_its_own_error():
    states = Exploration([0], limit=1, too_many=lambda n: ValueError(f"local {n}"))
    with pytest.raises(ValueError, match="local 1"):
        states.number(1)
    with ltlmon.state_budget(2):
        capped = Exploration([0])
        capped.number(1)
        with pytest.raises(ltlmon.TooLarge, match="more than 2 states"):
            capped.number(2)


@pytest.mark.parametrize("bad", [0, -1, 2.5, True, "10"])
def test_a_budget_is_a_positive_int_or_none(bad):
    with pytest.raises(ValueError, match="positive int or None"):
        with ltlmon.state_budget(bad):
            pass


def test_the_cli_reports_the_budget_in_one_line_with_exit_code_2(capsys, tmp_path):
    assert main(["info", "--max-states", "300", WINDOW]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err
    assert f"formula {WINDOW!r}: cannot translate the formula: the automaton needs more than 300 states" in err
    assert "--max-states" in err
    spec = tmp_path / "s.toml"
    spec.write_text(f'[[rules]]\nname = "window"\nformula = "{WINDOW}"\n', encoding="utf-8")
    trace = tmp_path / "t.jsonl"
    trace.write_text('["a"]\n', encoding="utf-8")
    assert main(["check", "--max-states", "300", str(spec), str(trace)]) == 2
    assert "rule 'window': cannot translate the formula: the automaton needs more than 300" in capsys.readouterr().err
    assert main(["check", "--max-states", "0", str(spec), str(trace)]) == 0   # 0: no budget


def test_the_cli_refuses_a_negative_or_non_numeric_budget(capsys):
    for bad in ("-3", "many"):
        with pytest.raises(SystemExit) as exit_:
            main(["info", "--max-states", bad, "a"])
        assert exit_.value.code == 2
        assert "--max-states" in capsys.readouterr().err
