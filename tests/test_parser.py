import pytest

from ltlmon import LTLSyntaxError, parse
from ltlmon.logic import formula as fm


a, b, c = fm.Atom("a"), fm.Atom("b"), fm.Atom("c")


@pytest.mark.parametrize("text, expected", [
    # binary precedence, lowest first (Spot's): -> <-> < | < xor < & < U R W M
    ("a -> b <-> c", fm.Implies(a, fm.Equiv(b, c))),
    ("a <-> b -> c", fm.Equiv(a, fm.Implies(b, c))),
    ("a -> b -> c", fm.Implies(a, fm.Implies(b, c))),
    ("a xor b | c", fm.Or(fm.Xor(a, b), c)),
    ("a | b xor c", fm.Or(a, fm.Xor(b, c))),
    ("a xor b & c", fm.Xor(a, fm.And(b, c))),
    ("a | b & c", fm.Or(a, fm.And(b, c))),
    ("a & b U c", fm.And(a, fm.U(b, c))),
    ("a U b U c", fm.U(a, fm.U(b, c))),
    ("a W b R c", fm.W(a, fm.R(b, c))),
    ("a M b U c", fm.M(a, fm.U(b, c))),
    ("a -> b xor c", fm.Implies(a, fm.Xor(b, c))),
    ("a xor b xor c", fm.Xor(fm.Xor(a, b), c)),
    # prefix operators bind tighter than every binary one
    ("G a & b", fm.And(fm.G(a), b)),
    ("F a U b", fm.U(fm.F(a), b)),
    ("X a U b", fm.U(fm.X(a), b)),
    ("!a U b", fm.U(fm.Not(a), b)),
    ("!X a", fm.Not(fm.X(a))),
    # alternative spellings
    ("a && b || c", fm.Or(fm.And(a, b), c)),
    ("a /\\ b \\/ c", fm.Or(fm.And(a, b), c)),
    ("~a => b", fm.Implies(fm.Not(a), b)),
    ("a <=> b", fm.Equiv(a, b)),
    ("a ^ b", fm.Xor(a, b)),
    ("a V b", fm.R(a, b)),
    ("[]<>a", fm.G(fm.F(a))),
    ("a --> b", fm.Implies(a, b)),
    ("(((a)))", a),
    ("a\n  &\tb", fm.And(a, b)),
])
def test_precedence_and_spellings(text, expected):
    assert parse(text) is expected


@pytest.mark.parametrize("text, expected", [
    ("GFp1", fm.G(fm.F(fm.Atom("p1")))),
    ("Xfoo", fm.X(fm.Atom("foo"))),
    ("Foo", fm.F(fm.Atom("oo"))),
    ("FGXa", fm.F(fm.G(fm.X(a)))),
    ("aUb", fm.Atom("aUb")),
    ("X1", fm.Atom("X1")),
    ("F1a", fm.Atom("F1a")),
    ("G.a", fm.G(fm.Atom(".a"))),
    ("F_1", fm.F(fm.Atom("_1"))),
    ('"lane.left"', fm.Atom("lane.left")),
    ('"a b" & "X"', fm.And(fm.Atom("a b"), fm.Atom("X"))),
    ('"q\\"uote"', fm.Atom('q"uote')),
    ("in_zone_blue", fm.Atom("in_zone_blue")),
    ("true", fm.TRUE), ("1", fm.TRUE), ("FALSE", fm.FALSE), ("0", fm.FALSE), ("True", fm.TRUE),
    ("Xtrue", fm.X(fm.TRUE)),
    ("false_", fm.Atom("false_")),
    ("a Ub", fm.U(a, b)),  # after an operand only an operator can follow
])
def test_lexing_as_in_spot(text, expected):
    assert parse(text) is expected


@pytest.mark.parametrize("text, expected", [
    ("X[3] a", "XXXa"),
    ("X[0] a", "a"),
    ("X [2] a", "XXa"),
    ("F[2..4] a", "XX(a | X(a | Xa))"),
    ("G[2..4] a", "XX(a & X(a & Xa))"),
    ("F[1:2] a", "X(a | Xa)"),
    ("G[0..0] a", "a"),
    ("F[2..] a", "XXFa"),
    ("G[1..] a", "XGa"),
    ("X[!] a", "Xa"),
    ("X[]a", "XGa"),
])
def test_bounded_operators_expand_to_nested_next(text, expected):
    assert parse(text) is parse(expected)


def syntax_error(text):
    with pytest.raises(LTLSyntaxError) as info:
        parse(text)
    return info.value


@pytest.mark.parametrize("text, column, words", [
    ("", 1, "empty formula"),
    ("   ", 1, "empty formula"),
    ("(a & b", 7, "missing ')'"),
    ("G(a -> (b | c)", 15, "'(' at line 1, column 2"),
    ("a & b)", 6, "unmatched ')'"),
    ("a ? b", 3, "unexpected character '?'"),
    ("a b", 3, "unexpected atomic proposition b"),
    ("G a b", 5, "unexpected atomic proposition b"),
    ("a &", 3, "missing operand"),
    ("& a", 1, "cannot start with '&'"),
    ("a U U b", 5, "unexpected operator 'U'"),
    ("G (a) (b)", 7, "unexpected '('"),
    ("Y", 1, "formula ends after 'Y'"),            # past operators need their operand
    ("S a", 1, "unexpected operator 'S'"),
    ("a & T", 5, "'T' is an operator"),
    ("O[3..1] a", 6, "empty interval"),
    ("{a;b}[]-> c", 1, "PSL/SERE syntax"),
    ("a[*2]", 2, "PSL/SERE syntax"),
    ("G(a -> b) é", 11, "U+00E9"),
    ("G α", 3, "U+03B1"),
    ('"abc', 1, "unclosed string"),
    ("F[3..1] a", 6, "empty interval"),
    ("X[x] a", 3, "expected a number"),
    ("U", 1, "'U' is an operator"),
    ("a & xor", 5, "'xor' is an operator"),
])
def test_syntax_errors_name_the_problem_and_column(text, column, words):
    err = syntax_error(text)
    assert words in err.message
    assert (err.line, err.column) == (1, column)
    assert "^" in err.snippet and str(err).startswith(err.message)


def test_syntax_error_on_a_later_line_has_line_and_caret():
    err = syntax_error("G(a ->\n   b c)")
    assert (err.line, err.column) == (2, 6)
    assert err.snippet.splitlines() == ["     b c)", "       ^"]


def test_syntax_error_is_a_value_error_and_not_a_lark_exception():
    err = syntax_error("a &&& b")
    assert isinstance(err, ValueError)
    assert err.__cause__ is None and err.__suppress_context__


def test_huge_bounds_are_rejected():
    err = syntax_error("X[100000] a")
    assert "larger than the supported maximum" in err.message


def test_parse_rejects_non_strings():
    with pytest.raises(TypeError):
        parse(42)
