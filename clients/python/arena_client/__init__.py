"""arena_client: drive robots of the Arena simulator from Python (wire protocol 1.0, protocol/PROTOCOL.md).

Standard library only.  The pieces:

- :class:`Client` connects, does the handshake (hello / join / welcome), reads typed :class:`Sensor` messages,
  sends demands, reports, fetches and bye; errors from the server raise :class:`ClientError` carrying the
  protocol :class:`ErrorCode`.
- :class:`CrumbChannel` broadcasts and receives crumb datagrams over UDP; :class:`CrumbInbox` hands a controller
  exactly the datagrams to apply at each tick (lockstep exactness, PROTOCOL.md section 10).
- :mod:`arena_client.codec` encodes and decodes every message; :mod:`arena_client.messages` holds the dataclasses.
- :class:`Rng` is the C++ ``arena::Rng`` bit for bit; :mod:`arena_client.controllers` holds the paper's
  controllers (``python -m arena_client.controllers --type ant --server HOST:PORT``).
"""
from .client import Client, ServerAddress, parse_address
from .codec import (chunk_crumbs, decode_client, decode_datagram, decode_server, encode, encode_datagram)
from .crumb_channel import CrumbChannel, CrumbInbox, CrumbStats
from .errors import ArenaError, ClientError, DecodeError, ErrorCode
from .messages import (MAX_DATAGRAM_BYTES, MAX_LINE_BYTES, VERSION, Bye, Crumb, CrumbDatagram, DatagramId,
                       Datagrams, Demand, End, Error, Fetch, Hello, Join, Report, Sensor, Welcome)
from .rng import Rng

__version__ = "1.0.0"

__all__ = ["Client", "ServerAddress", "parse_address", "chunk_crumbs", "decode_client", "decode_datagram",
           "decode_server", "encode", "encode_datagram", "CrumbChannel", "CrumbInbox", "CrumbStats", "ArenaError",
           "ClientError", "DecodeError", "ErrorCode", "MAX_DATAGRAM_BYTES", "MAX_LINE_BYTES", "VERSION", "Bye",
           "Crumb", "CrumbDatagram", "DatagramId", "Datagrams", "Demand", "End", "Error", "Fetch", "Hello", "Join",
           "Report", "Sensor", "Welcome", "Rng"]
