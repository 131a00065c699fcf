"""Hypothesis strategies for formulas and lasso words, shared by the tests."""

from __future__ import annotations

from hypothesis import strategies as st

from ltlmon.logic import formula as fm

ATOM_POOL = ("p0", "p1", "p2", "p3")

UNARY = (fm.Not, fm.X, fm.F, fm.G)
BINARY = (fm.And, fm.Or, fm.Xor, fm.Implies, fm.Equiv, fm.U, fm.R, fm.W, fm.M)


def formulas(atoms: tuple[str, ...] = ATOM_POOL, max_size: int = 15) -> st.SearchStrategy[fm.Formula]:
    """Random formulas over ``atoms`` using every operator, of size at most ``max_size``."""
    # Atoms are drawn twice as often as constants.
    atom_leaves = st.sampled_from([fm.Atom(a) for a in atoms])
    leaves = st.one_of(atom_leaves, atom_leaves, st.sampled_from([fm.TRUE, fm.FALSE]))

    def extend(children: st.SearchStrategy[fm.Formula]) -> st.SearchStrategy[fm.Formula]:
        unary = st.tuples(st.sampled_from(UNARY), children).map(lambda t: t[0](t[1]))
        binary = st.tuples(st.sampled_from(BINARY), children, children).map(lambda t: t[0](t[1], t[2]))
        return st.one_of(unary, binary)

    return st.recursive(leaves, extend, max_leaves=8).filter(lambda f: f.size <= max_size)


@st.composite
def formula_with_atoms(draw, max_size: int = 15) -> fm.Formula:
    """A formula over 1 to 4 atoms."""
    k = draw(st.integers(1, 4))
    return draw(formulas(ATOM_POOL[:k], max_size))


def letters(atoms: tuple[str, ...] = ATOM_POOL) -> st.SearchStrategy[frozenset[str]]:
    return st.frozensets(st.sampled_from(atoms))


def lassos(atoms: tuple[str, ...] = ATOM_POOL, max_prefix: int = 4, max_loop: int = 4):
    """A lasso word (prefix, loop) over ``atoms``."""
    return st.tuples(st.lists(letters(atoms), max_size=max_prefix),
                     st.lists(letters(atoms), min_size=1, max_size=max_loop))


PAST_UNARY = (fm.Y, fm.Z, fm.O, fm.H)
PAST_BINARY = (fm.S, fm.T)


def past_formulas(atoms: tuple[str, ...] = ATOM_POOL, max_leaves: int = 5) -> st.SearchStrategy[fm.Formula]:
    """Pure-past formulas (Boolean operators and ``Y Z O H S T``) over ``atoms``."""
    leaves = st.sampled_from([fm.Atom(a) for a in atoms] + [fm.TRUE])

    def extend(children):
        unary = st.tuples(st.sampled_from(PAST_UNARY + (fm.Not,)), children).map(lambda t: t[0](t[1]))
        binary = st.tuples(st.sampled_from(PAST_BINARY + (fm.And, fm.Or, fm.Xor)), children,
                           children).map(lambda t: t[0](t[1], t[2]))
        return st.one_of(unary, binary)

    return st.recursive(leaves, extend, max_leaves=max_leaves)


def mixed_formulas(atoms: tuple[str, ...] = ATOM_POOL, max_size: int = 16) -> st.SearchStrategy[fm.Formula]:
    """Future formulas whose leaves are atoms and pure-past formulas: past and future
    mixed as far as ltlmon's constructions take them (no future under a past operator)."""
    leaves = st.one_of(st.sampled_from([fm.Atom(a) for a in atoms]), past_formulas(atoms, 3),
                       past_formulas(atoms, 3))

    def extend(children):
        unary = st.tuples(st.sampled_from(UNARY), children).map(lambda t: t[0](t[1]))
        binary = st.tuples(st.sampled_from(BINARY), children, children).map(lambda t: t[0](t[1], t[2]))
        return st.one_of(unary, binary)

    return st.recursive(leaves, extend, max_leaves=5).filter(lambda f: f.has_past and f.size <= max_size)


def seeded_formula(rnd, atoms: tuple[str, ...], unary, binary, depth: int, unary_share: float) -> fm.Formula:
    """A random formula drawn from ``rnd`` (a ``random.Random``), reproducible by its seed
    alone, for the oracle tests that run without hypothesis: below ``depth`` levels of
    ``unary`` (a share ``unary_share`` of the inner nodes) and ``binary`` operator
    constructors, leaves are the ``atoms`` (three times as likely as each constant)."""
    def draw(level: int) -> fm.Formula:
        if level == 0 or rnd.random() < 0.2:
            return rnd.choice([fm.Atom(a) for a in atoms] * 3 + [fm.TRUE, fm.FALSE])
        if rnd.random() < unary_share:
            return rnd.choice(unary)(draw(level - 1))
        return rnd.choice(binary)(draw(level - 1), draw(level - 1))
    return draw(depth)
