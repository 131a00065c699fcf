"""Reading HOA v1: round trips through our writer, Spot as oracle, ε-jumps,
hand-written corner cases and malformed input."""

import random

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import LITERATURE
from ltlmon import LTLError, parse, translate
from ltlmon.automata.guards import MAX_ATOMS, Alphabet
from ltlmon.io.hoa_reader import HOASyntaxError, read_hoa, read_hoa_all
from ltlmon.logic.semantics import holds



def random_lassos(text: str, count: int = 20) -> list[tuple[list[frozenset], list[frozenset]]]:
    """Fixed pseudo-random lasso words over the atoms of ``text`` (seeded by the formula)."""
    rng = random.Random(text)
    atoms = parse(text).atoms()

    def letter():
        return frozenset(a for a in atoms if rng.random() < 0.5)

    return [([letter() for _ in range(rng.randint(0, 3))], [letter() for _ in range(rng.randint(1, 3))])
            for _ in range(count)]


def hoa(*lines: str) -> str:
    return "\n".join(lines) + "\n"


# -- round trip through ltlmon's writer ------------------------------------------

@pytest.mark.parametrize("kind", ["buchi", "tba", "tgba"])
@pytest.mark.parametrize("text", LITERATURE)
def test_round_trip_of_literature_automata(text, kind):
    original = translate(text, kind)
    written = original.to_hoa()
    back = read_hoa(written)
    assert back.num_states() == original.num_states()
    assert back.num_edges() == original.num_edges()
    assert back.atoms == original.atoms and back.initial == original.initial
    assert back.num_sets == original.num_sets and back.state_based == original.state_based
    assert back.name == original.name and back.state_names == original.state_names
    assert back.to_hoa() == written
    for prefix, loop in random_lassos(text):
        expected = holds(text, prefix, loop)
        assert original.accepts(prefix, loop) == expected
        assert back.accepts(prefix, loop) == expected, (text, kind, prefix, loop)


EPS_FORMULA = "G(p0 -> F(p1 & X F p2))"


def test_epsilon_jumps_round_trip():
    ldba = translate(EPS_FORMULA, "ldba", jumps="epsilon")
    assert ldba.epsilon is not None and any(ldba.epsilon)
    written = ldba.to_hoa()
    assert '"__epsilon__"' in written
    back = read_hoa(written)
    assert back.atoms == ldba.atoms == ("p0", "p1", "p2")  # the ε atom is gone
    assert back.epsilon == ldba.epsilon
    assert back.num_states() == ldba.num_states() and back.num_edges() == ldba.num_edges()
    assert [[(e.dst, e.guard, e.marks) for e in out] for out in back.edges] == \
           [[(e.dst, e.guard, e.marks) for e in out] for out in ldba.edges]
    for prefix, loop in random_lassos(EPS_FORMULA, 60):
        assert back.accepts(prefix, loop) == ldba.accepts(prefix, loop) == holds(EPS_FORMULA, prefix, loop)


def test_epsilon_atom_is_ordinary_when_not_last_or_used_otherwise():
    not_last = hoa('HOA: v1', 'States: 1', 'Start: 0', 'AP: 2 "__epsilon__" "a"', 'Acceptance: 0 t',
                   '--BODY--', 'State: 0', '[0] 0', '[!0&1] 0', '--END--')
    aut = read_hoa(not_last)
    assert aut.atoms == ("__epsilon__", "a") and aut.epsilon is None and aut.num_edges() == 2
    mixed = hoa('HOA: v1', 'States: 2', 'Start: 0', 'AP: 2 "a" "__epsilon__"', 'Acceptance: 0 t',
                '--BODY--', 'State: 0', '[1] 1', '[0 | 1] 0', 'State: 1', '[t] 1', '--END--')
    aut = read_hoa(mixed)
    assert aut.atoms == ("a", "__epsilon__") and aut.epsilon is None
    # Required true in an equivalent form, other edges requiring it false:
    # ε-jumps, and edges over the remaining atom.
    ok = hoa('HOA: v1', 'States: 2', 'Start: 0', 'AP: 2 "a" "__epsilon__"', 'Acceptance: 1 Inf(0)',
             '--BODY--', 'State: 0', '[!!1 & (0 | !0)] 1', '[!1&0] 0', 'State: 1', '[!1] 1 {0}', '--END--')
    aut = read_hoa(ok)
    assert aut.atoms == ("a",) and aut.epsilon == [[1], []]
    assert [(e.dst, e.guard, e.marks) for e in aut.edges[0]] == [(0, aut.alphabet.literal("a"), 0)]
    assert aut.accepts([{"a"}], [set()]) and aut.accepts([], [set()])


# -- Spot as oracle ----------------------------------------------------------------

SPOT_KINDS = [("BA",), ("tgba",), ("BA", "sbacc"), ("monitor", "det")]
SPOT_MISSING = "Spot (pip install spottl) is the external oracle for these tests"


def spot_equivalent(spot, ours, reference) -> bool:
    return bool(spot.are_equivalent(spot.automaton(ours.to_hoa()), reference))


@pytest.mark.parametrize("text", LITERATURE)
def test_spot_automata_read_back_equivalent(text):
    spot = pytest.importorskip("spot", reason=SPOT_MISSING)
    formula = spot.formula(text)
    for args in SPOT_KINDS:
        theirs = spot.translate(formula, *args)
        reference = theirs if args[0] == "monitor" else formula
        for options in ((), ("i",)):  # explicit labels, then implicit ones where Spot can
            written = theirs.to_str("hoa", *options)
            ours = read_hoa(written)
            assert ours.num_states() == theirs.num_states()
            assert set(ours.atoms) == {str(a) for a in theirs.ap()}  # Spot may reorder them
            if ours.num_sets:
                assert ours.state_based == bool(theirs.prop_state_acc())
            assert spot_equivalent(spot, ours, reference), (text, args, options, written)


def test_spot_implicit_labels_are_exercised():
    spot = pytest.importorskip("spot", reason=SPOT_MISSING)
    seen = 0
    for text in LITERATURE[:40]:
        for args in SPOT_KINDS:
            written = spot.translate(text, *args).to_str("hoa", "i")
            if "implicit-labels" in written:
                seen += 1
                ours = read_hoa(written)
                one_letter = {ours.alphabet.letter_guard(v) for v in range(ours.alphabet.num_letters)}
                assert all(e.guard in one_letter for out in ours.edges for e in out)
    assert seen >= 10


def test_spot_stream():
    spot = pytest.importorskip("spot", reason=SPOT_MISSING)
    texts = LITERATURE[:12]
    auts = [spot.translate(t, *SPOT_KINDS[i % len(SPOT_KINDS)]) for i, t in enumerate(texts)]
    stream = "".join(a.to_str("hoa") + "\n" for a in auts)
    ours = read_hoa_all(stream)
    assert len(ours) == len(auts)
    for mine, theirs in zip(ours, auts):
        assert spot_equivalent(spot, mine, theirs)
    # An aborted automaton in the middle of a stream is skipped.
    broken = auts[0].to_str("hoa") + "\n" + auts[1].to_str("hoa").split("--BODY--")[0] + " --ABORT--\n"
    broken += auts[2].to_str("hoa")
    ours = read_hoa_all(broken)
    assert len(ours) == 2
    assert spot_equivalent(spot, ours[0], auts[0]) and spot_equivalent(spot, ours[1], auts[2])


def test_spot_writes_what_we_read_for_an_ldba():
    spot = pytest.importorskip("spot", reason=SPOT_MISSING)
    # Without ε-jumps an LDBA is an ordinary Büchi automaton for Spot too.
    ldba = translate(EPS_FORMULA, "ldba", jumps="letter")
    back = read_hoa(spot.automaton(ldba.to_hoa()).to_str("hoa"))
    assert spot_equivalent(spot, back, spot.formula(EPS_FORMULA))


# -- hand-written inputs ------------------------------------------------------------

def test_aliases_comments_and_operators():
    text = hoa('HOA: v1 /* a /* nested */ comment */',
               'name: "GFa & GF(b & c)"',
               'tool: "hand" "1.0"',
               'States: 1', 'Start: 0',
               'acc-name: generalized-Buchi 2',
               'Acceptance: 2 (Inf(0) & Inf(1))',
               'AP: 3 "a" "b" "c"',
               'Alias: @a 0',
               'Alias: @bc 1 & 2',
               'Alias: @not-bc !@bc',
               'properties: trans-labels explicit-labels trans-acc',
               'spot-extra: 1 t "x" ident',
               '--BODY--',
               'State: 0',
               '[!@a & @not-bc] 0',
               '[@a & !(@bc)] 0 {0}',
               '[!@a & @bc | f] 0 {1}',
               '[@a & @bc & t] 0 {0 1}',
               '--END--')
    aut = read_hoa(text)
    alpha = aut.alphabet
    a, b, c = (alpha.literal(x) for x in "abc")
    na, nbc = alpha.literal("a", False), alpha.full & ~(b & c)
    assert aut.name == "GFa & GF(b & c)" and aut.state_names is None
    assert aut.num_sets == 2 and not aut.state_based
    assert [(e.guard, e.marks) for e in aut.edges[0]] == [(na & nbc, 0), (a & nbc, 1), (na & b & c, 2),
                                                          (a & b & c, 3)]
    assert aut.accepts([], [{"a"}, {"b", "c"}]) and not aut.accepts([], [{"a"}, {"b"}])


def test_state_labels_and_state_names():
    text = hoa('HOA: v1', 'States: 3', 'Start: 0', 'AP: 1 "a"', 'Acceptance: 1 Inf(0)', '--BODY--',
               'State: [0] 0 "a holds" {0}', '0 1',
               'State: [!0] 1', '0 1 2',
               'State: [t] 2 "sink"',
               '--END--')
    aut = read_hoa(text)
    a, na = aut.alphabet.literal("a"), aut.alphabet.literal("a", False)
    assert aut.state_names == ["a holds", "1", "sink"]
    assert [(e.dst, e.guard, e.marks) for e in aut.edges[0]] == [(0, a, 1), (1, a, 1)]
    assert [(e.dst, e.guard, e.marks) for e in aut.edges[1]] == [(0, na, 0), (1, na, 0), (2, na, 0)]
    assert aut.edges[2] == [] and aut.state_based
    assert aut.accepts([], [{"a"}]) and not aut.accepts([], [set()])


def test_implicit_labels():
    text = hoa('HOA: v1', 'States: 3', 'Start: 0', 'AP: 2 "a" "b"', 'acc-name: Buchi', 'Acceptance: 1 Inf(0)',
               '--BODY--',
               'State: 0 {0}', '2 /* !a&!b */ 0 /* a&!b */ 1 1',
               'State: 1', '1 1 1 1',
               'State: 2 {0}', '2 2 2 2',
               '--END--')
    aut = read_hoa(text)
    letter = aut.alphabet.letter_guard
    assert [(e.dst, e.guard) for e in aut.edges[0]] == [(2, letter(0)), (0, letter(1)), (1, letter(2)), (1, letter(3))]
    assert aut.state_based and aut.is_deterministic() and aut.is_complete()
    assert aut.accepts([], [{"a"}]) and aut.accepts([], [set()]) and not aut.accepts([{"b"}], [set()])
    no_atoms = hoa('HOA: v1', 'Start: 0', 'Acceptance: 0 t', '--BODY--', 'State: 0', '0', '--END--')
    aut = read_hoa(no_atoms)
    assert aut.atoms == () and [(e.dst, e.guard) for e in aut.edges[0]] == [(0, aut.alphabet.full)]


def test_mixed_state_and_transition_marks_are_united():
    text = hoa('HOA: v1', 'name: "GFa | G(b <-> Xa)"', 'Start: 0', 'acc-name: Buchi', 'Acceptance: 2 Inf(1)',
               'AP: 2 "a" "b"', 'properties: explicit-labels trans-labels', '--BODY--',
               'State: 0', '[t] 1', '[1] 2', '[!1] 3',
               'State: 1 "GFa"', '[0] 1 {1}', '[!0] 1 {0}',
               'State: 2 "a & G(b <-> Xa)" {1}', '[0&1] 2', '[0&!1] 3 {0 1}',
               'State: 3 "!a & G(b <-> Xa)" {1}', '[!0&1] 2', '[!0&!1] 3',
               '--END--')
    aut = read_hoa(text)
    # Set 0 is not in the condition: its marks are dropped.
    assert aut.num_states() == 4 and not aut.state_based and aut.num_sets == 1
    assert [e.marks for out in aut.edges for e in out] == [0, 0, 0, 1, 0, 1, 1, 1, 1]
    assert aut.state_names == ["0", "GFa", "a & G(b <-> Xa)", "!a & G(b <-> Xa)"]
    assert aut.accepts([], [{"a"}, set()]) and aut.accepts([{"b"}], [{"a", "b"}])
    assert not aut.accepts([], [{"b"}, set()])


@pytest.mark.parametrize("condition, num_sets, marks", [
    ("3 Inf(2)&Inf(0)", 2, [0b01, 0b10, 0b11, 0]),   # renumbered in order of appearance, set 1 dropped
    ("1 Inf(0)&Inf(0)", 1, [0, 1, 1, 0]),
    ("2 t", 0, [0, 0, 0, 0]),
    ("1 t & (Inf(0))", 1, [0, 1, 1, 0]),
])
def test_acceptance_sets_are_renumbered(condition, num_sets, marks):
    sigs = {"3": ["{2}", "{0}", "{0 2}", "{1}"], "1": ["", "{0}", "{0}", ""],
            "2": ["{1}", "{0}", "{0 1}", ""]}[condition.split()[0]]
    labels = ["0&1", "0&!1", "!0&1", "!0&!1"]
    text = hoa('HOA: v1', 'States: 1', 'Start: 0', 'AP: 2 "a" "b"', f'Acceptance: {condition}', '--BODY--',
               'State: 0', *(f'[{g}] 0 {s}' for g, s in zip(labels, sigs)), '--END--')
    aut = read_hoa(text)
    assert aut.num_sets == num_sets and [e.marks for e in aut.edges[0]] == marks


def test_false_acceptance_and_empty_automata():
    never = hoa('HOA: v1', 'States: 1', 'Start: 0', 'acc-name: none', 'Acceptance: 0 f', '--BODY--',
                'State: 0', '[t] 0', '--END--')
    aut = read_hoa(never)
    assert aut.num_sets == 1 and aut.is_empty() and not aut.accepts([], [set()])
    aut = read_hoa(never.replace("0 f", "1 Inf(0) & (f & t)").replace("[t] 0", "[t] 0 {0}"))
    assert aut.num_sets == 1 and aut.is_empty() and aut.edges[0][0].marks == 0
    no_states = read_hoa(hoa('HOA: v1', 'States: 0', 'Acceptance: 0 t', '--BODY--', '--END--'))
    assert no_states.num_states() == 1 and no_states.is_empty()
    no_start = read_hoa(hoa('HOA: v1', 'States: 2', 'Acceptance: 0 t', '--BODY--',
                            'State: 0 "x"', '[t] 1', 'State: 1', '[t] 1', '--END--'))
    assert no_start.num_states() == 3 and no_start.initial == 2 and no_start.is_empty()
    assert no_start.state_names == ["x", "1", "2"]


def test_state_count_is_inferred_and_undescribed_states_have_no_edges():
    text = hoa('HOA: v1', 'Start: 1', 'AP: 1 "a"', 'Acceptance: 1 Inf(0)', '--BODY--',
               'State: 1', '[0] 4 {0}', '[!0] 1', 'State: 4 {0}', '[t] 4', '--END--')
    aut = read_hoa(text)
    assert aut.num_states() == 5 and aut.initial == 1
    assert aut.edges[0] == aut.edges[2] == aut.edges[3] == []
    declared = read_hoa(hoa('HOA: v1', 'States: 6', 'Start: 0', 'Acceptance: 0 t', '--BODY--',
                            'State: 0', '[t] 0', '--END--'))
    assert declared.num_states() == 6 and all(not out for out in declared.edges[1:])


def test_state_based_flag():
    def read(props: str, state_sig: str, edge_sig: str):
        return read_hoa(hoa('HOA: v1', 'States: 1', 'Start: 0', 'Acceptance: 1 Inf(0)', props, '--BODY--',
                            f'State: 0 {state_sig}', f'[t] 0 {edge_sig}', '--END--'))

    assert read("properties: state-acc", "{0}", "").state_based
    assert read("", "{0}", "").state_based                  # all marks on states
    assert not read("properties: state-acc", "", "{0}").state_based
    assert not read("", "{0}", "{0}").state_based
    assert read("properties: state-acc", "", "").state_based
    assert not read("properties: trans-acc", "", "").state_based
    assert not read("properties: !state-acc", "", "").state_based  # negated (HOA v1.1)
    # Marks of sets outside the condition do not count.
    aut = read_hoa(hoa('HOA: v1', 'States: 1', 'Start: 0', 'Acceptance: 2 Inf(1)', '--BODY--',
                       'State: 0 {1}', '[t] 0 {0}', '--END--'))
    assert aut.state_based and aut.edges[0][0].marks == 1


def test_stream_with_aborts_and_version_1_1():
    one = hoa('HOA: v1', 'States: 1', 'Start: 0', 'Acceptance: 0 t', '--BODY--',
              'State: 0', '[t] 0', '--END--')
    aborted_in_header = 'HOA: v1 States: 2 --ABORT--\n'
    aborted_in_body = 'HOA: v1 Acceptance: 0 t --BODY-- State: 0 [t] --ABORT--'
    newer = 'HOA: v1.1 Start: 0 Acceptance: 0 t properties: !complete --BODY-- State: 0 --END--'
    auts = read_hoa_all(one + aborted_in_header + one + aborted_in_body + newer)
    assert len(auts) == 3 and [a.num_edges() for a in auts] == [1, 1, 0]
    assert read_hoa_all("") == [] and read_hoa_all("/* nothing */ --ABORT--") == []
    # "foo--ABORT--" is an identifier, not an abort (it is ignored with its header).
    assert len(read_hoa_all(one.replace("--BODY--", "x-note: foo--ABORT-- --BODY--"))) == 1


def test_many_atoms():
    """Guards are BDDs: 70 atoms read as well as 2; more than MAX_ATOMS is refused where declared."""
    atoms = " ".join(f'"p{i}"' for i in range(70))
    text = hoa('HOA: v1', 'States: 1', 'Start: 0', f'AP: 70 {atoms}', 'Acceptance: 1 Inf(0)', '--BODY--',
               'State: 0', '[0&69] 0 {0}', '[!0 | !69] 0', '--END--')
    aut = read_hoa(text)
    assert len(aut.atoms) == 70 and aut.is_deterministic() and aut.is_complete()
    assert aut.accepts([], [{"p0", "p69"}]) and not aut.accepts([], [{"p0"}])
    too_many = " ".join(f'"p{i}"' for i in range(MAX_ATOMS + 1))
    text = hoa('HOA: v1', 'States: 1', 'Start: 0', f'AP: {MAX_ATOMS + 1} {too_many}', 'Acceptance: 0 t',
               '--BODY--', 'State: 0', '[t] 0', '--END--')
    with pytest.raises(HOASyntaxError, match=f"at most {MAX_ATOMS}") as info:
        read_hoa(text)
    assert info.value.line == 4
    # 20 atoms and ltlmon's ε atom: the ε atom goes away.
    atoms = " ".join(f'"p{i}"' for i in range(20)) + ' "__epsilon__"'
    text = hoa('HOA: v1', 'States: 2', 'Start: 0', f'AP: 21 {atoms}', 'Acceptance: 1 Inf(0)', '--BODY--',
               'State: 0', '[!20] 0', '[20] 1', 'State: 1', '[0&!20] 1 {0}', '--END--')
    aut = read_hoa(text)
    assert len(aut.atoms) == 20 and aut.epsilon == [[1], []]
    assert aut.accepts([], [{"p0"}]) and not aut.accepts([], [set()])


# -- malformed input ------------------------------------------------------------------

GOOD = ['HOA: v1', 'States: 2', 'Start: 0', 'AP: 2 "a" "b"', 'Acceptance: 1 Inf(0)', '--BODY--',
        'State: 0', '[0] 1 {0}', 'State: 1', '[t] 1', '--END--']


def replace(line: int, new: str) -> str:
    """GOOD with its 1-based line ``line`` replaced by ``new``."""
    lines = list(GOOD)
    lines[line - 1] = new
    return hoa(*lines)


MALFORMED = [
    # (text, words in the message, line)
    (hoa(*GOOD[:5], *GOOD[6:]), ["missing --BODY--"], 6),
    (hoa(*GOOD[:5]), ["missing --BODY--"], 6),
    (hoa(*GOOD[:-1]), ["missing --END--"], 11),
    (replace(8, "[@x] 1"), ["undefined alias @x"], 8),
    (replace(4, 'AP: 2 "a" "b" Alias: @c @d Alias: @d 0'), ["undefined alias @d"], 4),
    (replace(4, 'AP: 2 "a" "b" Alias: @c 0 Alias: @c 1'), ["alias @c", "twice"], 4),
    (replace(8, "[0 & 2] 1"), ["atomic proposition 2", "out of range"], 8),
    (replace(4, 'AP: 2 "a" "b" Alias: @c 7'), ["atomic proposition 7", "out of range"], 4),
    (replace(8, "[0] 2"), ["state 2", "out of range"], 8),
    (replace(9, "State: 5"), ["state 5", "out of range"], 9),
    (replace(9, "State: 0"), ["state 0", "described twice"], 9),
    (replace(9, "State: x"), ["expected a state number"], 9),
    (replace(3, "Start: 4"), ["state 4", "out of range"], 3),
    (replace(4, 'AP: 2 "a" "b'), ["unterminated string"], 4),
    (replace(7, "State: 0 /* open /* nested */"), ["unterminated comment"], 7),
    (replace(5, "Acceptance: 1 Fin(0)"), ["acceptance condition", "not supported", "Büchi"], 5),
    (replace(5, "acc-name: co-Buchi\nAcceptance: 1 Fin(0)"), ["not supported", "co-Buchi"], 6),
    (replace(5, "Acceptance: 2 Inf(0) | Inf(1)"), ["disjunction", "not supported"], 5),
    (replace(5, "acc-name: Rabin 1\nAcceptance: 2 (Fin(0) & Inf(1))"), ["not supported", "Rabin"], 6),
    (replace(5, "acc-name: parity min even 2\nAcceptance: 2 Inf(0) | (Fin(0)&Inf(1))"), ["not supported"], 6),
    (replace(5, "Acceptance: 1 Inf(!0)"), ["not supported"], 5),
    (replace(5, "Acceptance: 1 Inf(1)"), ["acceptance set 1", "out of range"], 5),
    (replace(5, "Acceptance: 1 Foo(0)"), ["expected Inf"], 5),
    (replace(8, "[0] 1 {3}"), ["acceptance set 3", "out of range"], 8),
    (replace(8, "[0] 1 {0"), ["expected an acceptance set number or '}'"], 9),
    (replace(5, "States: 3"), ["States: may occur only once"], 5),
    (replace(6, "--BOD--"), ["unexpected character '-'"], 6),
    (replace(8, "[0] 0&1"), ["alternating automata are not supported"], 8),
    (replace(3, "Start: 0&1"), ["alternating/multiple initial states are not supported"], 3),
    (replace(3, "Start: 0\nStart: 1"), ["alternating/multiple initial states are not supported"], 4),
    (replace(4, 'AP: 3 "a" "b"'), ["declares 3 atomic propositions but names 2"], 4),
    (replace(4, 'AP: 2 "a" "a"'), ["duplicate atomic proposition"], 4),
    (replace(4, 'AP: 2 "a" "b" Extra: 1'), ["unsupported header Extra:", "uppercase"], 4),
    (replace(5, "acc-name: Buchi"), ["missing Acceptance:"], 6),
    (replace(1, "HOA: v2"), ["unsupported HOA version v2"], 1),
    (replace(1, "States: 1"), ["expected HOA:"], 1),
    (replace(8, "[0] 1 {0}\n1"), ["mixes labelled and unlabelled edges"], 9),
    (replace(10, "1 1 1"), ["implicit labels", "2^2 = 4"], 9),
    (replace(9, "State: [t] 1\n[0] 1"), ["state label", "must not have labels"], 10),
    (replace(8, "[0 1] 1"), ["expected ']'"], 8),
    (replace(8, "[0 & ] 1"), ["expected t, f"], 8),
    (replace(8, "[(0 | 1] 1"), ["expected ')'"], 8),
    (replace(8, "[" + "(" * 150 + "0" + ")" * 150 + "] 1"), ["nested more than"], 8),
    (replace(8, "[" + "!" * 500 + "0] 1"), ["nested more than"], 8),
    (replace(2, "States: 99999999999"), ["too large"], 2),
    (replace(2, "States: 2000000000"), ["at most"], 2),
    (replace(8, "[0] 1 # comment"), ["unexpected character '#'"], 8),
    (replace(7, "[0] 1"), ["expected State: or --END--"], 7),
    (hoa(*GOOD[:-1], *GOOD), ["missing --END--", "new automaton"], 11),
    (hoa(*GOOD[:5], *GOOD), ["missing --BODY--", "new automaton"], 6),
    (hoa(*GOOD, *GOOD), ["exactly one automaton, found 2"], 12),
    ("HOA: v1 Acceptance: 0 t --BODY-- State: 0 [t] 1000000 --END--", ["at most"], 1),
    ("HOA: v1 Acceptance: 0 t --BODY-- State: 0\n[0", ["the end of the input"], 2),
    (replace(5, "Acceptance: 1 " + "(" * 150 + "Inf(0)" + ")" * 150), ["nested more than"], 5),
    ("", ["no automaton found"], 1),
    ("\n/* just a comment */\n", ["no automaton found"], 3),
]


@pytest.mark.parametrize("text, words, line", MALFORMED)
def test_malformed_input_is_reported_with_its_position(text, words, line):
    with pytest.raises(HOASyntaxError) as info:
        read_hoa(text)
    err = info.value
    for word in words:
        assert word in err.message, (word, err.message)
    assert err.line == line, str(err)
    assert err.column >= 1
    assert f"line {line}, column {err.column}" in str(err)
    assert isinstance(err, LTLError) and isinstance(err, ValueError)


def test_error_columns_point_at_the_token():
    with pytest.raises(HOASyntaxError) as info:
        read_hoa(replace(8, "[0 & 2] 1"))
    assert (info.value.line, info.value.column) == (8, 6)
    assert info.value.snippet.splitlines()[-1].strip() == "^"
    with pytest.raises(HOASyntaxError) as info:
        read_hoa(replace(8, "[0] 0&1"))
    assert info.value.column == 6


SAMPLES = ["".join(GOOD[i] + "\n" for i in range(len(GOOD))),
           translate("GF p0 & GF p1", "tgba").to_hoa(),
           translate(EPS_FORMULA, "ldba", jumps="epsilon").to_hoa(),
           hoa('HOA: v1', 'Start: 0', 'AP: 1 "a"', 'Alias: @a !0', 'Acceptance: 1 Inf(0)', '--BODY--',
               'State: [@a] 0 "n" {0}', '0 1', 'State: 1', '0 1', '--END--')]
NOISE = list('[](){}!&|@"/*:-t01 \nAPS') + ["--END--", "--BODY--", "--ABORT--", "State:", "HOA: v1", "Inf("]


@settings(max_examples=300)
@given(sample=st.sampled_from(SAMPLES), data=st.data())
def test_mutated_input_never_raises_anything_but_hoa_syntax_errors(sample, data):
    text = sample
    for _ in range(data.draw(st.integers(1, 3))):
        i = data.draw(st.integers(0, len(text)))
        j = data.draw(st.integers(i, min(len(text), i + 6)))
        text = text[:i] + data.draw(st.sampled_from(NOISE + [""])) + text[j:]
    try:
        read_hoa_all(text)
    except HOASyntaxError as err:
        assert err.line >= 1 and err.column >= 1


def test_alphabet_of_result_matches_ap_order():
    aut = read_hoa(hoa('HOA: v1', 'States: 1', 'Start: 0', 'AP: 2 "z" "lane \\"left\\""', 'Acceptance: 0 t',
                       '--BODY--', 'State: 0', '[1&!0] 0', '--END--'))
    assert aut.alphabet == Alphabet(["z", 'lane "left"'])
    assert aut.accepts([], [{'lane "left"'}]) and not aut.accepts([], [{"z", 'lane "left"'}])
