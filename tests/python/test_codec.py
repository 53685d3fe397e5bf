"""The codec against the golden cases (protocol/examples/cases.json), the worked examples of PROTOCOL.md, and the
C++ library's output (its numbers, datagrams and chunks read back to the same values)."""
from __future__ import annotations

import json
import random
import re
import struct
import subprocess

import pytest

from conftest import ROOT
from arena_client import codec
from arena_client import _json as J
from arena_client.errors import DecodeError, ErrorCode
from arena_client.framer import LINE, TOO_LONG, LineFramer
from arena_client.messages import Crumb, CrumbDatagram, Demand, Sensor

CASES = json.loads((ROOT / "protocol" / "examples" / "cases.json").read_text())
DECODERS = {"client": codec.decode_client, "server": codec.decode_server, "datagram": codec.decode_datagram}


def case_line(case: dict) -> str:
    line = case["line"]
    if "repeat" in case:
        line = line.replace("<REPEAT>", case["repeat"]["unit"] * case["repeat"]["count"])
    return line


def plain(value):
    """Tuples (datagram ids, crumbs) as lists, to compare with JSON."""
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if isinstance(value, dict):
        return {k: plain(v) for k, v in value.items()}
    return value


def encode_any(message, direction: str) -> str:
    return codec.encode_datagram(message) if direction == "datagram" else codec.encode(message)


def test_cases_file_is_format_1():
    assert CASES["format"] == 1 and CASES["protocol"] == "1.3"
    names = [c["name"] for c in CASES["cases"]]
    assert len(names) == len(set(names)) and len(names) > 100


@pytest.mark.parametrize("case", [c for c in CASES["cases"] if "key" in c], ids=lambda c: c["name"])
def test_golden_mac(case):
    """Section 9: the mac verifies under the run's key exactly when the case says so; signing is byte-exact."""
    line = case_line(case)
    verified = codec.verify_datagram(line, case["key"])
    assert (verified is not None) == case["authentic"]
    if "signs" in case:
        assert codec.sign_datagram(case["signs"], case["key"]) == line.encode("utf-8")
        assert verified == case["signs"].encode("utf-8")


def test_golden_mac_cases_exist():
    cases = [c for c in CASES["cases"] if "key" in c]
    assert any(c["authentic"] and "signs" in c for c in cases) and any(not c["authentic"] for c in cases)


@pytest.mark.parametrize("case", CASES["cases"], ids=lambda c: c["name"])
def test_golden_case(case):
    line = case_line(case)
    if "length" in case:
        assert len(line.encode("utf-8")) == case["length"]
    decode = DECODERS[case["direction"]]
    for data in (line.encode("utf-8"), line):  # bytes off the wire, and text
        if case["expect"] == "ok":
            message = decode(data)
            wire = plain(message.to_wire())
            for key, want in case.get("decoded", {}).items():
                if want is None:
                    assert key not in wire, f"{key} should be absent"
                else:
                    assert wire[key] == want, key
            # encoding the decoded message and decoding it again gives the same message
            again = decode(encode_any(message, case["direction"]))
            assert plain(again.to_wire()) == wire
        else:
            with pytest.raises(DecodeError) as info:
                decode(data)
            assert info.value.code == ErrorCode(case["expect"]), info.value.message
            if "field" in case:
                assert case["field"] in info.value.message


def worked_example_rows():
    """The prefixed rows of PROTOCOL.md section 14 (S: server, C: client, U: datagram, X: refused client line)."""
    text = (ROOT / "protocol" / "PROTOCOL.md").read_text()
    section = text[text.index("## 14. Worked examples"):text.index("## Appendix A")]
    rows = []
    for block in re.findall(r"```\n(.*?)```", section, re.S):
        for line in block.splitlines():
            m = re.match(r"^([SCUX]): (.*)$", line)
            if m:
                rows.append((m.group(1), m.group(2)))
    return rows


def test_worked_examples_decode():
    rows = worked_example_rows()
    assert len(rows) > 30
    for i, (prefix, line) in enumerate(rows):
        if prefix == "S":
            codec.decode_server(line)
        elif prefix == "C":
            codec.decode_client(line)
        elif prefix == "U":
            d = codec.decode_datagram(line)
            assert len(codec.encode_datagram(d)) <= 1400
        else:
            # a refused line: the decoder refuses it with the code of the server's answer on the next row
            with pytest.raises(DecodeError) as info:
                codec.decode_client(line)
            answer = codec.decode_server(rows[i + 1][1])
            assert info.value.code == answer.code, line


def test_worked_example_attached_crumbs_equal_broadcast():
    rows = worked_example_rows()
    sent = [codec.decode_datagram(line) for p, line in rows if p == "U"]
    demand = next(codec.decode_client(line) for p, line in rows if p == "C" and '"crumbs":[' in line)
    assert demand.crumbs == sent


# --- numbers: shortest round trip both ways between the two writers ------------------------

CPP_DOUBLES = [  # printed by tests/python/cpp_reference/reference.cpp ("doubles" mode) from build/protocol
    (0.1, "0.1"), (0.0001, "1e-04"), (1e-05, "1e-05"), (123.456, "123.456"), (1e+16, "1e+16"),
    (1000000000000000.0, "1e+15"), (2.0 ** 60, "1152921504606846976"), (1e+21, "1e+21"), (5e-324, "5e-324"),
    (1.7976931348623157e+308, "1.7976931348623157e+308"), (12.100000000000001, "12.100000000000001"),
    (-0.0, "-0.0"), (3.0, "3"), (100.0, "100"), (65536.0, "65536"), (0.30000000000000004, "0.30000000000000004"),
    (-2.5e-07, "-2.5e-07"), (1.2345678901234568e+17, "123456789012345680"), (1e+22, "1e+22"), (1e+23, "1e+23"),
]


def same_double(a: float, b: float) -> bool:
    return struct.pack("<d", a) == struct.pack("<d", b)


@pytest.mark.parametrize("value,text", CPP_DOUBLES)
def test_doubles_round_trip_both_ways(value, text):
    assert same_double(J.parse(text), value)  # C++'s text reads back to the same bits here
    assert same_double(J.parse(J.dumps(value)), value)  # and ours does too
    assert J.dumps(value) == repr(value)  # in shortest round-trip form


def test_non_finite_doubles_are_written_as_null():
    assert J.dumps(float("nan")) == "null"
    assert J.dumps({"a": [1.5, float("inf"), -float("inf")]}) == '{"a":[1.5,null,null]}'


def test_cpp_doubles_read_back_bit_for_bit_on_random_values(cpp_reference):
    rng = random.Random(11)
    values = []
    for _ in range(20000):
        kind = rng.random()
        if kind < 0.3:
            v = struct.unpack("<d", struct.pack("<Q", rng.getrandbits(64)))[0]
        elif kind < 0.6:
            v = rng.uniform(-40, 40)
        elif kind < 0.8:
            v = round(rng.uniform(-40, 40), rng.randint(0, 6))
        elif kind < 0.9:
            v = float(rng.getrandbits(rng.randint(1, 80)))
        else:
            v = rng.choice([1, -1]) * 10 ** rng.uniform(-30, 30)
        if v == v and abs(v) != float("inf"):
            values.append(v)
    bits = "\n".join("%016x" % struct.unpack("<Q", struct.pack("<d", v))[0] for v in values) + "\n"
    out = subprocess.run([str(cpp_reference), "doubles"], input=bits, capture_output=True, text=True,
                         check=True).stdout.splitlines()
    assert len(out) == len(values)
    mismatches = [(v, o) for v, o in zip(values, out) if not same_double(J.parse(o), v)]
    assert not mismatches[:5]


# --- datagrams and chunking ------------------------------------------------------------------

def test_encode_datagram_reads_back_and_reads_cpp_bytes():
    d = CrumbDatagram(run="20240513-101500-4f2a", sender=3, seq=7, part=0, parts=1,
                      crumbs=[Crumb(2.5, 2.5, 0.7853981633974483, 0.5), Crumb(3.12, 3.18, 0.81, 1.5),
                              Crumb(12.345678901234567, -0.0001, -3.141592653589793, 100.0)])
    assert codec.decode_datagram(codec.encode_datagram(d).encode()) == d
    # the C++ EncodeDatagram of the same datagram (reference.cpp "chunk" mode)
    cpp = ('{"type":"crumbs","v":1,"run":"20240513-101500-4f2a","sender":3,"seq":7,"part":0,"parts":1,'
           '"crumbs":[[2.5,2.5,0.7853981633974483,0.5],[3.12,3.18,0.81,1.5],'
           '[12.345678901234567,-1e-04,-3.141592653589793,100]]}')
    assert codec.decode_datagram(cpp.encode()) == d


def random_crumbs(rng: random.Random, n: int, rounded: bool = False):
    out = []
    for _ in range(n):
        c = Crumb(rng.uniform(0, 33.33), rng.uniform(0, 33.33), rng.uniform(-3.14, 3.14),
                  round(rng.uniform(0, 600), 1))
        if rounded:
            c = Crumb(round(c.x_m, 3), round(c.y_m, 3), round(c.heading_rad, 4), c.time_s)
        out.append(c)
    return out


def test_chunking_rules():
    rng = random.Random(2)
    crumbs = random_crumbs(rng, 150)
    chunks = codec.chunk_crumbs("run-1", 4, 10, crumbs)
    assert len(chunks) > 5
    assert [c for d in chunks for c in d.crumbs] == crumbs  # in order, none lost
    assert [d.seq for d in chunks] == list(range(10, 10 + len(chunks)))
    assert [d.part for d in chunks] == list(range(len(chunks)))
    assert {d.parts for d in chunks} == {len(chunks)}
    for d in chunks:
        text = codec.encode_datagram(d)
        assert len(text.encode()) <= 1400
        assert codec.decode_datagram(text.encode()) == d  # each chunk stands on its own
    # greedy: no chunk could have taken the next crumb
    for a, b in zip(chunks, chunks[1:]):
        bigger = CrumbDatagram(run="run-1", sender=4, seq=2**32 - 1, part=len(crumbs), parts=len(crumbs),
                               crumbs=a.crumbs + b.crumbs[:1])
        assert len(codec.encode_datagram(bigger)) > 1400
    assert codec.chunk_crumbs("run-1", 4, 0, []) == []


def test_chunking_seq_wraps_and_too_small_raises():
    chunks = codec.chunk_crumbs("r", 0, 2**32 - 1, random_crumbs(random.Random(3), 60))
    assert [d.seq for d in chunks][:2] == [2**32 - 1, 0]
    with pytest.raises(ValueError):
        codec.chunk_crumbs("r", 0, 0, [Crumb(1.0, 2.0, 3.0, 4.0)], max_bytes=60)


def test_chunking_agrees_with_cpp(cpp_reference):
    rng = random.Random(5)
    for trial in range(25):
        crumbs = random_crumbs(rng, rng.randint(1, 160), rounded=trial % 3 == 0)
        run = rng.choice(["20240513-101500-4f2a", "r", "x" * 40, "ünï\"\\"])
        sender, seq, limit = rng.randint(0, 40), rng.choice([0, 9, 2**32 - 2]), rng.choice([1400, 1400, 400])
        bits = "\n".join(" ".join("%016x" % struct.unpack("<Q", struct.pack("<d", v))[0] for v in c)
                         for c in crumbs)
        cpp = subprocess.run([str(cpp_reference), "chunk", run, str(sender), str(seq), str(limit)], input=bits,
                             capture_output=True, text=True, check=True).stdout.splitlines()
        py = codec.chunk_crumbs(run, sender, seq, crumbs, limit)
        # both split the same trail, in order, into numbered chunks that fit; Python reads C++'s chunks
        for chunks in ([codec.decode_datagram(line.encode()) for line in cpp], py):
            assert [c for d in chunks for c in d.crumbs] == crumbs, f"trial {trial}"
            assert [d.seq for d in chunks] == [(seq + i) & 0xFFFFFFFF for i in range(len(chunks))]
            assert [(d.part, d.parts, d.run, d.sender) for d in chunks] == \
                [(i, len(chunks), run, sender) for i in range(len(chunks))]
        assert all(len(codec.encode_datagram(d).encode()) <= limit for d in py), f"trial {trial}"
        # and both cut it at the same places (the Python controllers are twins of the C++ ones)
        assert [len(codec.decode_datagram(line.encode()).crumbs) for line in cpp] == [len(d.crumbs) for d in py], \
            f"trial {trial}"


def test_datagram_limits():
    d = CrumbDatagram(run="r", sender=1, seq=0, crumbs=[Crumb(0.0, 0.0, 0.0, 0.0)] * 200)
    with pytest.raises(DecodeError) as info:
        codec.decode_datagram(codec.encode_datagram(d).encode())
    assert info.value.code == ErrorCode.LINE_TOO_LONG
    with pytest.raises(DecodeError) as info:
        codec.decode_datagram(b'{"type":"crumbs","run":"\xff"}')
    assert info.value.code == ErrorCode.MALFORMED_JSON


# --- messages ------------------------------------------------------------------------------

def test_encode_demand_and_sensor_round_trip():
    d = Demand(robot=2, tick=41, speed_mps=0.4, turn_rate_radps=-0.25)
    assert codec.encode(d) == '{"type":"demand","robot":2,"tick":41,"speed_mps":0.4,"turn_rate_radps":-0.25}\n'
    s = Sensor(robot=1, tick=3, time_s=0.30000000000000004, position_m=[1.0, 2.0], sonar_m=[5.0] * 7,
               crumbs_due=[(1, 2)])
    back = codec.decode_server(codec.encode(s))
    assert back == s
    assert back.laser_m is None and back.regions is None


def test_decoder_edge_cases():
    assert codec.decode_client(b'{"type":"bye","type":"bye"}').type == "bye"  # repeated key: the last wins
    with pytest.raises(DecodeError) as info:
        codec.decode_client(b'{"type":"bye","x":"caf\xc3"}')  # truncated UTF-8
    assert info.value.code == ErrorCode.MALFORMED_JSON
    with pytest.raises(DecodeError):
        codec.decode_client("\ufeff{\"type\":\"bye\"}")  # no byte-order mark
    deep = '{"type":"bye","x":' + "[" * 63 + "]" * 63 + "}"
    assert codec.decode_client(deep).type == "bye"  # 64 levels are allowed
    with pytest.raises(DecodeError) as info:
        codec.decode_client('{"type":"bye","x":' + "[" * 64 + "]" * 64 + "}")
    assert info.value.code == ErrorCode.MALFORMED_JSON
    with pytest.raises(DecodeError) as info:
        codec.decode_client('{"type":"bye","x":' + "[" * 30000 + "]" * 30000 + "}")
    assert info.value.code == ErrorCode.MALFORMED_JSON
    # a pair of surrogates is a character, a lone one is not JSON text
    assert codec.decode_client('{"type":"bye","x":"\\ud83d\\ude00"}').type == "bye"
    # a 5001-digit number (beyond Python's int parsing limit) is a double too large: bad_field, not a crash
    with pytest.raises(DecodeError) as info:
        codec.decode_client('{"type":"demand","robot":0,"tick":0,"speed_mps":1' + "0" * 5000 +
                            ',"turn_rate_radps":0}')
    assert info.value.code == ErrorCode.BAD_FIELD and "demand.speed_mps" in info.value.message
    assert codec.decode_client('{"type":"demand","robot":2e0,"tick":4.1e1,"speed_mps":-0,'
                               '"turn_rate_radps":0}').tick == 41
    with pytest.raises(DecodeError) as info:
        codec.decode_client('{"type":"demand","robot":true,"tick":1,"speed_mps":0,"turn_rate_radps":0}')
    assert "demand.robot" in info.value.message  # booleans are not numbers


def test_error_codes_parse():
    assert ErrorCode.parse("stale_tick") is ErrorCode.STALE_TICK
    assert ErrorCode.parse("from_the_future") is ErrorCode.INTERNAL


# --- the line framer ---------------------------------------------------------------------

def events(framer: LineFramer):
    out = []
    while (e := framer.pop()) is not None:
        out.append(e)
    return out


def test_framer_lines_crlf_and_empty_lines():
    f = LineFramer()
    f.feed(b'{"a":1}\r\n\n\r\n{"b"')
    f.feed(b':2}\n')
    assert events(f) == [(LINE, b'{"a":1}'), (LINE, b'{"b":2}')]


def test_framer_limits_byte_by_byte_and_at_once():
    exact = b"x" * 65536
    too_long = b"y" * 65537
    for chunked in (False, True):
        f = LineFramer()
        data = exact + b"\r\n" + too_long + b"\nok\n"
        if chunked:
            for i in range(0, len(data), 997):
                f.feed(data[i:i + 997])
        else:
            f.feed(data)
        assert events(f) == [(LINE, exact), (TOO_LONG, b""), (LINE, b"ok")]
