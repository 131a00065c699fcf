"""ltlmon.io.dot: DOT export and Graphviz pictures."""

import shutil

import pytest

from ltlmon import translate
from ltlmon.io.dot import render, to_dot
from ltlmon.algorithms.monitor import monitor_automaton


def test_dot_shows_initial_arrow_accepting_states_guards_and_verdicts():
    dot = to_dot(translate("G(a -> F b)"))
    assert "init -> 0;" in dot and "doublecircle" in dot and 'label="!a | b"' in dot
    tgba = to_dot(translate("GF a & GF b", "tgba"))
    assert "{0,1}" in tgba and "penwidth=2" in tgba
    mon = to_dot(monitor_automaton("G !collision"))
    assert "violated" in mon and "#f4a6a6" in mon and "undecided" in mon
    eps = to_dot(translate("G(p0 -> F(p1 & X F p2))", "ldba", jumps="epsilon"))
    assert "style=dashed" in eps


@pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz's dot is not installed")
def test_real_dot_renders_svg_and_png():
    dot = to_dot(translate("(!blue U green) & F yellow"))
    svg = render(dot, "svg")
    assert svg.startswith(b"<?xml") and b"<svg" in svg and b"green" in svg
    assert render(to_dot(monitor_automaton("a U b")), "png").startswith(b"\x89PNG\r\n")
    with pytest.raises(ValueError, match="unknown picture format"):
        render(dot, "gif")
