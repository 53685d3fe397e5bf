#!/usr/bin/env python3
"""Draw the paper's two environments, 'easy' and 'hard', as bitmaps plus world files.

Paper, section 5.2.1: two square environments of side 33.33 m; 0.6 m square robots;
"large boulder-like obstacles of various sizes between a 'home' square and a 'goal'
square, each of side 5 m"; 'hard' is 'easy' with "the narrow gap between two boulders
on the right hand side" closed, which "creates a significant local minimum" that
"approximately 50% of possible routes from home to goal will encounter".

Writes (paths relative to the repository root):
    maps/easy.png, maps/hard.png      333 x 333, 8-bit grey, black = occupied
    maps/easy.yaml, maps/hard.yaml    Arena world files
    maps/ros/easy_map.yaml            the same easy map as a ROS map_server YAML

then runs the checks described in maps/README.md, prints the results and exits
non-zero if any fails.  Standard library only; the geometry is fixed (no randomness
in the maps; the sampling in the checks uses a fixed seed), so output is byte-identical
on every run.

    python3 scripts/make_maps.py            # write maps and run the checks
    python3 scripts/make_maps.py --check    # only run the checks (writes nothing)
"""

import heapq
import math
import os
import random
import struct
import sys
import zlib
from collections import deque

# ----------------------------------------------------------------------------------
# World constants
# ----------------------------------------------------------------------------------
N = 333                      # pixels per side
WORLD_M = 33.33              # side of the square world (paper)
RES_TEXT = "0.1001"          # metres per pixel, as written in the YAML files
RES = float(RES_TEXT)        # 333 px * 0.1001 = 33.333 m (33.33 / 333 = 0.10009 rounded)
ROBOT_SIDE_M = 0.6
ROBOT_HALF_DIAG_M = 0.43     # 0.3 * sqrt(2) = 0.424, rounded up
HOME = ((0.0, 0.0), (5.0, 5.0))
GOAL = ((WORLD_M - 5.0, WORLD_M - 5.0), (WORLD_M, WORLD_M))
ZONE_MARGIN_M = 1.0          # no boulder within this distance of home or goal
HOME_C = (2.5, 2.5)
GOAL_C = (WORLD_M - 2.5, WORLD_M - 2.5)

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MAPS = os.path.join(REPO, "maps")


# ----------------------------------------------------------------------------------
# Boulders: rotated superellipses |x/a|^p + |y/b|^p = 1 whose radius is modulated by a
# few low-order harmonics, r(t) * (1 + sum amp_k cos(k t + phase_k)).  Star-shaped about
# their centre and convex (the checks print each one's solidity, area / hull area), so
# no single boulder has a pocket.  The field boulders use p = 2 (ellipses) and keep
# sum amp_k (k^2 - 1) < 1, so their curvature never reaches zero: a superellipse with
# p > 2 has flat sides, and a flat side square to the goal bearing is itself a (small)
# local minimum for gradient descent.  Only the right-hand pair is slab-like (p > 2).
# ----------------------------------------------------------------------------------
class Boulder:
    def __init__(self, name, cx, cy, a, b, rot_deg=0.0, p=2.0, harm=(), role=""):
        self.name, self.cx, self.cy = name, cx, cy
        self.a, self.b, self.rot = a, b, math.radians(rot_deg)
        self.rot_deg = rot_deg
        self.p = p
        self.harm = tuple(harm)           # (k, amplitude, phase_deg)
        self.role = role
        self.rmax = max(a, b) * (1.0 + sum(abs(h[1]) for h in self.harm)) * 1.05

    def radius(self, theta):
        """Boundary distance from the centre in world direction theta."""
        t = theta - self.rot
        c, s = abs(math.cos(t)) / self.a, abs(math.sin(t)) / self.b
        r = (c ** self.p + s ** self.p) ** (-1.0 / self.p)
        f = 1.0
        for k, amp, ph in self.harm:
            f += amp * math.cos(k * t + math.radians(ph))
        return r * f

    def contains(self, x, y):
        dx, dy = x - self.cx, y - self.cy
        d2 = dx * dx + dy * dy
        if d2 > self.rmax * self.rmax:
            return False
        if d2 == 0.0:
            return True
        return math.sqrt(d2) <= self.radius(math.atan2(dy, dx))

    def outline(self, n=1440):
        pts = []
        for i in range(n):
            th = 2 * math.pi * i / n
            r = self.radius(th)
            pts.append((self.cx + r * math.cos(th), self.cy + r * math.sin(th)))
        return pts

    def extent(self):
        pts = self.outline(720)
        xs, ys = [p[0] for p in pts], [p[1] for p in pts]
        return min(xs), max(xs), min(ys), max(ys)


# The boulder field (world metres, origin bottom-left, +y up).  Home is the 5 m square
# at the bottom-left, goal the 5 m square at the top-right.  Boulders are kept >= 1 m
# from both zones and >= 2 m apart (and from the walls), except the one narrow gap
# between R1 and R2.
BOULDERS = [
    #       name  cx     cy     a     b    rot   p    harmonics (k, amp, phase)
    Boulder("B1", 11.0,  5.4,  1.55, 1.25,  20, 2.0, [(2, 0.06, 10), (3, 0.06, 70)]),
    Boulder("B2", 5.7,  13.8,  2.10, 1.60, -30, 2.0, [(3, 0.06, 200), (4, 0.02, 30)]),
    Boulder("B3", 12.2, 12.4,  2.45, 2.05,  35, 2.0, [(2, 0.04, 120), (3, 0.04, 0)]),
    Boulder("B4", 11.0, 18.9,  1.35, 1.10,  60, 2.0, [(3, 0.07, 300), (4, 0.01, 0)]),
    Boulder("B5", 14.9, 25.9,  3.30, 2.30, -20, 2.0, [(3, 0.06, 40), (4, 0.02, 160)]),
    Boulder("B6", 21.4, 29.9,  1.25, 1.00,  10, 2.0, [(3, 0.07, 90)]),
    Boulder("B7", 30.2, 24.2,  1.30, 1.00,  70, 2.0, [(2, 0.05, 250), (3, 0.06, 100)]),
    Boulder("B8", 5.6,  24.6,  2.40, 2.00,  15, 2.0, [(3, 0.06, 330), (4, 0.02, 200)]),
    Boulder("B9", 20.6,  5.4,  2.60, 1.70, -10, 2.0, [(3, 0.06, 60), (4, 0.02, 270)]),
    Boulder("B10", 29.2, 7.4,  1.10, 0.85,  45, 2.0, [(3, 0.07, 180)]),
    Boulder("B11", 9.2, 30.0,  1.50, 1.05, -15, 2.0, [(3, 0.07, 20)]),
    Boulder("B12", 5.1, 19.0,  0.80, 0.75,   0, 2.0, [(3, 0.06, 0)]),
    Boulder("B13", 18.8, 11.4,  1.50, 1.20, -35, 2.0, [(2, 0.05, 60), (3, 0.06, 140)]),
    # The right-hand pair: a long slab lying roughly east-west (R1, 6.1 x 1.9 m) whose
    # west end (the "top left corner") sits just left of the home-goal diagonal, and a
    # long slab running north-south (R2, 2.7 x 7.2 m) below its east end.  Together they
    # form a corner whose concave side faces home; the narrow gap (1.5 m) is at the
    # corner, between R1's east end and R2's north end.  'hard' fills it (bridge_boulder).
    Boulder("R1", 23.55, 20.80, 3.00, 0.85,   6, 2.6, [(3, 0.03, 30), (4, 0.02, 0)], role="right"),
    Boulder("R2", 27.90, 15.90, 1.30, 3.50,   4, 2.8, [(3, 0.03, 200), (4, 0.02, 0)], role="right"),
]


def narrow_gap_points(boulders):
    """Closest pair of boundary points between R1 and R2 (analytic outlines)."""
    r1 = next(b for b in boulders if b.name == "R1")
    r2 = next(b for b in boulders if b.name == "R2")
    o1, o2 = r1.outline(2880), r2.outline(2880)
    near1 = [p for p in o1 if p[0] > r1.cx]
    near2 = [p for p in o2 if p[1] > r2.cy]
    best = (1e9, None, None)
    for p in near1:
        for q in near2:
            d = (p[0] - q[0]) ** 2 + (p[1] - q[1]) ** 2
            if d < best[0]:
                best = (d, p, q)
    return math.sqrt(best[0]), best[1], best[2]


def bridge_boulder(boulders):
    """The blob that closes the narrow gap in 'hard' (fuses R1 and R2)."""
    _, p, q = narrow_gap_points(boulders)
    mx, my = (p[0] + q[0]) / 2, (p[1] + q[1]) / 2
    ang = math.degrees(math.atan2(q[1] - p[1], q[0] - p[0]))
    return Boulder("R1R2", round(mx, 2), round(my, 2), 1.45, 0.95, round(ang, 1), 2.2, [],
                   role="right")


# ----------------------------------------------------------------------------------
# Raster
# ----------------------------------------------------------------------------------
def pix_centre(col, row):
    """World centre of image pixel (col, row); row 0 is the top of the image."""
    return (col + 0.5) * RES, (N - 1 - row + 0.5) * RES


def world_to_pix(x, y):
    return int(math.floor(x / RES)), N - 1 - int(math.floor(y / RES))


def rasterise(boulders):
    """Returns (occ, label): bytearrays of N*N, row-major with row 0 at the top.
    label: 0 free, 1 border, 2+i boulder i."""
    occ = bytearray(N * N)
    label = bytearray(N * N)
    for row in range(N):
        for col in range(N):
            if row == 0 or col == 0 or row == N - 1 or col == N - 1:
                occ[row * N + col] = 1
                label[row * N + col] = 1
    for i, b in enumerate(boulders):
        x0, x1, y0, y1 = b.cx - b.rmax, b.cx + b.rmax, b.cy - b.rmax, b.cy + b.rmax
        c0, r1 = world_to_pix(x0, y0)
        c1, r0 = world_to_pix(x1, y1)
        for row in range(max(1, r0), min(N - 1, r1 + 1)):
            for col in range(max(1, c0), min(N - 1, c1 + 1)):
                x, y = pix_centre(col, row)
                if b.contains(x, y):
                    occ[row * N + col] = 1
                    if label[row * N + col] == 0:
                        label[row * N + col] = 2 + i
    return occ, label


def dilate(occ, radius_m):
    """Configuration space: a pixel is blocked if a disc of radius_m about its centre
    overlaps any occupied pixel square."""
    rp = radius_m / RES
    R = int(math.ceil(rp + 0.5))
    offs = []
    for dy in range(-R, R + 1):
        for dx in range(-R, R + 1):
            ex, ey = max(0.0, abs(dx) - 0.5), max(0.0, abs(dy) - 0.5)
            if ex * ex + ey * ey <= rp * rp:
                offs.append((dx, dy))
    out = bytearray(occ)
    for row in range(N):
        base = row * N
        for col in range(N):
            if not occ[base + col]:
                continue
            # only boundary pixels need stamping
            if (0 < row < N - 1 and 0 < col < N - 1 and occ[base + col - 1] and occ[base + col + 1]
                    and occ[base - N + col] and occ[base + N + col]):
                continue
            for dx, dy in offs:
                r, c = row + dy, col + dx
                if 0 <= r < N and 0 <= c < N:
                    out[r * N + c] = 1
    return out


# ----------------------------------------------------------------------------------
# PNG (8-bit greyscale, written by hand: zlib + struct)
# ----------------------------------------------------------------------------------
def write_png(path, occ):
    raw = bytearray()
    for row in range(N):
        raw.append(0)  # filter: none
        raw.extend(0 if occ[row * N + c] else 255 for c in range(N))

    def chunk(kind, data):
        return (struct.pack(">I", len(data)) + kind + data
                + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))

    png = b"\x89PNG\r\n\x1a\n"
    png += chunk(b"IHDR", struct.pack(">IIBBBBB", N, N, 8, 0, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(bytes(raw), 9))
    png += chunk(b"IEND", b"")
    with open(path, "wb") as f:
        f.write(png)


def read_png(path):
    """Minimal reader for the files written above (used to verify the round trip)."""
    with open(path, "rb") as f:
        data = f.read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat = 8, b""
    w = h = 0
    while pos < len(data):
        ln = struct.unpack(">I", data[pos:pos + 4])[0]
        kind = data[pos + 4:pos + 8]
        body = data[pos + 8:pos + 8 + ln]
        if kind == b"IHDR":
            w, h, depth, ctype = struct.unpack(">IIBB", body[:10])
            assert depth == 8 and ctype == 0
        elif kind == b"IDAT":
            idat += body
        pos += 12 + ln
    raw = zlib.decompress(idat)
    occ = bytearray(w * h)
    for row in range(h):
        line = raw[row * (w + 1):(row + 1) * (w + 1)]
        assert line[0] == 0
        for c in range(w):
            occ[row * w + c] = 1 if line[1 + c] < 128 else 0
    return w, h, occ


# ----------------------------------------------------------------------------------
# YAML files
# ----------------------------------------------------------------------------------
def world_yaml(name, description):
    return f"""# {description}
map:
  image: {name}.png          # black = occupied, white = free
  resolution_m: {RES_TEXT}     # metres per pixel (333 px = 33.33 m)
  origin_m: [0.0, 0.0]     # world position of the image's bottom-left corner
zones:                     # up to 8 rectangles; region detector i reads zone i
  - name: home
    min_m: [0.0, 0.0]
    max_m: [5.0, 5.0]
  - name: goal
    min_m: [28.33, 28.33]
    max_m: [33.33, 33.33]
robots:
  count: 10
  start_zone: home
"""


ROS_YAML = f"""# ROS map_server / nav2 map YAML for the 'easy' environment (written by scripts/make_maps.py).
# Pixel values v: occupancy p = (255 - v) / 255 (negate: 0); p > occupied_thresh is occupied,
# p < free_thresh is free.  The image is strictly black (0) or white (255).
image: ../easy.png
resolution: {RES_TEXT}
origin: [0.0, 0.0, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
"""


# ----------------------------------------------------------------------------------
# Analysis helpers
# ----------------------------------------------------------------------------------
NEIGH8 = [(-1, 0, 1.0), (1, 0, 1.0), (0, -1, 1.0), (0, 1, 1.0),
          (-1, -1, math.sqrt(2)), (1, -1, math.sqrt(2)), (-1, 1, math.sqrt(2)), (1, 1, math.sqrt(2))]


def bfs_connected(cs, start, goal):
    (sc, sr), (gc, gr) = start, goal
    if cs[sr * N + sc] or cs[gr * N + gc]:
        return False
    seen = bytearray(N * N)
    seen[sr * N + sc] = 1
    q = deque([(sc, sr)])
    while q:
        c, r = q.popleft()
        if (c, r) == (gc, gr):
            return True
        for dc, dr, _ in NEIGH8:
            cc, rr = c + dc, r + dr
            if 0 <= cc < N and 0 <= rr < N:
                k = rr * N + cc
                if not cs[k] and not seen[k]:
                    seen[k] = 1
                    q.append((cc, rr))
    return False


def shortest_path(cs, start, goal):
    """8-connected grid shortest path (Dijkstra; steps of 1 and sqrt 2 pixels) in metres,
    plus the path as a list of pixels."""
    (sc, sr), (gc, gr) = start, goal
    INF = float("inf")
    dist = [INF] * (N * N)
    prev = [-1] * (N * N)
    s, g = sr * N + sc, gr * N + gc
    dist[s] = 0.0
    h = [(0.0, s)]
    while h:
        d, k = heapq.heappop(h)
        if d > dist[k]:
            continue
        if k == g:
            break
        r, c = divmod(k, N)
        for dc, dr, w in NEIGH8:
            cc, rr = c + dc, r + dr
            if 0 <= cc < N and 0 <= rr < N:
                kk = rr * N + cc
                if not cs[kk] and d + w < dist[kk]:
                    dist[kk] = d + w
                    prev[kk] = k
                    heapq.heappush(h, (d + w, kk))
    if dist[g] == INF:
        return None, []
    path, k = [], g
    while k != -1:
        path.append(divmod(k, N)[::-1])
        k = prev[k]
    return dist[g] * RES, path[::-1]


def components_touching(occ, labels, a, b):
    """True if boulder labels a and b lie in one 8-connected occupied component."""
    seed = next(i for i, v in enumerate(labels) if v == a)
    seen = bytearray(N * N)
    seen[seed] = 1
    q = deque([seed])
    while q:
        k = q.popleft()
        if labels[k] == b:
            return True
        r, c = divmod(k, N)
        for dc, dr, _ in NEIGH8:
            cc, rr = c + dc, r + dr
            if 0 <= cc < N and 0 <= rr < N:
                kk = rr * N + cc
                if occ[kk] and not seen[kk] and labels[kk] != 1:  # don't walk along the border
                    seen[kk] = 1
                    q.append(kk)
    return False


def raster_gap(labels, la, lb):
    """Smallest free width between pixels labelled la and lb: (centre distance - 1 px)."""
    pa = [divmod(k, N) for k, v in enumerate(labels) if v == la]
    pb = [divmod(k, N) for k, v in enumerate(labels) if v == lb]
    sa, sb = set(pa), set(pb)

    def edge(ps, s):
        return [p for p in ps if any((p[0] + dr, p[1] + dc) not in s
                                     for dr, dc in ((1, 0), (-1, 0), (0, 1), (0, -1)))]
    ea, eb = edge(pa, sa), edge(pb, sb)
    best = min((ra - rb) ** 2 + (ca - cb) ** 2 for ra, ca in ea for rb, cb in eb)
    return (math.sqrt(best) - 1.0) * RES


def solidity(b):
    """area / convex-hull area of a boulder outline (1.0 = convex)."""
    pts = sorted(set((round(x, 6), round(y, 6)) for x, y in b.outline(1440)))

    def cross(o, a, c):
        return (a[0] - o[0]) * (c[1] - o[1]) - (a[1] - o[1]) * (c[0] - o[0])
    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    hull = lower[:-1] + upper[:-1]

    def area(poly):
        return abs(sum(poly[i][0] * poly[(i + 1) % len(poly)][1] - poly[(i + 1) % len(poly)][0] * poly[i][1]
                       for i in range(len(poly)))) / 2
    return area(b.outline(1440)) / area(hull)


def min_clearances(boulders):
    """Smallest boundary-to-boundary distance between every pair of boulders and from
    each boulder to the walls and the zone squares."""
    outl = {b.name: b.outline(720) for b in boulders}
    pairs = []
    for i, a in enumerate(boulders):
        for b in boulders[i + 1:]:
            if math.hypot(a.cx - b.cx, a.cy - b.cy) > a.rmax + b.rmax + 4.0:
                continue
            d = min(math.hypot(p[0] - q[0], p[1] - q[1]) for p in outl[a.name] for q in outl[b.name])
            pairs.append((d, a.name, b.name))
    pairs.sort()
    walls = []
    for b in boulders:
        x0, x1, y0, y1 = b.extent()
        walls.append((min(x0, y0, WORLD_M - x1, WORLD_M - y1), b.name))
    zones = []
    for b in boulders:
        dz = []
        for (zx0, zy0), (zx1, zy1) in (HOME, GOAL):
            dz.append(min(math.hypot(max(zx0 - x, 0, x - zx1), max(zy0 - y, 0, y - zy1))
                          for x, y in outl[b.name]))
        zones.append((min(dz), b.name))
    return pairs, sorted(walls), sorted(zones)


def dilate_labels(labels, wanted, radius_m):
    """Mask of pixels within radius_m of any pixel whose label is in `wanted`."""
    m = bytearray(N * N)
    for k, v in enumerate(labels):
        if v in wanted:
            m[k] = 1
    return dilate(m, radius_m) if radius_m > 0 else m


def segment_hits(mask, p, q, step=0.05):
    n = max(1, int(math.hypot(q[0] - p[0], q[1] - p[1]) / step))
    for i in range(n + 1):
        t = i / n
        c, r = world_to_pix(p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1]))
        if 0 <= c < N and 0 <= r < N and mask[r * N + c]:
            return True
    return False


def first_contact(mask, free_at, p, q, step=0.05):
    """Where a robot driving the segment p->q meets `mask`: the first sample inside the
    mask, backed off along the segment until the robot's disc is clear of everything.
    None if the segment misses the mask."""
    n = max(1, int(math.hypot(q[0] - p[0], q[1] - p[1]) / step))
    for i in range(n + 1):
        t = i / n
        x, y = p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])
        c, r = world_to_pix(x, y)
        if mask[r * N + c]:
            while i > 0:
                i -= 1
                t = i / n
                x, y = p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])
                if free_at(x, y):
                    return x, y
            return None
    return None


def home_starts(cs, n=200, seed=1):
    """n start points spread over the home zone: a jittered 20 x 10 grid over the part
    of the zone where a robot centre can be (0.5 m in from the walls)."""
    rng = random.Random(seed)
    pts = []
    lo, hi = 0.55, 4.95
    nx, ny = 20, n // 20
    for j in range(ny):
        for i in range(nx):
            while True:
                x = lo + (i + rng.random()) * (hi - lo) / nx
                y = lo + (j + rng.random()) * (hi - lo) / ny
                c, r = world_to_pix(x, y)
                if not cs[r * N + c]:
                    break
            pts.append((x, y))
    return pts


def distance_px(occ):
    """Exact Euclidean distance (pixels, centre to centre) from every pixel to the nearest
    occupied pixel (Felzenszwalb & Huttenlocher's separable transform)."""
    INF = 1e12

    def edt1(f):
        n = len(f)
        d, v, z = [0.0] * n, [0] * n, [0.0] * (n + 1)
        k, z[0], z[1] = 0, -INF, INF
        for q in range(1, n):
            while True:
                s_ = ((f[q] + q * q) - (f[v[k]] + v[k] * v[k])) / (2 * q - 2 * v[k])
                if s_ <= z[k]:
                    k -= 1
                else:
                    break
            k += 1
            v[k], z[k], z[k + 1] = q, s_, INF
        k = 0
        for q in range(n):
            while z[k + 1] < q:
                k += 1
            d[q] = (q - v[k]) ** 2 + f[v[k]]
        return d

    g = [0.0] * (N * N)
    for c in range(N):
        col = edt1([0.0 if occ[r * N + c] else INF for r in range(N)])
        for r in range(N):
            g[r * N + c] = col[r]
    out = [0.0] * (N * N)
    for r in range(N):
        row = edt1(g[r * N:(r + 1) * N])
        for c in range(N):
            out[r * N + c] = math.sqrt(row[c])
    return out


def clearance_fn(occ):
    """Smooth clearance test for the rollout: bilinear interpolation of the distance
    transform, free where the robot's 0.43 m disc misses every occupied pixel square
    (centre distance > radius + half a pixel).  Pixel lookups in the dilated grid would
    leave one-pixel staircase notches that trap a greedy robot on a smooth surface."""
    dist = distance_px(occ)
    thr = ROBOT_HALF_DIAG_M / RES + 0.5

    def free(x, y):
        fx, fy = x / RES - 0.5, y / RES - 0.5          # grid coordinates, +y up
        c0, y0 = int(math.floor(fx)), int(math.floor(fy))
        if c0 < 0 or y0 < 0 or c0 + 1 >= N or y0 + 1 >= N:
            return False
        tx, ty = fx - c0, fy - y0
        r0, r1 = N - 1 - y0, N - 2 - y0               # image rows of y0 and y0 + 1
        d = ((1 - tx) * (1 - ty) * dist[r0 * N + c0] + tx * (1 - ty) * dist[r0 * N + c0 + 1]
             + (1 - tx) * ty * dist[r1 * N + c0] + tx * ty * dist[r1 * N + c0 + 1])
        return d > thr
    return free


def greedy_rollout(free_at, start, step=0.1, max_steps=6000, patience=400, max_turn_deg=100):
    """'Steer toward the goal centre, slide along obstacles'.  Each step moves `step`
    metres along the goal bearing if that is free; otherwise the robot slides: it turns
    away from the bearing by the smallest multiple of 5 degrees that is free, choosing the
    side at first contact and keeping it while the contact lasts (so it follows the
    obstacle surface instead of dithering).  Turns are limited to max_turn_deg: 90 would be
    pure gradient descent; the extra 10 degrees lets the robot ride over the pixel-scale
    ripples of a rasterised convex boulder where its surface is square to the bearing
    (without it a few robots stop dead on the unstable 'ridge' point of a convex boulder),
    but is nowhere near enough to climb out of a real pocket.  Fails if it makes no
    progress (0.05 m closer to the goal than ever before) for `patience` steps, or if it
    cannot move."""
    x, y = start
    (gx0, gy0), (gx1, gy1) = GOAL
    best = math.hypot(GOAL_C[0] - x, GOAL_C[1] - y)
    since, side = 0, 0
    kmax = int(max_turn_deg // 5)

    def free(a):
        nx, ny = x + step * math.cos(a), y + step * math.sin(a)
        return free_at(nx, ny), nx, ny

    for _ in range(max_steps):
        if gx0 <= x <= gx1 and gy0 <= y <= gy1:
            return True, (x, y)
        bearing = math.atan2(GOAL_C[1] - y, GOAL_C[0] - x)
        ok, nx, ny = free(bearing)
        if ok:
            side = 0
        else:
            if side == 0:  # first contact: the side needing the smaller turn (ties: left)
                for k in range(1, kmax + 1):
                    if free(bearing + math.radians(5 * k))[0]:
                        side = 1
                        break
                    if free(bearing - math.radians(5 * k))[0]:
                        side = -1
                        break
            for sgn in (side, -side) if side else ():
                for k in range(1, kmax + 1):
                    ok, nx, ny = free(bearing + sgn * math.radians(5 * k))
                    if ok:
                        break
                if ok:
                    break
        if not ok:
            return False, (x, y)
        x, y = nx, ny
        d = math.hypot(GOAL_C[0] - x, GOAL_C[1] - y)
        if d < best - 0.05:
            best, since = d, 0
        else:
            since += 1
            if since > patience:
                return False, (x, y)
    return False, (x, y)


# ----------------------------------------------------------------------------------
# Main
# ----------------------------------------------------------------------------------
def build():
    easy = list(BOULDERS)
    bridge = bridge_boulder(BOULDERS)
    hard = list(BOULDERS) + [bridge]
    return easy, hard, bridge


def main(argv):
    check_only = "--check" in argv
    easy_b, hard_b, bridge = build()
    maps = {}
    for name, bs in (("easy", easy_b), ("hard", hard_b)):
        occ, labels = rasterise(bs)
        maps[name] = (bs, occ, labels)

    if not check_only:
        os.makedirs(os.path.join(MAPS, "ros"), exist_ok=True)
        for name, (bs, occ, _) in maps.items():
            write_png(os.path.join(MAPS, name + ".png"), occ)
        with open(os.path.join(MAPS, "easy.yaml"), "w") as f:
            f.write(world_yaml("easy", "Arena 'easy' environment (paper 5.2.1): boulder field, "
                                       "narrow gap on the right open; from scripts/make_maps.py"))
        with open(os.path.join(MAPS, "hard.yaml"), "w") as f:
            f.write(world_yaml("hard", "Arena 'hard' environment (paper 5.2.1): as easy, narrow gap "
                                       "on the right closed (a dead end); from scripts/make_maps.py"))
        with open(os.path.join(MAPS, "ros", "easy_map.yaml"), "w") as f:
            f.write(ROS_YAML)
        print("wrote maps/easy.png maps/hard.png maps/easy.yaml maps/hard.yaml maps/ros/easy_map.yaml")

    failures = []

    def check(ok, what):
        print(("  PASS  " if ok else "  FAIL  ") + what)
        if not ok:
            failures.append(what)

    print(f"\nworld {WORLD_M} m square (image {N} x {N} px at {RES} m/px = {N * RES:.4f} m); robot {ROBOT_SIDE_M} m square, "
          f"C-space dilation {ROBOT_HALF_DIAG_M} m (half-diagonal)")

    # -- geometry sanity -----------------------------------------------------------
    print("\n[0] geometry")
    for name in ("easy", "hard"):
        if not check_only:
            w, h, occ2 = read_png(os.path.join(MAPS, name + ".png"))
            check(w == N and h == N and occ2 == maps[name][1], f"{name}.png reads back as written")
    pairs, walls, zones = min_clearances(easy_b)
    gap_m, gp, gq = narrow_gap_points(easy_b)
    narrow = [(d, a, b) for d, a, b in pairs if {a, b} == {"R1", "R2"}]
    others = [(d, a, b) for d, a, b in pairs if {a, b} != {"R1", "R2"}]
    check(others[0][0] >= 2.0,
          f"every boulder-boulder gap except R1-R2 is >= 2 m (smallest {others[0][0]:.2f} m, "
          f"{others[0][1]}-{others[0][2]})")
    check(walls[0][0] >= 2.0, f"every boulder is >= 2 m from the walls (smallest {walls[0][0]:.2f} m, {walls[0][1]})")
    check(zones[0][0] >= ZONE_MARGIN_M,
          f"every boulder is >= {ZONE_MARGIN_M} m from home and goal (smallest {zones[0][0]:.2f} m, {zones[0][1]})")
    sol = [(solidity(b), b.name) for b in easy_b]
    check(min(sol)[0] >= 0.97, f"each boulder is (nearly) convex: solidity >= 0.97 (lowest {min(sol)[0]:.3f}, {min(sol)[1]})")
    for name in ("easy", "hard"):
        occ = maps[name][1]
        zone_occ = 0
        for (zx0, zy0), (zx1, zy1) in (HOME, GOAL):
            for row in range(1, N - 1):
                for col in range(1, N - 1):
                    x, y = pix_centre(col, row)
                    if zx0 - ZONE_MARGIN_M <= x <= zx1 + ZONE_MARGIN_M and zy0 - ZONE_MARGIN_M <= y <= zy1 + ZONE_MARGIN_M:
                        zone_occ += occ[row * N + col]
        check(zone_occ == 0, f"{name}: home, goal and a 1 m margin round them are free (inside the border)")
    diff = [k for k, (a, b) in enumerate(zip(maps["easy"][1], maps["hard"][1])) if a != b]
    diffs = len(diff)
    only_bridge = all(maps["hard"][1][k] == 1 and bridge.contains(*pix_centre(k % N, k // N)) for k in diff)
    check(only_bridge and diffs > 0, f"hard = easy + the bridge blob only ({diffs} pixels differ)")

    cs = {name: dilate(maps[name][1], ROBOT_HALF_DIAG_M) for name in maps}
    hp, gpx = world_to_pix(*HOME_C), world_to_pix(*GOAL_C)

    # -- (1) connectivity ------------------------------------------------------------
    print("\n[1] connectivity (8-connected BFS on the grid dilated by 0.43 m, home centre -> goal centre)")
    for name in ("easy", "hard"):
        check(bfs_connected(cs[name], hp, gpx), f"{name}: goal reachable from home")

    # -- (2) the narrow gap ------------------------------------------------------------
    print("\n[2] the narrow gap between R1 and R2")
    li = {b.name: 2 + i for i, b in enumerate(easy_b)}
    rg = raster_gap(maps["easy"][2], li["R1"], li["R2"])
    mid = ((gp[0] + gq[0]) / 2, (gp[1] + gq[1]) / 2)
    print(f"  easy: analytic gap {gap_m:.2f} m between ({gp[0]:.2f}, {gp[1]:.2f}) on R1 and "
          f"({gq[0]:.2f}, {gq[1]:.2f}) on R2 (midpoint ({mid[0]:.2f}, {mid[1]:.2f})); "
          f"raster free width {rg:.2f} m")
    check(1.2 <= gap_m <= 1.6 and 1.1 <= rg <= 1.7, f"easy: narrow gap open, {gap_m:.2f} m wide (1.2-1.6 m wanted)")
    check(gap_m > ROBOT_SIDE_M and gap_m < 2.0, "easy: the gap passes a 0.6 m robot but is narrower than every other gap")
    check(not components_touching(maps["easy"][1], maps["easy"][2], li["R1"], li["R2"]),
          "easy: R1 and R2 are separate obstacles")
    check(components_touching(maps["hard"][1], maps["hard"][2], li["R1"], li["R2"]),
          "hard: R1 and R2 are fused into one obstacle (gap closed)")
    # robot-level view: geodesic distance in C-space between points either side of the gap
    ux, uy = (gq[0] - gp[0]) / gap_m, (gq[1] - gp[1]) / gap_m       # across the gap
    nx_, ny_ = -uy, ux                                             # along the gap axis
    if nx_ + ny_ < 0:
        nx_, ny_ = -nx_, -ny_                                      # point it towards the goal
    inner = (mid[0] - 2.0 * nx_, mid[1] - 2.0 * ny_)
    outer = (mid[0] + 2.0 * nx_, mid[1] + 2.0 * ny_)
    geo = {}
    for name in ("easy", "hard"):
        L, _ = shortest_path(cs[name], world_to_pix(*inner), world_to_pix(*outer))
        geo[name] = L
    print(f"  C-space path from the pocket side ({inner[0]:.2f}, {inner[1]:.2f}) to the far side "
          f"({outer[0]:.2f}, {outer[1]:.2f}) of the gap (4.0 m apart): easy {geo['easy']:.2f} m, "
          f"hard {geo['hard']:.2f} m")
    check(geo["easy"] is not None and geo["easy"] < 6.0, "easy: a robot fits through the gap")
    check(geo["hard"] is not None and geo["hard"] > 10.0, "hard: the robot must go round the fused obstacle")

    # -- (3) straight routes -----------------------------------------------------------
    print("\n[3] straight routes: 200 start points over the home zone x 25 random goal-zone points "
          "each (seed 1)")
    starts = home_starts(cs["easy"], 200, seed=1)
    rng = random.Random(2)
    goals = [[(rng.uniform(GOAL[0][0] + 0.5, GOAL[1][0] - 0.5), rng.uniform(GOAL[0][1] + 0.5, GOAL[1][1] - 0.5))
              for _ in range(25)] for _ in starts]
    frac = {}
    for name in ("easy", "hard"):
        bs, occ, labels = maps[name]
        right = {2 + i for i, b in enumerate(bs) if b.role == "right"}
        anyobs = {2 + i for i in range(len(bs))}
        masks = {"rh0": dilate_labels(labels, right, 0.0), "rh3": dilate_labels(labels, right, ROBOT_SIDE_M / 2),
                 "any0": dilate_labels(labels, anyobs, 0.0)}
        counts = {k: 0 for k in masks}
        total = 0
        free_at = clearance_fn(occ)
        met, trapped = 0, 0
        for s, gl in zip(starts, goals):
            for g in gl:
                total += 1
                for k, m in masks.items():
                    if segment_hits(m, s, g):
                        counts[k] += 1
                contact = first_contact(masks["rh0"], free_at, s, g)
                if contact is not None:
                    met += 1
                    if not greedy_rollout(free_at, contact)[0]:
                        trapped += 1
        frac[name] = {k: v / total for k, v in counts.items()}
        frac[name]["blocked"] = trapped / total
        print(f"  {name}: lines hitting the right-hand obstacle (R1, R2{', bridge' if name == 'hard' else ''}): "
              f"{100 * frac[name]['rh0']:.1f}% (centre line), {100 * frac[name]['rh3']:.1f}% "
              f"(0.6 m wide robot swept along it); hitting any boulder: {100 * frac[name]['any0']:.1f}%")
        print(f"        a greedy robot put where each of those {met} lines meets it and sliding on gets stuck "
              f"for {trapped} ({100 * trapped / max(1, met):.1f}%): {100 * frac[name]['blocked']:.1f}% "
              f"of all straight routes are blocked by it")
    check(0.40 <= frac["hard"]["rh0"] <= 0.60, "hard: the right-hand obstacle lies across ~50% of straight routes")
    check(frac["easy"]["blocked"] <= 0.02 < 0.15 <= frac["hard"]["blocked"],
          "easy: a robot meeting the right-hand pair always gets past it; hard: many are stuck")

    # -- (4) shortest paths -----------------------------------------------------------
    print("\n[4] shortest path home centre -> goal centre (8-connected Dijkstra on the dilated grid)")
    straight = math.hypot(GOAL_C[0] - HOME_C[0], GOAL_C[1] - HOME_C[1])
    sp = {}
    for name in ("easy", "hard"):
        L, path = shortest_path(cs[name], hp, gpx)
        sp[name] = (L, path)
        print(f"  {name}: {L:.2f} m (straight line {straight:.2f} m)")
    check(sp["easy"][0] is not None and sp["hard"][0] is not None, "both maps have a shortest path")

    # -- (5) greedy rollout (informational + sanity) ---------------------------------
    print("\n[5] greedy 'steer to goal centre, slide along obstacles' rollout from the 200 starts")
    res = {}
    for name in ("easy", "hard"):
        ok, stuck = 0, []
        free_at = clearance_fn(maps[name][1])
        for s in starts:
            good, end = greedy_rollout(free_at, s)
            if good:
                ok += 1
            else:
                stuck.append(end)
        res[name] = ok / len(starts)
        where = ""
        if stuck:
            mx = sum(p[0] for p in stuck) / len(stuck)
            my = sum(p[1] for p in stuck) / len(stuck)
            where = f"; the {len(stuck)} stuck robots end, on average, at ({mx:.1f}, {my:.1f})"
        print(f"  {name}: {100 * res[name]:.1f}% reach the goal zone{where}")
    check(res["easy"] >= 0.95, "easy: no significant dead ends (>= 95% of greedy rollouts succeed)")
    check(0.30 <= 1 - res["hard"] <= 0.70, "hard: roughly half the greedy rollouts are caught by the local minimum")

    # -- geometry table ----------------------------------------------------------------
    print("\ngeometry (world metres; centre, outer extent, rotation, solidity):")
    for b in hard_b:
        x0, x1, y0, y1 = b.extent()
        s = solidity(b)
        print(f"  {b.name:5s} centre ({b.cx:5.2f}, {b.cy:5.2f})  x {x0:5.2f}..{x1:5.2f}  "
              f"y {y0:5.2f}..{y1:5.2f}  size {x1 - x0:4.2f} x {y1 - y0:4.2f}  rot {b.rot_deg:5.1f}  "
              f"solidity {s:.3f}{'   (hard only)' if b is bridge else ''}")
    print("  closest boulder pairs: " + ", ".join(f"{a}-{b} {d:.2f} m" for d, a, b in pairs[:6]))

    print()
    if failures:
        print(f"{len(failures)} check(s) FAILED")
        return 1
    print("all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
