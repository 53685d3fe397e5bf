"""Cuts a TCP byte stream into lines and enforces the line limit (PROTOCOL.md sections 1 and 12).

A twin of the C++ ``arena::protocol::LineFramer``: lines end in "\\n" (a preceding "\\r" is dropped), empty lines
are ignored, and a line over the limit becomes one LINE_TOO_LONG event; its tail is discarded up to the next "\\n".
"""
from __future__ import annotations

from collections import deque
from typing import Deque, Optional, Tuple

from .messages import MAX_LINE_BYTES

LINE = "line"
TOO_LONG = "line_too_long"


class LineFramer:
    """Feed bytes in, pop ``(LINE, bytes)`` or ``(TOO_LONG, b"")`` events out, in stream order."""

    def __init__(self, max_line_bytes: int = MAX_LINE_BYTES):
        self.max_line_bytes = max_line_bytes
        self.lines_too_long = 0
        self._partial = bytearray()
        self._discarding = False
        self._events: Deque[Tuple[str, bytes]] = deque()

    def feed(self, data: bytes) -> None:
        """Appends received bytes; complete lines become events."""
        data = bytes(data)
        limit = self.max_line_bytes
        pos, n = 0, len(data)
        while pos < n:
            newline = data.find(b"\n", pos)
            # the tail of an over-long line is dropped up to and including its "\n"
            if self._discarding:
                if newline < 0:
                    return
                pos = newline + 1
                self._discarding = False
                continue
            # no "\n" yet: keep the bytes unless the line is already certain to be too long (a partial line of
            # max + 1 bytes may still end in "\r\n", so it is kept if its last byte is "\r")
            if newline < 0:
                total = len(self._partial) + n - pos
                if total > limit + 1 or (total == limit + 1 and data[n - 1] != 0x0D):
                    self._partial.clear()
                    self._discarding = True
                    self._too_long()
                    return
                self._partial += data[pos:]
                return
            # a complete line: the buffered part and this chunk up to the "\n"
            head = data[pos:newline]
            pos = newline + 1
            if not self._partial:
                self._emit(head)
            elif len(self._partial) + len(head) > limit + 1:
                self._partial.clear()
                self._too_long()
            else:
                self._partial += head
                self._emit(bytes(self._partial))
                self._partial.clear()

    def _emit(self, line: bytes) -> None:
        # strip one "\r" of a "\r\n" terminator, then judge the length
        if line.endswith(b"\r"):
            line = line[:-1]
        if len(line) > self.max_line_bytes:
            self._too_long()
            return
        if not line:
            return
        self._events.append((LINE, bytes(line)))

    def _too_long(self) -> None:
        self.lines_too_long += 1
        self._events.append((TOO_LONG, b""))

    def pop(self) -> Optional[Tuple[str, bytes]]:
        """The oldest event, or None."""
        return self._events.popleft() if self._events else None

    def has_events(self) -> bool:
        """True when pop() would return an event."""
        return bool(self._events)

    def reset(self) -> None:
        """Forgets partial lines and pending events."""
        self._partial.clear()
        self._events.clear()
        self._discarding = False
