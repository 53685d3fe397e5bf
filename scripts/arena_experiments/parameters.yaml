# Every parameter of the world, the robots and the three controllers that the paper states or
# leaves open: default, unit, range, and provenance. scripts/tests/test_parameters.py checks the
# defaults against the real ones (arena-controller --help, the Python controller's argparse
# defaults, server/include/arena/core/world_def.h, maps/*.yaml), so this table cannot drift.
#
# provenance.kind:
#   paper     stated by the paper (source: the section)
#   hardware  a Pioneer 2-DX / SICK figure (source: the device)
#   derived   computed from a number the paper states (source: the derivation); "fitted: true"
#             when the number is one of the paper's results (then the default was chosen to
#             reproduce that result, and the sensitivity study must show what it does)
#   ours      a free choice (why: the reason)
# range: the values the sensitivity study sweeps (one at a time around the defaults).
# affects: the controllers whose behaviour the parameter changes (the others reuse the
#   baseline trials).

world:
  - name: arena_side
    key: map (333 px x resolution_m)
    default: 33.33
    unit: m
    provenance: {kind: paper, source: "5.2.1: square environments of side 33.33 m"}
  - name: footprint
    key: robots.footprint_m
    default: 0.6
    unit: m
    provenance: {kind: paper, source: "5.2.1: robots are 0.6 m square"}
  - name: zone_side
    key: zones (home, goal)
    default: 5.0
    unit: m
    provenance: {kind: paper, source: "5.2.1: home and goal squares of side 5 m"}
  - name: tick
    key: physics.tick_s
    default: 0.1
    unit: s
    provenance: {kind: paper, source: "3: sensor messages at 10 Hz"}
  - name: world_max_speed
    key: robots.max_speed_mps
    default: 1.6
    unit: m/s
    provenance: {kind: hardware, source: "Pioneer 2-DX top speed (the simulator's default)"}
  - name: maps_max_speed
    key: maps/*.yaml robots.max_speed_mps
    default: 4.0
    unit: m/s
    provenance: {kind: derived, fitted: true,
                 source: "5.3.2: Directed reaches the goal in about 10 s; the home-goal route is about 33-42 m, so about 3.5 m/s is needed; the maps raise the speed limit to 4 m/s so that the controller's --speed can reach it"}
  - name: max_turn_rate
    key: robots.max_turn_rate_radps
    default: 5.236
    unit: rad/s
    provenance: {kind: hardware, source: "Pioneer 2-DX top turn rate, 300 deg/s"}

experiment:
  - name: window
    key: scripts/reproduce --window
    default: 120.0
    unit: s
    provenance: {kind: paper, source: "5.2.2: the simulation runs for another two minutes after the first goal"}
  - name: time_limit
    key: arena-trial --time-limit, scripts/reproduce --time-limit
    default: 720.0
    unit: s
    provenance: {kind: ours, why: "600 s for a first goal plus the 120 s window, so that every trial whose first goal comes within 600 s completes its window; a trial that does not says window_complete: false and is flagged, not scored 0"}
  - name: seeds
    key: scripts/reproduce --seeds
    default: 12
    unit: trials per cell
    provenance: {kind: paper, source: "5.2.2: twelve trials for each combination"}

controller:
  - name: speed
    flag: --speed
    default: 4.0
    unit: m/s
    range: [1.6]
    affects: [random, directed, ant]
    provenance: {kind: derived, fitted: true,
                 source: "5.3.2 (Figure 5): Directed's first goal in about 10 s needs about 3.5 m/s; 1.6 m/s is the Pioneer 2-DX's top speed (preset paper-text)"}
  - name: max_turn
    flag: --max-turn
    default: 5.0
    unit: rad/s
    range: [2.5]
    affects: [random, directed, ant]
    provenance: {kind: ours, why: "just under the Pioneer's 5.236 rad/s limit"}
  - name: heading_tolerance
    flag: --heading-tolerance
    default: 0.25
    unit: rad
    range: [0.1, 0.5]
    affects: [random, directed, ant]
    provenance: {kind: ours, why: "'until the heading error is small' (5.1); about 15 degrees"}
  - name: heading_gain
    flag: --heading-gain
    default: 3.0
    unit: 1/s
    range: [1.5, 6.0]
    affects: [directed, ant]
    provenance: {kind: ours, why: "proportional correction while moving straight; a free choice"}
  - name: obstacle_near
    flag: --obstacle-near
    default: 1.0
    unit: m
    range: [0.6, 1.5]
    affects: [random, directed, ant]
    provenance: {kind: ours, why: "RandomWalk's 'obstacle nearby'; about one and a half robot lengths"}
  - name: avoid_range
    flag: --avoid-range
    default: 1.5
    unit: m
    range: [1.0, 2.0]
    affects: [directed, ant]
    provenance: {kind: ours, why: "SteerToAvoid's 'obstacle to the left/right' on the +-15/30 degree beams"}
  - name: side_range
    flag: --side-range
    default: 0.7
    unit: m
    range: [0.5, 1.0]
    affects: [directed, ant]
    provenance: {kind: ours, why: "SteerToAvoid on the +-90 degree beams: a wall alongside"}
  - name: stop_range
    flag: --stop-range
    default: 0.8
    unit: m
    range: [0.6, 1.2]
    affects: [directed, ant]
    provenance: {kind: ours, why: "SteerToAvoid's 'obstacle close in front, stop'; the sonar's minimum range is 0.5 m"}
  - name: avoid_turn
    flag: --avoid-turn
    default: 2.5
    unit: rad/s
    range: [1.5, 4.0]
    affects: [directed, ant]
    provenance: {kind: ours, why: "half the fastest turn"}
  - name: avoid_speed
    flag: --avoid-speed
    default: 0.5
    unit: fraction of --speed
    range: [0.0, 1.0]
    affects: [directed, ant]
    provenance: {kind: derived, fitted: true,
                 source: "a robot that steers keeps at least this fraction of cruise speed; chosen with --speed so that Directed's first goal comes near Figure 5's 10 s (5.3.2); --steer-stop (preset paper-text) follows 5.1's words instead"}
  - name: steer_stop
    flag: --steer-stop
    default: false
    unit: bool
    range: [true]
    affects: [directed, ant]
    provenance: {kind: ours, why: "the paper's words (5.1: 'it is common for the robot to stop facing an obstacle') suggest a SteerToAvoid that stops to steer; our default steers while moving (--avoid-speed), fitted with --speed to Figure 5; both are kept as presets"}
  - name: slow_speed
    flag: --slow-speed
    default: 0.15
    unit: m/s
    range: [0.05, 0.3]
    affects: [directed, ant]
    provenance: {kind: ours, why: "Frustration's 'speed very low' (5.1)"}
  - name: patience
    flag: --patience
    default: 1.0
    unit: s
    range: [0.5, 3.0]
    affects: [directed, ant]
    provenance: {kind: ours, why: "Frustration's 'for a short time' (5.1)"}
  - name: frustration_latch
    flag: --frustration-latch
    default: 3.0
    unit: s
    range: [1.5, 6.0]
    affects: [directed, ant]
    provenance: {kind: paper, source: "5.1: perform RandomWalk for 3 seconds"}
  - name: crumb_interval
    flag: --crumb-interval
    default: 0.5
    unit: s
    range: [0.25, 1.0]
    affects: [ant]
    provenance: {kind: ours, why: "'at regular time intervals' (4); one crumb per 2 m at 4 m/s, the crumb radius"}
  - name: crumb_radius
    flag: --crumb-radius
    default: 2.0
    unit: m
    range: [1.0, 3.0, 5.0]
    affects: [ant]
    provenance: {kind: ours, why: "'within a threshold radius' (4); the width of a gap between boulders (>= 2 m on our maps)"}
  - name: crumb_lifetime
    flag: --crumb-lifetime
    default: 20.0
    unit: s
    range: [10.0, 40.0, 60.0]
    affects: [ant]
    provenance: {kind: paper, source: "4: a crumb stays on the global crumb list for a short time (we used 20 seconds)"}
  - name: crumb_lifetime_from
    flag: --crumb-lifetime-from
    default: announce
    unit: announce | drop
    range: [drop]
    affects: [ant]
    provenance: {kind: ours, why: "the paper's crumb 'stays on the global crumb list' 20 s, which starts when it is announced; counting from when it was dropped (its timestamp) is the other reading"}
  - name: announce_span
    flag: --announce-span
    default: 300.0
    unit: s of path
    range: [60.0, 150.0]
    affects: [ant]
    provenance: {kind: ours, why: "the paper announces the complete private list (4); ours announces the crumbs of the last 300 s of path (600 crumbs at 0.5 s), so that a lockstep demand's datagram copies fit in one 64 KB line"}

# Named sets of controller flags. paper-figures is the binaries' default; paper-text follows the
# paper's words and the hardware where the defaults were fitted to Figure 5.
presets:
  paper-figures: {}
  paper-text: {speed: 1.6, steer_stop: true}
