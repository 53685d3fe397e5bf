"""arena_client.Rng against the C++ arena::Rng (server/include/arena/core/rng.h).

The reference values were printed by tests/python/cpp_reference/reference.cpp (CMake target arena-test-reference):

    build/bin/arena-test-reference rng SEED STREAM N    # per line: Next(), Uniform(-pi, pi), Normal() of three fresh generators

test_rng_matches_cpp_live runs that program on longer streams.
"""
from __future__ import annotations

import math
import subprocess

import pytest

from arena_client.controllers import RANDOM_WALK_STREAM
from arena_client.rng import Rng

# (seed, stream): [(Next, Uniform(-pi, pi), Normal), ...]
REFERENCE = {
    # robot 1 of an arena-controller with --seed 1: seed 1 * 1000003 + 1, the RandomWalk stream "RWK"
    (1000004, 0x52574B): [
        (5674283096296350080, -1.2088628430082582, -0.66793215199816403),
        (3885303795912772338, -1.8182109431447233, -1.0046148370472912),
        (2030041928288786600, -2.4501356915472972, -0.18138559864825782),
        (3645299623464228087, -1.8999592822535036, -0.14065557797789968),
        (12935322128909647745, 1.2643353312752366, 1.759861873453505),
    ],
    (42, 3): [
        (13482760969687857105, 1.4507996562104593, 1.5855691958603595),
        (7680512389878001662, -0.5255167538612322, -0.57433372917068459),
        (1718536473710207889, -2.5562382366627743, -0.46446108492989802),
        (13410081831870242073, 1.4260442582361934, 0.2591081120056854),
    ],
    (0, 0): [
        (8291398664971413766, -0.31744146140379526, -0.39515327442330506),
        (13308429384795191929, 1.3914201988711001, 1.732049257999251),
        (7676877688202658652, -0.52675477744258803, -0.21464521187705921),
        (2201258175152690805, -2.3918173562168406, -0.9746321536729623),
    ],
    (2**64 - 1, 0x52574B): [
        (14844509089021181088, 1.9146276218008111, -0.16922543058371495),
        (18299256253797352757, 3.0913565089695068, -1.0505786724181265),
        (8118223038661961027, -0.37642718519555896, 0.98244452727030473),
    ],
}


@pytest.mark.parametrize("seed,stream", list(REFERENCE))
def test_rng_reference_values(seed, stream):
    a, b, c = Rng(seed, stream), Rng(seed, stream), Rng(seed, stream)
    for next_value, uniform, normal in REFERENCE[(seed, stream)]:
        assert a.next() == next_value
        assert b.uniform(-math.pi, math.pi) == uniform  # bit for bit: %.17g round-trips
        assert c.normal() == normal


def test_random_walk_stream_id():
    assert RANDOM_WALK_STREAM == 0x52574B


def test_uniform_range_and_moments():
    rng = Rng(7)
    values = [rng.uniform() for _ in range(20000)]
    assert min(values) >= 0.0 and max(values) < 1.0
    assert abs(sum(values) / len(values) - 0.5) < 0.01


@pytest.mark.parametrize("seed,stream", [(1, 0), (1000003 * 17 + 4, 0x52574B), (2**63 + 5, 2**40)])
def test_rng_matches_cpp_live(cpp_reference, seed, stream):
    out = subprocess.run([str(cpp_reference), "rng", str(seed), str(stream), "500"], capture_output=True,
                         text=True, check=True).stdout.split("\n")
    a, b, c = Rng(seed, stream), Rng(seed, stream), Rng(seed, stream)
    for line in out[:500]:
        n, u, z = line.split()
        assert a.next() == int(n)
        assert b.uniform(-math.pi, math.pi) == float(u)
        assert c.normal() == float(z)
