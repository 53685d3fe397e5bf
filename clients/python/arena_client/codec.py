"""Bytes in, messages out: the codec of the Arena wire protocol (PROTOCOL.md), a twin of the C++ ``arena::protocol``.

Decoders raise :class:`~arena_client.errors.DecodeError` whose ``code`` is a protocol error code and whose
message names the field (e.g. ``demand.crumbs[0].sender``).  Encoders write compact JSON in the C++ field order
with doubles in shortest round-trip form (the bytes may differ from the C++ encoder's; the decoded values do not).
"""
from __future__ import annotations

import hashlib
import hmac
import math

from typing import Any, Iterable, List, Optional, Sequence, Union

from . import _json as J
from .errors import DecodeError, ErrorCode
from .messages import (CRUMB_KEY_BYTES, DATAGRAM_VERSION, LASER_BEAMS, MAX_DATAGRAM_BYTES, MAX_LINE_BYTES,
                       REGION_COUNT, SONAR_BEAMS, VERSION, VERSION_MAJOR, Bye, ClientMessage, Crumb, CrumbDatagram, DatagramId, Datagrams, Demand,
                       End, Error, Fetch, Hello, Join, Report, Sensor, ServerMessage, Welcome, parse_version)

TextOrBytes = Union[str, bytes, bytearray, memoryview]

# --- encoding ---------------------------------------------------------------------------


def encode(message: Union[ServerMessage, ClientMessage]) -> str:
    """Encodes any message as one line, terminator ("\\n") included."""
    return J.dumps(message.to_wire()) + "\n"


def encode_datagram(datagram: CrumbDatagram) -> str:
    """Encodes a crumb datagram as compact JSON text without a terminator, crumb numbers as C++ writes them."""
    wire = datagram.to_wire()
    crumbs = wire.pop("crumbs")
    head = J.dumps(wire)[:-1]
    return head + ',"crumbs":[' + ",".join("[" + ",".join(_to_chars_text(v) for v in c) + "]" for c in crumbs) + "]}"


# Chunk boundaries are the sender's choice (PROTOCOL.md section 9), but the Python controllers are twins of
# the C++ ones (same seed, same datagrams and datagrams_sent), so crumb numbers are written as C++'s
# std::to_chars writes them (json.dumps writes 5.0 where C++ writes 5, which moves the chunk boundaries).
def _to_chars_text(value: float) -> str:
    """Formats a double like C++ ``std::to_chars(double)``: the fewest characters that round-trip, in fixed or
    scientific notation (at least two exponent digits), fixed on a tie, and among equally short forms the one
    closest to the value (so integral values print exactly); ``-0`` as
    ``"-0.0"`` and non-finite values as ``null`` (as the C++ writer does)."""
    if value != value or value in (math.inf, -math.inf):
        return "null"
    if value == 0.0:
        return "-0.0" if math.copysign(1.0, value) < 0 else "0"
    text = repr(float(value))
    sign = ""
    if text[0] == "-":
        sign, text = "-", text[1:]
    mantissa, _, exp_text = text.partition("e")
    exponent = int(exp_text) if exp_text else 0
    whole, _, fraction = mantissa.partition(".")
    if fraction == "0":
        fraction = ""
    digits = (whole + fraction).lstrip("0")
    power = exponent - len(fraction)  # value = int(digits) * 10**power
    stripped = digits.rstrip("0")
    power += len(digits) - len(stripped)
    digits = stripped
    n = len(digits)
    # scientific: d[.ddd]e+XX
    sci_exp = power + n - 1
    sci = digits[0] + ("." + digits[1:] if n > 1 else "") + "e" + ("-" if sci_exp < 0 else "+") + \
        f"{abs(sci_exp):02d}"
    # fixed
    if power >= 0:
        # an integral value: of the fixed forms that round-trip, to_chars picks the one closest to the value,
        # which is its exact decimal expansion (e.g. 2**60 is 1152921504606846976, not ...847000)
        fixed = str(int(abs(value)))
    elif -power < n:
        fixed = digits[: n + power] + "." + digits[n + power:]
    else:
        fixed = "0." + "0" * (-power - n) + digits
    return sign + (fixed if len(fixed) <= len(sci) else sci)


def _crumb_bytes(crumb: Crumb) -> int:
    return 2 + 3 + sum(len(_to_chars_text(v)) for v in crumb)  # [a,b,c,d]


def chunk_crumbs(run: str, sender: int, first_seq: int, crumbs: Sequence[Crumb],
                 max_bytes: int = MAX_DATAGRAM_BYTES) -> List[CrumbDatagram]:
    """Splits crumbs, in order, into datagrams with seq first_seq, first_seq + 1, ... that each encode to at most
    `max_bytes` (the greedy fill of the C++ ``ChunkCrumbs``, measured with this encoder); an empty list gives none.

    Raises ValueError when `max_bytes` cannot hold even one crumb.
    """
    out: List[CrumbDatagram] = []
    if not crumbs:
        return out
    # an upper bound on the header: part and parts never exceed len(crumbs), seq has at most 10 digits
    bound = min(len(crumbs), J.INT_MAX)
    probe = CrumbDatagram(run=run, sender=sender, seq=J.UINT32_MAX, part=bound, parts=bound, crumbs=[])
    header_bytes = len(encode_datagram(probe).encode("utf-8"))
    used = header_bytes
    for c in crumbs:
        c = Crumb(*c)
        size = _crumb_bytes(c)
        if header_bytes + size > max_bytes:
            raise ValueError(f"chunk_crumbs: max_bytes {max_bytes} cannot hold a datagram with one crumb "
                             f"({header_bytes + size} bytes)")
        if out and used + 1 + size <= max_bytes:
            out[-1].crumbs.append(c)
            used += 1 + size
        else:
            out.append(CrumbDatagram(run=run, sender=sender, seq=0, crumbs=[c]))
            used = header_bytes + size
    # number the chunks; seq wraps modulo 2^32
    for i, d in enumerate(out):
        d.seq = (first_seq + i) & 0xFFFFFFFF
        d.part = i
        d.parts = len(out)
    return out


# --- decoding ---------------------------------------------------------------------------


def _text(line: TextOrBytes, what: str = "") -> str:
    if isinstance(line, (bytes, bytearray, memoryview)):
        return J.decode_utf8(bytes(line), what)
    return line


def _strip_terminator(line: str) -> str:
    if line.endswith("\n"):
        line = line[:-1]
    if line.endswith("\r"):
        line = line[:-1]
    return line


def _parse_line(line: TextOrBytes):
    raw = bytes(line) if not isinstance(line, str) else None
    if raw is not None:
        if raw.endswith(b"\n"):
            raw = raw[:-1]
        if raw.endswith(b"\r"):
            raw = raw[:-1]
        size = len(raw)
        text = J.decode_utf8(raw)
    else:
        text = _strip_terminator(line)
        size = len(text) if text.isascii() else len(text.encode("utf-8", "surrogatepass"))
    if size > MAX_LINE_BYTES:
        raise DecodeError(ErrorCode.LINE_TOO_LONG, f"line: {size} bytes, the limit is {MAX_LINE_BYTES}")
    tree = J.parse(text)
    if type(tree) is not dict:
        raise DecodeError(ErrorCode.MALFORMED_JSON, f"expected a JSON object, got {J.type_name(tree)}")
    if "type" not in tree:
        raise DecodeError(ErrorCode.MISSING_FIELD, "type: missing field")
    kind = tree["type"]
    if type(kind) is not str:
        raise DecodeError(ErrorCode.BAD_FIELD, f"type: expected a string, got {J.type_name(kind)}")
    return tree, kind


def _robot_ids(value: Any, path: str) -> List[int]:
    return [J.read_robot_id(v, f"{path}[{i}]") for i, v in enumerate(J.read_array(value, path))]


def _datagram_ids(value: Any, path: str) -> List[DatagramId]:
    return [J.read_datagram_id(v, f"{path}[{i}]") for i, v in enumerate(J.read_array(value, path))]


def _mode(value: Any, path: str) -> str:
    text = J.read_string(value, path)
    if text not in ("lockstep", "realtime"):
        J.fail(ErrorCode.BAD_FIELD, path, f'expected "lockstep" or "realtime", got "{text}"')
    return text


def _non_negative(value: Any, path: str) -> float:
    d = J.read_double(value, path)
    if not d >= 0.0:
        J.fail(ErrorCode.BAD_FIELD, path, "must be >= 0")
    return d


def _tick(value: Any, path: str) -> int:
    if type(value) is int and 0 <= value <= J.INT64_MAX:
        return value
    return J.read_int(value, path, 0, J.INT64_MAX)


def _protocol(o: dict, path: str) -> str:
    # the version goes first: a peer of another MAJOR may mean anything by its other fields
    field = f"{path}.protocol"
    text = J.read_string(J.need(o, "protocol", path), field)
    version = parse_version(text)
    if version is None:
        J.fail(ErrorCode.BAD_FIELD, field, f'expected "MAJOR.MINOR", got "{text}"')
    if version[0] != VERSION_MAJOR:
        J.fail(ErrorCode.VERSION_MISMATCH, field,
               f"version {text} is not compatible with {VERSION} (MAJOR differs)")
    return text


def _read_datagram(value: Any, path: str) -> CrumbDatagram:
    o = J.read_object(value, path)
    # type and version first: a datagram of another kind or version is not read further
    kind = J.read_string(J.need(o, "type", path), f"{path}.type")
    if kind != "crumbs":
        J.fail(ErrorCode.UNKNOWN_TYPE, f"{path}.type", f'expected "crumbs", got "{kind}"')
    version = J.read_int(J.need(o, "v", path), f"{path}.v", J.INT64_MIN, J.INT64_MAX)
    if version != DATAGRAM_VERSION:
        J.fail(ErrorCode.VERSION_MISMATCH, f"{path}.v", f"datagram version {version}, expected {DATAGRAM_VERSION}")
    run = J.read_string(J.need(o, "run", path), f"{path}.run")
    sender = J.read_robot_id(J.need(o, "sender", path), f"{path}.sender")
    seq = J.read_int(J.need(o, "seq", path), f"{path}.seq", 0, J.UINT32_MAX)
    parts = J.read_int(J.need(o, "parts", path), f"{path}.parts", 1, J.INT_MAX)
    part = J.read_int(J.need(o, "part", path), f"{path}.part", 0, J.INT_MAX)
    if part >= parts:
        J.fail(ErrorCode.BAD_FIELD, f"{path}.part", f"must be < parts ({parts}), got {part}")
    crumbs_path = f"{path}.crumbs"
    items = J.read_array(J.need(o, "crumbs", path), crumbs_path)
    crumbs = [Crumb(*J.read_doubles(c, f"{crumbs_path}[{i}]", 4, "numbers [x_m, y_m, heading_rad, time_s]"))
              for i, c in enumerate(items)]
    return CrumbDatagram(run=run, sender=sender, seq=seq, part=part, parts=parts, crumbs=crumbs)


def _read_embedded_datagram(value: Any, path: str) -> CrumbDatagram:
    # inside a TCP message a datagram of the wrong kind or version is a bad field of that message
    try:
        return _read_datagram(value, path)
    except DecodeError as e:
        if e.code in (ErrorCode.VERSION_MISMATCH, ErrorCode.UNKNOWN_TYPE):
            raise DecodeError(ErrorCode.BAD_FIELD, e.message) from None
        raise


def _optional_double(o: dict, key: str, path: str) -> Optional[float]:
    v = o.get(key)
    if v is None:
        return None
    if type(v) is float and v - v == 0.0:
        return v
    return J.read_double(v, f"{path}.{key}")


def _optional_doubles(o: dict, key: str, path: str, n: int, what: str) -> Optional[List[float]]:
    v = o.get(key)
    if v is None:
        return None
    return J.read_doubles(v, f"{path}.{key}", n, what)


def _decode_hello(o: dict, p: str) -> Hello:
    protocol = _protocol(o, p)
    server = J.read_string(J.need(o, "server", p), f"{p}.server")
    caps = J.read_array(J.need(o, "capabilities", p), f"{p}.capabilities")
    capabilities = [J.read_string(c, f"{p}.capabilities[{i}]") for i, c in enumerate(caps)]
    mode = _mode(J.need(o, "mode", p), f"{p}.mode")
    tick_s = J.read_double(J.need(o, "tick_s", p), f"{p}.tick_s")
    if not tick_s > 0.0:
        J.fail(ErrorCode.BAD_FIELD, f"{p}.tick_s", "must be > 0")
    robots = J.read_int(J.need(o, "robots", p), f"{p}.robots", 0, J.INT_MAX)
    free = _robot_ids(J.need(o, "free_robots", p), f"{p}.free_robots")
    port = J.read_int(J.need(o, "crumb_port", p), f"{p}.crumb_port", 0, 65535)
    address = J.read_string(J.need(o, "crumb_address", p), f"{p}.crumb_address")
    run = J.read_string(J.need(o, "run", p), f"{p}.run")
    max_line = J.read_int(J.need(o, "max_line_bytes", p), f"{p}.max_line_bytes", 1, J.INT64_MAX)
    return Hello(protocol=protocol, server=server, capabilities=capabilities, mode=mode, tick_s=tick_s,
                 robots=robots, free_robots=free, crumb_port=port, crumb_address=address, run=run,
                 max_line_bytes=max_line)


def _decode_welcome(o: dict, p: str) -> Welcome:
    return Welcome(robots=_robot_ids(J.need(o, "robots", p), f"{p}.robots"),
                   mode=_mode(J.need(o, "mode", p), f"{p}.mode"),
                   tick=_tick(J.need(o, "tick", p), f"{p}.tick"),
                   run=J.read_string(J.need(o, "run", p), f"{p}.run"),
                   deadline_s=_non_negative(J.need(o, "deadline_s", p), f"{p}.deadline_s"),
                   crumb_key=_crumb_key(o, p))


def _crumb_key(o: dict, p: str) -> str:
    key = o.get("crumb_key")
    if key is None:
        return ""
    key = J.read_string(key, f"{p}.crumb_key")
    if not is_crumb_key(key):
        raise DecodeError(ErrorCode.BAD_FIELD, f"{p}.crumb_key: expected 64 hex digits")
    return key


_MAC_OPEN = b',"mac":"'
_MAC_CLOSE = b'"}'
_MAC_TAIL = len(_MAC_OPEN) + 64 + len(_MAC_CLOSE)


def is_crumb_key(key: str) -> bool:
    """True when `key` is exactly 64 hex digits, the form of welcome's crumb_key."""
    return len(key) == 2 * CRUMB_KEY_BYTES and all(c in "0123456789abcdefABCDEF" for c in key)


def _mac(text: bytes, key: str) -> bytes:
    return hmac.new(bytes.fromhex(key), text, hashlib.sha256).hexdigest().encode("ascii")


def sign_datagram(text: TextOrBytes, key: str) -> bytes:
    """An encoded datagram (a JSON object) with ``,"mac":"<hex>"`` inserted before its closing brace, hex being
    the lowercase HMAC-SHA256 of the text under the key's 32 bytes (PROTOCOL.md section 9)."""
    data = text.encode("utf-8") if isinstance(text, str) else bytes(text)
    if not is_crumb_key(key):
        raise ValueError("sign_datagram: the key is not 64 hex digits")
    if not data.endswith(b"}"):
        raise ValueError("sign_datagram: the text is not a JSON object")
    return data[:-1] + _MAC_OPEN + _mac(data, key) + _MAC_CLOSE


def verify_datagram(data: TextOrBytes, key: str) -> Optional[bytes]:
    """The signed text when `data` ends in a mac field holding its HMAC-SHA256 under `key`; None otherwise."""
    data = data.encode("utf-8") if isinstance(data, str) else bytes(data)
    if not is_crumb_key(key) or len(data) < _MAC_TAIL + 1:
        return None
    start = len(data) - _MAC_TAIL
    if data[start:start + len(_MAC_OPEN)] != _MAC_OPEN or not data.endswith(_MAC_CLOSE):
        return None
    signed = data[:start] + b"}"
    if not hmac.compare_digest(_mac(signed, key), data[start + len(_MAC_OPEN):len(data) - len(_MAC_CLOSE)]):
        return None
    return signed


def _decode_sensor(o: dict, p: str) -> Sensor:
    m = Sensor(robot=J.read_robot_id(J.need(o, "robot", p), f"{p}.robot"),
               tick=_tick(J.need(o, "tick", p), f"{p}.tick"),
               time_s=_non_negative(J.need(o, "time_s", p), f"{p}.time_s"))
    # optional readings
    m.position_m = _optional_doubles(o, "position_m", p, 2, "numbers [x, y]")
    m.heading_rad = _optional_double(o, "heading_rad", p)
    m.speed_mps = _optional_double(o, "speed_mps", p)
    m.turn_rate_radps = _optional_double(o, "turn_rate_radps", p)
    m.sonar_m = _optional_doubles(o, "sonar_m", p, SONAR_BEAMS, "numbers")
    m.laser_m = _optional_doubles(o, "laser_m", p, LASER_BEAMS, "numbers")
    regions = o.get("regions")
    if regions is not None:
        rp = f"{p}.regions"
        if type(regions) is not list:
            J.fail_type(rp, f"an array of {REGION_COUNT} booleans", regions)
        if len(regions) != REGION_COUNT:
            J.fail(ErrorCode.BAD_FIELD, rp, f"expected {REGION_COUNT} booleans, got {len(regions)}")
        m.regions = [J.read_bool(v, f"{rp}[{i}]") for i, v in enumerate(regions)]
    m.home_bearing_rad = _optional_double(o, "home_bearing_rad", p)
    m.goal_bearing_rad = _optional_double(o, "goal_bearing_rad", p)
    # task state, always present
    m.loaded = J.read_bool(J.need(o, "loaded", p), f"{p}.loaded")
    m.stalled = J.read_bool(J.need(o, "stalled", p), f"{p}.stalled")
    m.deliveries = J.read_int(J.need(o, "deliveries", p), f"{p}.deliveries", 0, J.INT_MAX)
    if o.get("failed") is not None:
        m.failed = J.read_bool(o["failed"], f"{p}.failed")
    # lockstep crumb announcements
    due = o.get("crumbs_due")
    if due is not None:
        m.crumbs_due = _datagram_ids(due, f"{p}.crumbs_due")
    return m


def _decode_error(o: dict, p: str) -> Error:
    code = J.read_string(J.need(o, "code", p), f"{p}.code")
    message = J.read_string(J.need(o, "message", p), f"{p}.message")
    robot_value = o.get("robot")
    robot = None if robot_value is None else J.read_robot_id(robot_value, f"{p}.robot")
    fatal = J.read_bool(J.need(o, "fatal", p), f"{p}.fatal")
    # a code from a newer server is still an error: it reads as internal
    return Error(code=ErrorCode.parse(code), message=message, robot=robot, fatal=fatal)


def _decode_datagrams(o: dict, p: str) -> Datagrams:
    ip = f"{p}.items"
    items = J.read_array(J.need(o, "items", p), ip)
    return Datagrams(items=[_read_embedded_datagram(d, f"{ip}[{i}]") for i, d in enumerate(items)])


def _decode_end(o: dict, p: str) -> End:
    return End(reason=J.read_string(J.need(o, "reason", p), f"{p}.reason"),
               tick=_tick(J.need(o, "tick", p), f"{p}.tick"))


def _decode_join(o: dict, p: str) -> Join:
    m = Join(protocol=_protocol(o, p))
    name = o.get("name")
    if name is not None:
        m.name = J.read_string(name, f"{p}.name")
    robots = o.get("robots")
    count = o.get("count")
    if robots is not None and count is not None:
        J.fail(ErrorCode.BAD_FIELD, p, "give either robots or count, not both")
    if robots is None and count is None:
        J.fail(ErrorCode.MISSING_FIELD, p, "missing field robots (or count)")
    if robots is not None:
        rp = f"{p}.robots"
        ids = _robot_ids(robots, rp)
        if not ids:
            J.fail(ErrorCode.BAD_FIELD, rp, "must name at least one robot")
        seen = set()
        for i, r in enumerate(ids):
            if r in seen:
                J.fail(ErrorCode.BAD_FIELD, f"{rp}[{i}]", f"robot {r} is listed twice")
            seen.add(r)
        m.robots = ids
    else:
        m.count = J.read_int(count, f"{p}.count", 1, J.INT_MAX)
    return m


def _decode_demand(o: dict, p: str) -> Demand:
    m = Demand(robot=J.read_robot_id(J.need(o, "robot", p), f"{p}.robot"),
               tick=_tick(J.need(o, "tick", p), f"{p}.tick"),
               speed_mps=J.read_double(J.need(o, "speed_mps", p), f"{p}.speed_mps"),
               turn_rate_radps=J.read_double(J.need(o, "turn_rate_radps", p), f"{p}.turn_rate_radps"))
    crumbs = o.get("crumbs")
    if crumbs is not None:
        cp = f"{p}.crumbs"
        items = J.read_array(crumbs, cp)
        out = []
        for i, item in enumerate(items):
            d = _read_embedded_datagram(item, f"{cp}[{i}]")
            if d.sender != m.robot:
                J.fail(ErrorCode.BAD_FIELD, f"{cp}[{i}].sender",
                       f"must equal demand.robot ({m.robot}), got {d.sender}")
            out.append(d)
        m.crumbs = out
    return m


def _decode_fetch(o: dict, p: str) -> Fetch:
    return Fetch(ids=_datagram_ids(J.need(o, "ids", p), f"{p}.ids"))


def _decode_report(o: dict, p: str) -> Report:
    robot = J.read_robot_id(J.need(o, "robot", p), f"{p}.robot")
    vp = f"{p}.values"
    values = J.read_object(J.need(o, "values", p), vp)
    return Report(robot=robot, values={k: J.read_double(v, f"{vp}.{k}") for k, v in values.items()})


_SERVER = {"sensor": _decode_sensor, "hello": _decode_hello, "welcome": _decode_welcome, "error": _decode_error,
           "datagrams": _decode_datagrams, "end": _decode_end}
_CLIENT = {"demand": _decode_demand, "join": _decode_join, "fetch": _decode_fetch, "report": _decode_report,
           "bye": lambda o, p: Bye()}


def _unknown(side: str, kind: str) -> DecodeError:
    return DecodeError(ErrorCode.UNKNOWN_TYPE, f"type: unknown {side} message type {J.format_string(kind)}")


def decode_server(line: TextOrBytes) -> ServerMessage:
    """Decodes one line the server sent (a trailing "\\n" or "\\r\\n" is allowed); raises DecodeError."""
    tree, kind = _parse_line(line)
    decoder = _SERVER.get(kind)
    if decoder is None:
        raise _unknown("server", kind)
    return decoder(tree, kind)


def decode_client(line: TextOrBytes) -> ClientMessage:
    """Decodes one line a client sent (a trailing "\\n" or "\\r\\n" is allowed); raises DecodeError."""
    tree, kind = _parse_line(line)
    decoder = _CLIENT.get(kind)
    if decoder is None:
        raise _unknown("client", kind)
    return decoder(tree, kind)


def decode_datagram(data: TextOrBytes) -> CrumbDatagram:
    """Decodes one received crumb datagram; raises DecodeError with line_too_long (over 1400 bytes),
    malformed_json, unknown_type ("type" is not "crumbs"), version_mismatch ("v" is not 1), missing_field or
    bad_field."""
    if isinstance(data, str):
        size = len(data.encode("utf-8", "surrogatepass"))
    else:
        data = bytes(data)
        size = len(data)
    if size > MAX_DATAGRAM_BYTES:
        raise DecodeError(ErrorCode.LINE_TOO_LONG, f"datagram: {size} bytes, the limit is {MAX_DATAGRAM_BYTES}")
    tree = J.parse(_text(data, "datagram: "), "datagram: ")
    if type(tree) is not dict:
        raise DecodeError(ErrorCode.MALFORMED_JSON, "datagram: expected a JSON object")
    return _read_datagram(tree, "datagram")


def datagram_ids(datagrams: Iterable[CrumbDatagram]) -> List[DatagramId]:
    """The ids (sender, seq) of some datagrams, in order."""
    return [d.id for d in datagrams]
