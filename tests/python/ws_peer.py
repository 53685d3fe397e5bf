"""A minimal WebSocket client (RFC 6455) over a plain socket, for the viewer tests.

Not a test module. Raw on purpose: the tests need a peer that can stop reading, send a binary
frame, or send an oversize message, which a full client library hides.
"""
from __future__ import annotations

import base64
import json
import os
import socket
import struct
from typing import Optional, Tuple


class WsPeer:
    def __init__(self, host: str, port: int, path: str = "/ws", recv_buffer: Optional[int] = None,
                 timeout_s: float = 10.0):
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        if recv_buffer is not None:  # a small window makes a viewer that stops reading fill up fast
            self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, recv_buffer)
        self.sock.settimeout(timeout_s)
        self.sock.connect((host, port))
        key = base64.b64encode(os.urandom(16)).decode()
        self.sock.sendall((f"GET {path} HTTP/1.1\r\nHost: {host}:{port}\r\nUpgrade: websocket\r\n"
                           f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n\r\n")
                          .encode())
        self.buffer = b""
        while b"\r\n\r\n" not in self.buffer:
            chunk = self.sock.recv(4096)
            if not chunk:
                raise ConnectionError("closed during the handshake")
            self.buffer += chunk
        head, self.buffer = self.buffer.split(b"\r\n\r\n", 1)
        self.status = int(head.split(b" ", 2)[1])

    def _read(self, n: int) -> bytes:
        while len(self.buffer) < n:
            chunk = self.sock.recv(65536)
            if not chunk:
                raise ConnectionError("closed")
            self.buffer += chunk
        out, self.buffer = self.buffer[:n], self.buffer[n:]
        return out

    def frame(self) -> Tuple[int, bytes]:
        """The next message or control frame from the server, fragments joined: (opcode, payload); 8 is close."""
        op, fin, payload = self._frame()
        while not fin:
            _, fin, more = self._frame()
            payload += more
        return op, payload

    def _frame(self) -> Tuple[int, bool, bytes]:
        b0, b1 = self._read(2)
        n = b1 & 0x7F
        if n == 126:
            n = struct.unpack(">H", self._read(2))[0]
        elif n == 127:
            n = struct.unpack(">Q", self._read(8))[0]
        return b0 & 0x0F, bool(b0 & 0x80), self._read(n)

    def message(self) -> dict:
        """The next text message as JSON (skips pings); raises ConnectionError on close."""
        while True:
            op, payload = self.frame()
            if op == 1:
                return json.loads(payload)
            if op == 8:
                code = struct.unpack(">H", payload[:2])[0] if len(payload) >= 2 else None
                raise ConnectionError(f"closed by the server with code {code}: {payload[2:].decode(errors='replace')}")
            if op == 9:
                self.send_raw(0xA, payload)

    def until_end(self):
        """Every message up to and including the run's `end`; stops early if the server closes."""
        while True:
            try:
                m = self.message()
            except ConnectionError:
                return
            yield m
            if m.get("type") == "end":
                return

    def next_of(self, kind: str) -> dict:
        while True:
            m = self.message()
            if m.get("type") == kind:
                return m

    def send_raw(self, opcode: int, payload: bytes) -> None:
        mask = os.urandom(4)
        header = bytes([0x80 | opcode])
        n = len(payload)
        if n < 126:
            header += bytes([0x80 | n])
        elif n < 65536:
            header += bytes([0x80 | 126]) + struct.pack(">H", n)
        else:
            header += bytes([0x80 | 127]) + struct.pack(">Q", n)
        masked = bytes(b ^ mask[i % 4] for i, b in enumerate(payload))
        self.sock.sendall(header + mask + masked)

    def send(self, obj) -> None:
        self.send_raw(1, (obj if isinstance(obj, str) else json.dumps(obj)).encode())

    def close_code(self) -> Optional[int]:
        """Reads until the server closes; returns the close code."""
        try:
            while True:
                op, payload = self.frame()
                if op == 8:
                    return struct.unpack(">H", payload[:2])[0] if len(payload) >= 2 else None
        except ConnectionError:
            return None

    def close(self) -> None:
        self.sock.close()
