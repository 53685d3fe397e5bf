# Arena 'hard' environment (paper 5.2.1): as easy, narrow gap on the right closed (a dead end); from scripts/make_maps.py
map:
  image: hard.png          # black = occupied, white = free
  resolution_m: 1.0        # metres per pixel (fuzz/maps: 34 px = 34 m)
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
  # the paper's Directed robots reach the goal ~33 m away in about 10 s (section 5.3.2),
  # which needs about 3.5 m/s: faster than a Pioneer, so these worlds raise the limit
  max_speed_mps: 4.0
