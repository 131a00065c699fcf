"""Checks on deterministic machines shared by the monitor tests."""

from collections import deque


def verdict(m, q):
    """The LTL3 verdict of state ``q``: the output of a plain monitor."""
    return m.verdicts[q]


def distinguishable(m, p, q, output=verdict):
    """Is there a word (maybe empty) after which ``output`` differs between states p and q
    of the complete deterministic machine ``m``?"""
    seen = {(p, q)}
    todo = deque([(p, q)])
    while todo:
        a, b = todo.popleft()
        if output(m, a) != output(m, b):
            return True
        for x in range(m.alphabet.num_letters):
            pair = (m.successor(a, x), m.successor(b, x))
            if pair not in seen:
                seen.add(pair)
                todo.append(pair)
    return False
