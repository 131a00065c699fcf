"""Letters at run time: what monitors read.

A letter is an int bitmask over an ordered tuple of atoms (bit ``i`` is atom
``i``), a set (any iterable) of the true atoms, or a mapping atom → bool.
:class:`LetterEncoder` turns the last two into the first;
:func:`project_letters` maps bitmasks over one atom order onto a sub-order
(a bank's or a cost model's atoms onto one monitor's).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from operator import itemgetter
from typing import Union

from ..errors import LetterError, did_you_mean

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

    A letter may name only ``atoms`` and the names in ``ignored`` (atoms that
    are known but that no monitor reads, such as a spec's declared but unused
    propositions or a labeler's other outputs); any other name is an unknown
    atom, a :class:`LetterError` with a close-match hint, so that a typo never
    silently reads as false.  ``allow_unknown``: ignore every name that is not
    among ``atoms`` instead.  ``missing_as_false``: a mapping that lacks some
    atoms treats them as false instead of failing.
    """

    def __init__(self, atoms: Sequence[str], allow_unknown: bool = False, missing_as_false: bool = False,
                 ignored: Iterable[str] = ()):
        self.atoms = tuple(atoms)
        self.bit = {a: 1 << i for i, a in enumerate(self.atoms)}
        self.num_letters = 1 << len(self.atoms)
        self.allow_unknown = allow_unknown
        self.missing_as_false = missing_as_false
        self.known = frozenset(self.atoms) | frozenset(ignored)
        # The dict hot path (also Monitor.step's): ``values_of(d)``, our atoms' values
        # in one C call, and ``known_codes``, the bitmask of each tuple of values seen
        # (labels are mostly bools: a few tuples; at most 4096 kept).
        n = len(self.atoms)
        self.values_of = itemgetter(*self.atoms) if n > 1 else (
            (lambda d, a=self.atoms[0]: (d[a],)) if n == 1 else (lambda d: ()))
        self.known_codes: dict[tuple, int] = {}

    def encode(self, letter: Letter) -> int:
        """The bitmask of ``letter``; raises :class:`LetterError` on bad input."""
        if type(letter) is dict:
            try:
                code = self.known_codes.get(self.values_of(letter))
            except (KeyError, TypeError):  # a missing atom, unhashable values: the full path
                code = None
            if code is not None and (len(letter) == len(self.atoms) or self.allow_unknown
                                     or self.known.issuperset(letter)):
                return code
            return self._encode_dict(letter)
        if isinstance(letter, bool):
            raise LetterError(f"a letter cannot be a bool ({letter!r}); use a set, mapping or int bitmask")
        if isinstance(letter, int):
            if not 0 <= letter < self.num_letters:
                raise LetterError(f"letter bitmask {letter} out of range for {len(self.atoms)} atoms "
                                  f"{list(self.atoms)}")
            return letter
        if isinstance(letter, Mapping):
            return self.encode(dict(letter))
        return self._encode_atoms(letter)

    def _encode_dict(self, letter: dict) -> int:
        """:meth:`encode` of a dict, checked, and its bitmask remembered for its values."""
        bit = self.bit
        value = 0
        try:  # look up our atoms only, then check the other keys
            for name, b in bit.items():
                if letter[name]:
                    value |= b
        except KeyError:
            if not self.allow_unknown and not self.known.issuperset(letter):
                self._unknown(letter)  # a typo is the likelier cause of a missing atom
            if not self.missing_as_false:
                missing = [a for a in self.atoms if a not in letter]
                raise LetterError(f"missing atoms {missing} in letter {letter!r} "
                                  "(pass missing_as_false=True to treat them as false)") from None
            value = sum(b for name, b in bit.items() if letter.get(name))
        else:
            self._remember(letter, value)
            if len(letter) == len(bit):  # every atom found and nothing else
                return value
        if not self.allow_unknown and not self.known.issuperset(letter):
            self._unknown(letter)
        return value

    def _remember(self, letter: dict, value: int) -> None:
        if len(self.known_codes) < 4096:
            try:
                self.known_codes[self.values_of(letter)] = value
            except TypeError:  # unhashable values: not remembered
                pass

    def _encode_atoms(self, letter) -> int:
        """:meth:`encode` of an iterable of true atoms."""
        bit = self.bit
        value = 0
        if isinstance(letter, str):
            raise LetterError(f"a letter is a set of true atoms, not the string {letter!r}")
        try:
            items = list(letter)
        except TypeError:
            raise LetterError(f"cannot read {letter!r} as a letter: expected an int bitmask, "
                              "a set of true atoms or a mapping atom -> bool") from None
        for name in items:
            if not isinstance(name, str):
                raise LetterError(f"an atom is a name (a string), not {name!r}")
            b = bit.get(name)
            if b is None:
                if not self.allow_unknown and name not in self.known:
                    self._unknown(items)
                continue
            value |= b
        return value

    def _unknown(self, names: Iterable) -> None:
        """Raise the error for the names of ``names`` that are not known atoms."""
        unknown = sorted({str(n) for n in names if n not in self.known})
        known = sorted(self.known)
        what = f"unknown atom {unknown[0]!r}" if len(unknown) == 1 else f"unknown atoms {unknown}"
        raise LetterError(f"{what}{did_you_mean(unknown[0], known)}; the atoms are {known}")
