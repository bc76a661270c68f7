"""A Server-Sent Events parser (the WHATWG "event stream interpretation"), standard library only.

``parse_lines(lines)`` turns an iterable of text lines into :class:`Event` objects; ``parse_stream(fp)``
reads a binary file-like object (an ``http.client.HTTPResponse``) line by line, so events arrive as soon
as the server flushes them. Comments (``: keep-alive``) are skipped; ``data`` lines are joined with "\\n";
a field's value loses one leading space; ``id`` containing NUL is ignored; ``retry`` must be all digits.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any, BinaryIO, Iterable, Iterator

__all__ = ["Event", "parse_lines", "parse_stream"]


@dataclass
class Event:
    """One dispatched event: ``event`` (type, "message" when absent), raw ``data``, last ``id``, ``retry`` ms."""

    event: str = "message"
    data: str = ""
    id: str | None = None
    retry: int | None = None
    _parsed: Any = field(default=None, repr=False, compare=False)

    @property
    def type(self) -> str:
        return self.event

    def json(self) -> Any:
        """``data`` parsed as JSON (the gmdem server always sends JSON objects); ValueError if it is not."""
        if self._parsed is None:
            self._parsed = json.loads(self.data)
        return self._parsed

    def json_or_none(self) -> Any:
        try:
            return self.json()
        except ValueError:
            return None


class _Parser:
    def __init__(self) -> None:
        self.last_id: str | None = None
        self.retry: int | None = None
        self._event = ""
        self._data: list[str] = []
        self._has_data = False

    def feed(self, line: str) -> Event | None:
        """Feed one line (without its terminator); returns an Event when a blank line dispatches one."""
        if line == "":
            return self._dispatch()
        if line.startswith(":"):
            return None
        name, sep, value = line.partition(":")
        if sep and value.startswith(" "):
            value = value[1:]
        if name == "event":
            self._event = value
        elif name == "data":
            self._data.append(value)
            self._has_data = True
        elif name == "id":
            if "\0" not in value:
                self.last_id = value
        elif name == "retry":
            if value.isdigit():
                self.retry = int(value)
        return None

    def _dispatch(self) -> Event | None:
        event, data, has = self._event, self._data, self._has_data
        self._event, self._data, self._has_data = "", [], False
        if not has:
            # The spec drops an event with an empty data buffer; gmdem never sends one.
            return None
        return Event(event=event or "message", data="\n".join(data), id=self.last_id, retry=self.retry)

    def finish(self) -> Event | None:
        # An incomplete event at end of stream is discarded, as the spec says.
        self._event, self._data, self._has_data = "", [], False
        return None


def _split_terminators(text: str) -> list[str]:
    # Lines end with CRLF, LF or CR.
    return text.replace("\r\n", "\n").replace("\r", "\n").split("\n")


def parse_lines(lines: Iterable[str]) -> Iterator[Event]:
    """Events from text lines (each with or without its line terminator)."""
    p = _Parser()
    for raw in lines:
        # A chunk may hold several lines; a terminator-less final piece is still one line.
        pieces = _split_terminators(raw)
        if len(pieces) > 1 and pieces[-1] == "":
            pieces.pop()
        for line in pieces:
            ev = p.feed(line)
            if ev is not None:
                yield ev
    p.finish()


def parse_text(text: str) -> list[Event]:
    """Every complete event in a whole stream's text."""
    p = _Parser()
    out = []
    for line in _split_terminators(text):
        ev = p.feed(line)
        if ev is not None:
            out.append(ev)
    return out


def parse_stream(fp: BinaryIO) -> Iterator[Event]:
    """Events from a binary stream, read line by line (UTF-8, a leading BOM ignored)."""
    p = _Parser()
    first = True
    while True:
        raw = fp.readline()
        if not raw:
            break
        line = raw.decode("utf-8", "replace")
        if first:
            first = False
            if line.startswith("\ufeff"):
                line = line[1:]
        if line.endswith("\n"):
            line = line[:-1]
        if line.endswith("\r"):
            line = line[:-1]
        # A lone CR in the middle also ends a line.
        for piece in line.split("\r"):
            ev = p.feed(piece)
            if ev is not None:
                yield ev
    p.finish()
