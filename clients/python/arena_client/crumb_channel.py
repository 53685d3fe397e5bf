"""The crumb channel (PROTOCOL.md sections 9 and 10): UDP broadcast datagrams between controller processes, and the
inbox that keeps lockstep runs exact (apply only what the server announced, in its order, fetching what UDP lost).

A twin of the C++ ``arena::client::CrumbChannel`` and ``CrumbInbox``: the same socket options, the same chunking
and datagram bytes, the same waiting (up to 50 ms for stragglers) and fetching.
"""
from __future__ import annotations

import select
import socket
import time
from dataclasses import dataclass
from typing import Dict, List, Sequence, Set

from . import codec
from .client import Client
from .errors import ClientError, DecodeError
from .messages import MAX_UNSIGNED_DATAGRAM_BYTES, Crumb, CrumbDatagram, DatagramId, Sensor


@dataclass
class CrumbStats:
    """Counters of one channel."""

    datagrams_sent: int = 0
    crumbs_sent: int = 0
    datagrams_received: int = 0
    crumbs_received: int = 0
    malformed: int = 0  # too long, not JSON, another type or version, bad fields: dropped
    foreign: int = 0  # datagrams of another run: ignored
    fetched: int = 0  # datagrams that came by TCP (fetch) instead
    unauthenticated: int = 0  # payloads without a valid mac under the run's crumb key: dropped
    disputed: int = 0  # ids received with two different copies: the server's copy is fetched
    held_dropped: int = 0  # unannounced datagrams dropped to stay under MAX_HELD_DATAGRAMS


MAX_HELD_DATAGRAMS = 4096
"""Received datagrams an inbox holds at most before they are announced; beyond it the smallest id is dropped."""


class CrumbChannel:
    """Sends crumb lists as broadcast datagrams and receives everyone's (the sender's own included).

    Binds 0.0.0.0:`port` with SO_REUSEADDR and SO_BROADCAST (so every controller on the host shares the port) and
    sends to `broadcast_address`:`port`, signing with `crumb_key` (welcome's); datagrams without a valid mac are
    dropped and those whose run is not `run` ignored.  Raises ClientError when the key is not 64 hex digits or
    the port cannot be bound.
    """

    def __init__(self, port: int, broadcast_address: str, run: str, crumb_key: str):
        if not codec.is_crumb_key(crumb_key):
            raise ClientError(None, "crumb channel: the crumb key is not 64 hex digits (a server older than 1.1?)")
        self.port = port
        self.address = broadcast_address
        self.run = run
        self.crumb_key = crumb_key
        self.stats = CrumbStats()
        self._next_seq: Dict[int, int] = {}  # per sender: ids do not depend on which robots share a process
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            self._sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            self._sock.setsockopt(socket.SOL_SOCKET, socket.SO_BROADCAST, 1)
            self._sock.bind(("0.0.0.0", port))
        except OSError as e:
            self._sock.close()
            raise ClientError(None, f"crumb channel: cannot bind UDP port {port}: {e.strerror or e}") from None
        self._sock.setblocking(False)

    @classmethod
    def for_client(cls, client: Client) -> "CrumbChannel":
        """The channel the server's hello names, signed with the key from its welcome."""
        return cls(client.hello.crumb_port, client.hello.crumb_address, client.hello.run, client.welcome.crumb_key)

    def next_seq(self, sender: int) -> int:
        """The seq the next datagram of `sender` will carry."""
        return self._next_seq.get(sender, 0)

    def broadcast(self, sender: int, crumbs: Sequence[Crumb]) -> List[CrumbDatagram]:
        """Broadcasts a crumb list, chunked into datagrams of at most 1400 bytes; returns the datagrams sent
        (attach them to the demand in lockstep).  An empty list sends nothing."""
        seq = self._next_seq.get(sender, 0)
        datagrams = codec.chunk_crumbs(self.run, sender, seq, list(crumbs), MAX_UNSIGNED_DATAGRAM_BYTES)
        self._next_seq[sender] = (seq + len(datagrams)) & 0xFFFFFFFF
        for d in datagrams:
            data = codec.sign_datagram(codec.encode_datagram(d), self.crumb_key)
            # a lost datagram is no error: lockstep runs fetch it, realtime runs live with it
            try:
                self._sock.sendto(data, (self.address, self.port))
            except OSError:
                pass
            self.stats.datagrams_sent += 1
            self.stats.crumbs_sent += len(d.crumbs)
        return datagrams

    def drain(self) -> List[CrumbDatagram]:
        """Every valid datagram of this run received so far and not yet taken (never blocks)."""
        out: List[CrumbDatagram] = []
        while True:
            try:
                data = self._sock.recv(65536)
            except (BlockingIOError, InterruptedError):
                break
            except OSError:
                break
            signed = codec.verify_datagram(data, self.crumb_key)
            if signed is None:
                self.stats.unauthenticated += 1
                continue
            try:
                d = codec.decode_datagram(signed)
            except DecodeError:
                self.stats.malformed += 1
                continue
            if d.run != self.run:
                self.stats.foreign += 1
                continue
            self.stats.datagrams_received += 1
            self.stats.crumbs_received += len(d.crumbs)
            out.append(d)
        return out

    def wait(self, timeout_s: float) -> bool:
        """Waits up to `timeout_s` for a datagram to be readable."""
        ready, _, _ = select.select([self._sock], [], [], max(0.0, timeout_s))
        return bool(ready)

    def fileno(self) -> int:
        return self._sock.fileno()

    def close(self) -> None:
        self._sock.close()

    def __enter__(self) -> "CrumbChannel":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


class CrumbInbox:
    """Hands a controller the datagrams to apply at each tick.

    Realtime: whatever has arrived (in (sender, seq) order).  Lockstep: exactly the datagrams in the sensor
    message's ``crumbs_due``, in that order, waiting up to `straggler_wait_s` (50 ms) for late ones and fetching
    the rest from the server.  One inbox per process: the sensor messages of one tick (several robots) all get
    that tick's datagrams.  Unlike the C++ inbox it also remembers what it applied, so a datagram announced
    or received again is not applied twice (the C++ one re-fetches and re-applies it, and has undefined
    behaviour when ``crumbs_due`` names an id twice); with a well-behaved server the two behave the same.
    """

    def __init__(self, channel: CrumbChannel, client: Client, straggler_wait_s: float = 0.05,
                 max_held: int = MAX_HELD_DATAGRAMS):
        self.channel = channel
        self.client = client
        self.straggler_wait_s = straggler_wait_s
        self.max_held = max_held
        self._held: Dict[DatagramId, CrumbDatagram] = {}
        self._disputed: Set[DatagramId] = set()  # lockstep: held, but a different copy came too
        self._last_tick = -1
        self._last: List[CrumbDatagram] = []
        self._applied: Set[DatagramId] = set()

    def _absorb(self) -> None:
        for d in self.channel.drain():
            if d.id in self._applied:
                continue
            held = self._held.get(d.id)
            if held is not None:
                # two versions of one id: only the owner's copy, which the server holds, may win
                if held != d and d.id not in self._disputed:
                    self._disputed.add(d.id)
                    self.channel.stats.disputed += 1
                continue
            if len(self._held) >= self.max_held:
                smallest = min(self._held)
                del self._held[smallest]
                self._disputed.discard(smallest)
                self.channel.stats.held_dropped += 1
            self._held[d.id] = d

    def collect(self, sensor: Sensor) -> List[CrumbDatagram]:
        """The datagrams to apply before handling this sensor message.

        Raises ClientError when an announced datagram neither arrived nor could be fetched.
        """
        if sensor.tick == self._last_tick:
            return self._last
        self._last_tick = sensor.tick
        self._last = []
        self._absorb()
        if not self.client.lockstep:
            # realtime: apply on arrival
            self._last = [self._held[k] for k in sorted(self._held)]
            self._applied.update(self._held)
            self._held.clear()
            self._disputed.clear()
            return self._last
        # lockstep: exactly the announced datagrams, in the announced order; one already applied (announced
        # twice) is a duplicate and is dropped (PROTOCOL.md section 9)
        due: List[DatagramId] = []
        for i in sensor.crumbs_due or []:
            i = (i[0], i[1])
            if i not in self._applied and i not in due:
                due.append(i)

        def missing() -> List[DatagramId]:
            return [i for i in due if i not in self._held or i in self._disputed]

        # loopback UDP is fast: wait a little for stragglers before asking the server
        give_up = time.monotonic() + self.straggler_wait_s
        while missing() and time.monotonic() < give_up:
            self.channel.wait(0.005)
            self._absorb()
        # a reply holds what fits in one line: ask again while it brings something
        lost = missing()
        while lost:
            got = self.client.fetch(lost)
            if not got:
                raise ClientError(None, "crumb datagrams announced but neither received nor fetchable")
            for d in got:
                self.channel.stats.fetched += 1
                self.channel.stats.datagrams_received += 1
                self.channel.stats.crumbs_received += len(d.crumbs)
                self._disputed.discard(d.id)
                self._held[d.id] = d
            lost = missing()
        self._last = [self._held.pop(i) for i in due]
        self._applied.update(due)
        self._disputed.difference_update(due)
        return self._last
