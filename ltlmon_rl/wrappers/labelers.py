"""Labelers: from environment state to the truth of atomic propositions.

A labeler is called after ``reset`` and after every ``step`` with the
environment (the outermost wrapper it was given) and returns a mapping
proposition → bool.  Three kinds:

* :class:`SelfLabeler`: the environment labels itself (it, or one of its
  wrappers, has ``propositions`` and ``labels()``; the built-in Zones and
  driving environments do);
* :class:`FunctionLabeler`: any callable ``fn(env) -> mapping``, with the
  propositions it provides declared up front;
* any object with a ``propositions`` attribute and ``__call__(env)``.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from typing import Any, Protocol, runtime_checkable


@runtime_checkable
class Labeler(Protocol):
    """Maps an environment to the truth values of its propositions."""

    propositions: tuple[str, ...]

    def __call__(self, env: Any) -> Mapping[str, bool]: ...


class FunctionLabeler:
    """Wrap a plain function ``fn(env) -> mapping`` that provides ``propositions``."""

    def __init__(self, fn: Callable[[Any], Mapping[str, bool]], propositions: Iterable[str]):
        self.fn = fn
        self.propositions = tuple(propositions)

    def __call__(self, env: Any) -> Mapping[str, bool]:
        return self.fn(env)

    def __repr__(self) -> str:
        return f"FunctionLabeler({getattr(self.fn, '__name__', self.fn)!r}, {list(self.propositions)})"


class SelfLabeler:
    """Use the ``labels()`` method of the first object in the wrapper chain that has one."""

    def __init__(self, env: Any):
        source = find_self_labelling(env)
        if source is None:
            raise TypeError(f"{type(env).__name__} does not label itself (no 'propositions' and 'labels()' "
                            "anywhere in its wrapper chain); pass a labeler")
        self.source = source
        self.propositions = tuple(source.propositions)

    def __call__(self, env: Any) -> Mapping[str, bool]:
        return self.source.labels()


def find_self_labelling(env: Any) -> Any | None:
    """The outermost object in ``env``'s wrapper chain with ``propositions`` and ``labels``."""
    seen = set()
    node = env
    while node is not None and id(node) not in seen:
        seen.add(id(node))
        if callable(getattr(type(node), "labels", None)) and hasattr(node, "propositions"):
            return node
        node = getattr(node, "env", None)
    return None


def make_labeler(env: Any, labeler: Labeler | Callable | None, propositions: Iterable[str] | None = None) -> Labeler:
    """The labeler to use for ``env``: ``None`` means the env labels itself; a
    plain callable needs ``propositions`` (or a ``propositions`` attribute)."""
    if labeler is None:
        return SelfLabeler(env)
    if isinstance(labeler, Labeler):
        return labeler
    if callable(labeler):
        props = propositions if propositions is not None else getattr(labeler, "propositions", None)
        if props is None:
            raise TypeError("a labeler function must declare the propositions it provides: "
                            "pass propositions=[...] or wrap it in FunctionLabeler(fn, propositions)")
        return FunctionLabeler(labeler, props)
    raise TypeError(f"a labeler must be callable, not {type(labeler).__name__}")
