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
"""

from __future__ import annotations

import sys
from collections.abc import Iterator
from pathlib import Path
from typing import BinaryIO

from ..errors import InputError

BOM = "\ufeff"
MAX_LINE = 1 << 20  # bytes; a trace letter or a formula is far shorter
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


def read_text(path: str | Path, what: str = "the file") -> str:
    """The whole text of the file at ``path`` (``"-"``: standard input)."""
    source = "<stdin>" if str(path) == "-" else str(path)
    if str(path) == "-":
        return decode(_stdin().read(), source)
    try:
        data = Path(path).read_bytes()
    except OSError as err:
        raise InputError(f"cannot read {what}: {err.strerror or err}", source) from None
    return decode(data, source)


def read_lines(path: str | Path, what: str = "the file") -> Iterator[tuple[int, str]]:
    """``(line number, text)`` of each line of ``path`` (``"-"``: standard input),
    without its line end (``\\n`` or ``\\r\\n``)."""
    source = "<stdin>" if str(path) == "-" else str(path)
    for number, raw in read_raw_lines(path, what):
        yield number, decode(raw, source, number).rstrip("\r")  # line 1: BOM dropped


def read_raw_lines(path: str | Path, what: str = "the file") -> Iterator[tuple[int, bytes]]:
    """``(line number, bytes)`` of each line of ``path`` (``"-"``: standard input),
    without its ``\\n``, undecoded: for callers that decode only the lines they have
    not seen before (with :func:`decode`, passing the line number)."""
    if str(path) == "-":
        yield from _split(_stdin(), "<stdin>")
        return
    try:
        stream = open(path, "rb")  # noqa: SIM115 (closed below, after the last line)
    except OSError as err:
        raise InputError(f"cannot read {what}: {err.strerror or err}", str(path)) from None
    with stream:
        yield from _split(stream, str(path))


def _split(stream: BinaryIO, source: str) -> Iterator[tuple[int, bytes]]:
    number, rest = 0, b""
    while True:
        try:
            block = stream.read(BLOCK)
        except OSError as err:
            raise InputError(f"cannot read: {err.strerror or err}", source, number + 1) from None
        if not block:
            break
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
