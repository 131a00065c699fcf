"""Letters at run time: what monitors read.

A letter is an int bitmask over an ordered tuple of atoms (bit ``i`` is atom
``i``), a set (any iterable) of the true atoms, or a mapping atom → bool.
:class:`LetterEncoder` turns the last two into the first;
:func:`project_letters` maps bitmasks over one atom order onto a sub-order
(a bank's or a cost model's atoms onto one monitor's).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Union

from ..errors import LetterError

Letter = Union[int, Iterable[str], Mapping[str, bool]]


def project_letters(letters, positions: Sequence[int]):
    """Bit ``i`` of the result is bit ``positions[i]`` of ``letters``.

    ``letters`` is an int or a numpy integer array (then so is the result, of
    the same dtype): one helper for the pure-Python and the numpy paths.
    """
    local = letters & 0
    for i, g in enumerate(positions):
        local |= ((letters >> g) & 1) << i
    return local


class LetterEncoder:
    """Turns letters into bitmasks over a fixed atom order.

    ``allow_unknown``: ignore names that are not among ``atoms`` (for example
    when one labelling feeds several monitors).  ``missing_as_false``: a
    mapping that lacks some atoms treats them as false instead of failing.
    """

    def __init__(self, atoms: Sequence[str], allow_unknown: bool = False, missing_as_false: bool = False):
        self.atoms = tuple(atoms)
        self.bit = {a: 1 << i for i, a in enumerate(self.atoms)}
        self.num_letters = 1 << len(self.atoms)
        self.allow_unknown = allow_unknown
        self.missing_as_false = missing_as_false

    def encode(self, letter: Letter) -> int:
        """The bitmask of ``letter``; raises :class:`LetterError` on bad input."""
        if isinstance(letter, bool):
            raise LetterError(f"a letter cannot be a bool ({letter!r}); use a set, mapping or int bitmask")
        if isinstance(letter, int):
            if not 0 <= letter < self.num_letters:
                raise LetterError(f"letter bitmask {letter} out of range for {len(self.atoms)} atoms "
                                  f"{list(self.atoms)}")
            return letter
        bit = self.bit
        value = 0
        if isinstance(letter, dict) and self.allow_unknown:
            # hot path (one labelling feeding several monitors): look up our atoms only
            try:
                for name, b in bit.items():
                    if letter[name]:
                        value |= b
                return value
            except KeyError:
                if not self.missing_as_false:
                    missing = [a for a in self.atoms if a not in letter]
                    raise LetterError(f"missing atoms {missing} in letter {letter!r} "
                                      "(pass missing_as_false=True to treat them as false)") from None
                return sum(b for name, b in bit.items() if letter.get(name))
        if isinstance(letter, Mapping):
            unknown = [] if self.allow_unknown else [k for k in letter if k not in bit]
            if unknown:
                raise LetterError(f"unknown atoms {sorted(map(str, unknown))}; this monitor's atoms are "
                                  f"{list(self.atoms)}")
            missing = [] if self.missing_as_false else [a for a in self.atoms if a not in letter]
            if missing:
                raise LetterError(f"missing atoms {missing} in letter {dict(letter)!r} "
                                  "(pass missing_as_false=True to treat them as false)")
            for name, truth in letter.items():
                if truth and name in bit:
                    value |= bit[name]
            return value
        if isinstance(letter, str):
            raise LetterError(f"a letter is a set of true atoms, not the string {letter!r}")
        try:
            items = list(letter)
        except TypeError:
            raise LetterError(f"cannot read {letter!r} as a letter: expected an int bitmask, "
                              "a set of true atoms or a mapping atom -> bool") from None
        for name in items:
            b = bit.get(name)
            if b is None:
                if not self.allow_unknown:
                    raise LetterError(f"unknown atom {name!r}; this monitor's atoms are {list(self.atoms)}")
                continue
            value |= b
        return value
