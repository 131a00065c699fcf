"""Reading text input: UTF-8, with or without a byte-order mark.

The one place for the rules every input ltlmon reads follows (spec files,
traces, formula files, HOA): the bytes must be UTF-8; a UTF-8 byte-order
mark at the start (which some Windows editors write) is dropped; a file
that cannot be read or decoded is an :class:`~ltlmon.errors.InputError`
naming the file and the line and column of the first bad byte, never a
``UnicodeDecodeError``.  ``"-"`` names standard input.

:func:`read_lines` and :func:`read_raw_lines` read a block at a time, so a
trace of any length is read in constant memory; a line longer than
:data:`MAX_LINE` bytes is an error rather than an unbounded allocation.
:func:`read_text` reads a whole file (a spec, a config) of at most
:data:`MAX_FILE` bytes: a larger one (``/dev/zero``) is an error naming the
file and the line it reached, after reading no more than that.
"""

from __future__ import annotations

import sys
from collections.abc import Iterator
from pathlib import Path
from typing import BinaryIO

from ..errors import InputError

BOM = "\ufeff"
MAX_LINE = 1 << 20  # bytes; a trace letter or a formula is far shorter
MAX_FILE = 1 << 20  # bytes of a file read whole (specs, formula files, configs); shipped ones have a few KB
BLOCK = 1 << 16  # bytes read at a time


def strip_bom(text: str) -> str:
    """``text`` without a leading byte-order mark."""
    return text[1:] if text.startswith(BOM) else text


def decode(data: bytes, source: str, first_line: int = 1) -> str:
    """``data`` as UTF-8 text without a leading BOM; ``first_line`` is the line
    number of its first byte (for messages)."""
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as err:
        line = first_line + data.count(b"\n", 0, err.start)
        column = err.start - (data.rfind(b"\n", 0, err.start) + 1) + 1
        raise InputError(f"not UTF-8: byte 0x{data[err.start]:02x} at column {column} cannot be decoded "
                         "(save the file as UTF-8)", source, line, column) from None
    return strip_bom(text) if first_line == 1 else text


def read_text(path: str | Path, what: str = "the file", limit: int = MAX_FILE) -> str:
    """The whole text of the file at ``path`` (``"-"``: standard input), at most ``limit``
    bytes (:data:`MAX_FILE`): more is an :class:`InputError` naming the line it reached."""
    source = "<stdin>" if str(path) == "-" else str(path)
    if str(path) == "-":
        data = _read_at_most(_stdin(), limit + 1)
    else:
        try:
            with open(path, "rb") as stream:
                data = _read_at_most(stream, limit + 1)
        except OSError as err:
            raise InputError(f"cannot read {what}: {err.strerror or err}", source) from None
    if len(data) > limit:
        line = data.count(b"\n", 0, limit) + 1
        raise InputError(f"{what} is larger than {limit} bytes (the most ltlmon reads of it)", source, line)
    return decode(data, source)


def _read_at_most(stream: BinaryIO, size: int) -> bytes:
    """Up to ``size`` bytes of ``stream``, a block at a time (a pipe returns less per read)."""
    chunks, total = [], 0
    while total < size:
        block = stream.read(min(BLOCK, size - total))
        if not block:
            break
        chunks.append(block)
        total += len(block)
    return b"".join(chunks)


def read_lines(path: str | Path, what: str = "the file", limit: int | None = None) -> Iterator[tuple[int, str]]:
    """``(line number, text)`` of each line of ``path`` (``"-"``: standard input),
    without its line end (``\\n`` or ``\\r\\n``); at most ``limit`` bytes in all (None: any)."""
    source = "<stdin>" if str(path) == "-" else str(path)
    for number, raw in read_raw_lines(path, what, limit):
        yield number, decode(raw, source, number).rstrip("\r")  # line 1: BOM dropped


def read_raw_lines(path: str | Path, what: str = "the file",
                   limit: int | None = None) -> Iterator[tuple[int, bytes]]:
    """``(line number, bytes)`` of each line of ``path`` (``"-"``: standard input),
    without its ``\\n``, undecoded: for callers that decode only the lines they have
    not seen before (with :func:`decode`, passing the line number).  ``limit``: the most
    bytes read in all (None: any, for a trace read in constant memory); past it, an
    :class:`InputError` naming the line."""
    if str(path) == "-":
        yield from _split(_stdin(), "<stdin>", what, limit)
        return
    try:
        stream = open(path, "rb")  # noqa: SIM115 (closed below, after the last line)
    except OSError as err:
        raise InputError(f"cannot read {what}: {err.strerror or err}", str(path)) from None
    with stream:
        yield from _split(stream, str(path), what, limit)


def _split(stream: BinaryIO, source: str, what: str = "the file",
           limit: int | None = None) -> Iterator[tuple[int, bytes]]:
    number, rest, total = 0, b"", 0
    while True:
        try:
            block = stream.read(BLOCK)
        except OSError as err:
            raise InputError(f"cannot read: {err.strerror or err}", source, number + 1) from None
        if not block:
            break
        total += len(block)
        if limit is not None and total > limit:
            block = block[:len(block) - (total - limit)]   # the lines within the limit, then the error
            lines = (rest + block).split(b"\n")
            raise InputError(f"{what} is larger than {limit} bytes (the most ltlmon reads of it)", source,
                             number + len(lines))
        lines = (rest + block).split(b"\n")
        rest = lines.pop()
        if len(rest) > MAX_LINE:
            raise InputError(f"line longer than {MAX_LINE} bytes", source, number + len(lines) + 1)
        for number, line in enumerate(lines, number + 1):
            if len(line) > MAX_LINE:
                raise InputError(f"line longer than {MAX_LINE} bytes", source, number)
            yield number, line
    if rest:
        yield number + 1, rest


def _stdin() -> BinaryIO:
    # sys.stdin may be replaced by a text stream (tests, embedding): read its text as UTF-8 bytes then
    buffer = getattr(sys.stdin, "buffer", None)
    if buffer is not None:
        return buffer
    return _TextAsBytes(sys.stdin)


class _TextAsBytes:
    """A text stream read as UTF-8 bytes (only ``read``)."""

    def __init__(self, stream):
        self.stream = stream

    def read(self, size: int = -1) -> bytes:
        return self.stream.read(size).encode("utf-8", "surrogateescape")
