"""Layer 2, automata: the alphabet and its guards (BDDs, through the dd package), and
the ω-automaton type every construction returns.  Needs only :mod:`ltlmon.logic`
(to print guards)."""
