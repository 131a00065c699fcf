"""ltlmon/__init__.py: the public API, as a Spot user expects it."""

import json

import pytest

import ltlmon


def test_monitor_is_a_function_returning_a_running_monitor():
    m = ltlmon.monitor("G !crash")
    assert isinstance(m, ltlmon.Monitor)
    assert m.step(set()) is ltlmon.Verdict.UNDECIDED and m.step({"crash"}) is ltlmon.Verdict.VIOLATED
    assert m.finish() is ltlmon.Verdict.VIOLATED
    assert ltlmon.monitor("F a", allow_unknown=True).step({"a", "zzz"}) is ltlmon.Verdict.SATISFIED


def test_translate_offers_every_type_including_monitor():
    for kind in ("buchi", "tba", "tgba", "ldba"):
        assert isinstance(ltlmon.translate("G(a -> F b)", kind), ltlmon.Automaton)
    mon = ltlmon.translate("G !crash", type="monitor")
    assert isinstance(mon, ltlmon.MonitorAutomaton)
    assert mon.delta == ltlmon.monitor_automaton("G !crash").delta
    with pytest.raises(ValueError, match="expected one of buchi, tba, tgba, ldba, monitor"):
        ltlmon.translate("a", "dra")


@pytest.mark.parametrize("kind", ["buchi", "monitor"])
def test_to_str_and_save_in_every_format(kind, tmp_path):
    aut = ltlmon.translate("(!blue U green) & F yellow", kind)
    hoa, dot, doc = aut.to_str("hoa"), aut.to_str("dot"), aut.to_str("json")
    assert hoa == aut.to_hoa() and hoa.startswith("HOA: v1") and dot.startswith("digraph")
    assert json.loads(doc)["kind"] == ("monitor" if kind == "monitor" else "automaton")
    assert ltlmon.read_hoa(hoa).num_states() >= 1 and ltlmon.from_json(doc).to_str("json") == doc
    for name, text in (("a.hoa", hoa), ("a.gv", dot), ("a.json", doc), ("a.txt", hoa)):
        aut.save(tmp_path / name)
        assert (tmp_path / name).read_text() == text
    aut.save(tmp_path / "b.txt", "dot")
    assert (tmp_path / "b.txt").read_text() == dot
    with pytest.raises(ValueError, match="unknown format 'svg'"):
        aut.to_str("svg")


def test_formulas_are_accepted_as_text_everywhere():
    f = ltlmon.parse("G(a -> X b)")
    assert ltlmon.as_formula("G(a -> X b)") is f and ltlmon.as_formula(f) is f
    assert ltlmon.simplify("G(a -> X b)") is ltlmon.simplify(f)
    assert ltlmon.holds("G a", [], [{"a"}]) and ltlmon.holds_finite("F a", [set(), {"a"}])
    assert ltlmon.classify("G a").name == "safety"
    with pytest.raises(TypeError, match="expected a formula or its text"):
        ltlmon.as_formula(3)


def test_the_names_of_the_public_api():
    for name in ("parse", "translate", "monitor", "Monitor", "MonitorBank", "Verdict", "Rule", "CostModel",
                 "VectorCostModel", "load_spec", "read_hoa", "Automaton", "LTLError", "LTLSyntaxError",
                 "HOASyntaxError", "SpecError", "TranslationError", "TooLarge", "PositionedError"):
        assert name in ltlmon.__all__ and hasattr(ltlmon, name), name
    assert all(hasattr(ltlmon, name) for name in ltlmon.__all__)


def test_the_former_flat_module_names_are_gone():
    import importlib
    import sys

    # no import hook aliases the flat layout's names (ltlmon/_moved.py is gone): one name, one module
    assert not any(type(f).__module__.startswith("ltlmon") for f in sys.meta_path)
    for old in ("ltlmon.costs", "ltlmon.hoa_reader", "ltlmon.semantics"):
        with pytest.raises(ModuleNotFoundError):
            importlib.import_module(old)
    assert callable(ltlmon.monitor) and callable(ltlmon.translate) and callable(ltlmon.simplify)


def test_the_former_runtime_module_names_are_still_there():
    from ltlmon.runtime import (  # noqa: F401
        VERDICT_CODES,
        EmptyTraceError,
        LetterEncoder,
        LetterError,
        Monitor,
        MonitorBank,
        NoFiniteOutputError,
    )

    assert Monitor is ltlmon.Monitor and MonitorBank is ltlmon.MonitorBank
    assert LetterEncoder is ltlmon.LetterEncoder
    import ltlmon.runtime.monitor as module

    assert module.Monitor is Monitor  # the submodule is not shadowed
