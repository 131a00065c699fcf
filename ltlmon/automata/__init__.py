"""Layer 2, automata: the alphabet and its guards (exact truth tables), and
the ω-automaton type every construction returns.  Needs only :mod:`ltlmon.logic`
(to print guards)."""
