#include "arena/core/world.h"

#include <box2d/box2d.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstring>
#include <unordered_map>
#include <utility>

#include "arena/core/error.h"
#include "arena/core/ranger.h"
#include "arena/core/sensor_unit.h"
#include "arena/core/worker_pool.h"
#include "failures.h"
#include "free_motion.h"
#include "map_events.h"

namespace arena {

namespace {

b2Vec2 ToB2(const Vec2& v) { return b2Vec2(float(v.x()), float(v.y())); }

// part `part` of `parts` contiguous runs of `count` items, [begin, end), for one thread each
struct Run {
  size_t begin, end;
};
Run PartRun(size_t count, int part, size_t parts) { return {count * part / parts, count * (part + 1) / parts}; }

std::span<const int> PartOf(std::span<const int> order, int part, size_t parts) {
  const Run run = PartRun(order.size(), part, parts);
  return order.subspan(run.begin, run.end - run.begin);
}

// FNV-1a over raw bytes, for the state hash
struct Fnv {
  uint64_t h = 1469598103934665603ull;
  template <typename T>
  void Add(const T& v) {
    unsigned char bytes[sizeof(T)];
    std::memcpy(bytes, &v, sizeof(T));
    for (unsigned char b : bytes) h = (h ^ b) * 1099511628211ull;
  }
};

// Keeps each robot's count of touching contacts: Box2D calls BeginContact when a contact
// starts touching and EndContact when it stops or is destroyed touching. Robot bodies carry
// their index + 1 as user data, the map 0.
class TouchCounter final : public b2ContactListener {
 public:
  explicit TouchCounter(std::vector<int>& touching) : touching_(touching) {}
  void BeginContact(b2Contact* contact) override { Count(contact, +1); }
  void EndContact(b2Contact* contact) override { Count(contact, -1); }

 private:
  void Count(b2Contact* contact, int change) {
    for (b2Fixture* f : {contact->GetFixtureA(), contact->GetFixtureB()})
      if (const uintptr_t id = f->GetBody()->GetUserData().pointer) touching_[id - 1] += change;
  }
  std::vector<int>& touching_;
};

}  // namespace

World::World(WorldDef def, uint64_t seed) : def_(std::move(def)) {
  ValidateWorld(def_);
  substeps_ = EffectiveSubsteps(def_.physics, def_.robots.max_speed_mps);
  home_ = def_.ZoneIndex(def_.home_zone);
  goal_ = def_.ZoneIndex(def_.goal_zone);
  ranger_ = std::make_unique<Ranger>(def_.grid, 0.5 * def_.robots.footprint_m);
  robots_.resize(def_.robots.count);
  for (const SensorUnit* unit : SensorUnits())
    if (def_.robots.sensors.Has(unit->id)) carried_.push_back(unit);
  // stream 0 places the robots; stream i + 1 is robot i's noise
  Rng placement(seed, 0);
  for (int i = 0; i < def_.robots.count; ++i) noise_rng_.emplace_back(seed, uint64_t(i) + 1);
  nearby_.resize(EffectiveThreads(def_.physics, def_.robots.count));
  if (nearby_.size() > 1) pool_ = std::make_unique<WorkerPool>(int(nearby_.size()));
  PlaceRobots(placement);
  BuildPhysics();
  if (def_.failures.any())
    failures_ = std::make_unique<FailureClock>(def_.failures, def_.robots.count, def_.physics.tick_s, seed);
  if (!def_.map_events.empty()) map_events_ = std::make_unique<MapEventQueue>(def_.map_events, def_.physics.tick_s);
  ApplyFailures();
  ApplyMapEvents();
  UpdateSensors();
  UpdateTask();
}

World::~World() = default;

void World::PlaceRobots(Rng& rng) {
  const RobotsDef& rd = def_.robots;
  const double half = 0.5 * rd.footprint_m;
  if (!rd.poses.empty()) {
    for (size_t i = 0; i < rd.poses.size(); ++i) {
      robots_[i].position_m = rd.poses[i].head<2>();
      robots_[i].angle_rad = WrapAngle(rd.poses[i].z());
    }
    return;
  }
  if (rd.count == 0) return;  // no start zone needed (nor perhaps present)
  const Rect zone = def_.zones[def_.ZoneIndex(rd.start_zone)].rect;
  const double reach = half * std::numbers::sqrt2;  // a square of any heading fits in this circle
  const Vec2 lo = zone.min_m + Vec2(reach, reach), hi = zone.max_m - Vec2(reach, reach);
  if (lo.x() > hi.x() || lo.y() > hi.y())
    throw LoadError(def_.source, "start zone '" + rd.start_zone + "' is smaller than a robot");
  const OccupancyGrid& g = def_.grid;
  auto clear_of_walls = [&](const Vec2& p) {
    const int r = int(std::ceil(reach / g.resolution_m)) + 1;
    const Vec2 c = (p - g.origin_m) / g.resolution_m;
    const int cx = int(std::floor(c.x())), cy = int(std::floor(c.y()));
    for (int y = cy - r; y <= cy + r; ++y)
      for (int x = cx - r; x <= cx + r; ++x)
        if (g.Occupied(x, y) && (g.CellCenter(x, y) - p).norm() < reach + g.resolution_m) return false;
    return true;
  };
  // placed robots bucketed by cell: squares further apart than their circumcircles cannot
  // overlap, so with cells that wide only the 3x3 cells around a draw hold candidates
  const double margin_half = half * 1.02;
  const double cell_m = 2.0 * std::numbers::sqrt2 * margin_half * (1.0 + 1e-9);
  auto cell_of = [&](const Vec2& p) {
    return std::pair{int64_t(std::floor((p.x() - lo.x()) / cell_m)), int64_t(std::floor((p.y() - lo.y()) / cell_m))};
  };
  auto key = [](int64_t cx, int64_t cy) { return (uint64_t(cx) << 32) ^ uint64_t(uint32_t(cy)); };
  std::unordered_map<uint64_t, std::vector<int>> placed_in;
  auto overlaps_placed = [&](const Vec2& p, double a) {
    const auto [cx, cy] = cell_of(p);
    for (int64_t y = cy - 1; y <= cy + 1; ++y)
      for (int64_t x = cx - 1; x <= cx + 1; ++x) {
        const auto it = placed_in.find(key(x, y));
        if (it == placed_in.end()) continue;
        for (int j : it->second)
          if (SquaresOverlap(p, a, robots_[j].position_m, robots_[j].angle_rad, margin_half)) return true;
      }
    return false;
  };
  // rejection sampling of non-overlapping poses with random headings
  const int kAttemptsPerRobot = 20000;
  for (int i = 0; i < rd.count; ++i) {
    bool placed = false;
    for (int attempt = 0; attempt < kAttemptsPerRobot && !placed; ++attempt) {
      const Vec2 p(rng.Uniform(lo.x(), hi.x()), rng.Uniform(lo.y(), hi.y()));
      const double a = rng.Uniform(-std::numbers::pi, std::numbers::pi);
      if (!clear_of_walls(p) || overlaps_placed(p, a)) continue;
      robots_[i].position_m = p;
      robots_[i].angle_rad = a;
      const auto [cx, cy] = cell_of(p);
      placed_in[key(cx, cy)].push_back(i);
      placed = true;
    }
    if (!placed)
      throw LoadError(def_.source, "cannot place " + std::to_string(rd.count) + " robots of " +
                                       std::to_string(rd.footprint_m) + " m without overlap in zone '" + rd.start_zone +
                                       "' (placed " + std::to_string(i) + ")");
  }
}

void World::BuildPhysics() {
  physics_ = std::make_unique<b2World>(b2Vec2(0.0f, 0.0f));
  // robots move well under a wall's thickness per substep: no time-of-impact sweeps needed
  physics_->SetContinuousPhysics(false);
  // nothing applies forces (velocity follows the demands): no need to clear them each step
  physics_->SetAutoClearForces(false);
  touching_.assign(robots_.size(), 0);
  touch_counter_ = std::make_unique<TouchCounter>(touching_);
  physics_->SetContactListener(touch_counter_.get());
  BuildGround();

  // the robots: dynamic squares driven by velocity each substep
  const float half = float(0.5 * def_.robots.footprint_m);
  b2PolygonShape square;
  square.SetAsBox(half, half);
  b2FixtureDef body_fixture;
  body_fixture.shape = &square;
  body_fixture.density = 1.0f;
  body_fixture.friction = float(def_.physics.friction);
  for (const RobotState& r : robots_) {
    b2BodyDef bd;
    bd.type = b2_dynamicBody;
    // no sleep: Box2D would skip a resting body, which the free robots' path (StepAlone) does not
    bd.allowSleep = false;
    // outside the solve until the first step finds it is not free: disabling a body scans
    // Box2D's buffer of moved proxies, which holds every fixture until that step
    bd.enabled = false;
    bd.position = ToB2(r.position_m);
    bd.angle = float(r.angle_rad);
    bd.userData.pointer = bodies_.size() + 1;
    b2Body* body = physics_->CreateBody(&bd);
    body->CreateFixture(&body_fixture);
    bodies_.push_back(body);
    free_bodies_.push_back(Detach(*body));
    const b2Rot& q = body->GetTransform().q;
    targets_.push_back({r.position_m, q.c, q.s});
  }
  in_solve_.assign(robots_.size(), 0);
  b2BodyDef flag_def;
  new_contacts_flag_ = physics_->CreateBody(&flag_def);
}

void World::JoinSolve(int robot) {
  if (in_solve_[robot]) return;
  Reattach(free_bodies_[robot], *bodies_[robot]);
  bodies_[robot]->SetEnabled(true);
  in_solve_[robot] = 1;
}

void World::LeaveSolve(int robot) {
  if (!in_solve_[robot]) return;
  bodies_[robot]->SetEnabled(false);
  free_bodies_[robot] = Detach(*bodies_[robot]);
  in_solve_[robot] = 0;
}

FreeBody World::MotionOf(int robot) const { return in_solve_[robot] ? Detach(*bodies_[robot]) : free_bodies_[robot]; }

void World::BuildGround() {
  if (ground_) physics_->DestroyBody(ground_);
  const OccupancyGrid& g = def_.grid;
  // the map: one static body, occupied cells merged into rectangles, plus a frame outside
  b2BodyDef ground_def;
  b2Body* ground = ground_ = physics_->CreateBody(&ground_def);
  b2FixtureDef wall;
  wall.friction = float(def_.physics.friction);
  auto add_box = [&](const Vec2& min, const Vec2& max) {
    b2PolygonShape box;
    const Vec2 c = 0.5 * (min + max), h = 0.5 * (max - min);
    box.SetAsBox(float(h.x()), float(h.y()), ToB2(c), 0.0f);
    wall.shape = &box;
    ground->CreateFixture(&wall);
  };
  // Box2D's broad phase inserts fixtures one by one into its AABB tree: in row order the
  // tree comes out poor (4x the node perimeter) and every query costs more; in Z-order
  // it is near what a bulk build gives (bench/README.md)
  std::vector<CellRect> rects = MergeOccupiedCells(g);
  std::ranges::sort(rects, {},
                    [](const CellRect& r) { return MortonKey(uint32_t(r.x0 + r.x1), uint32_t(r.y0 + r.y1)); });
  for (const CellRect& r : rects)
    add_box(g.origin_m + g.resolution_m * Vec2(r.x0, r.y0), g.origin_m + g.resolution_m * Vec2(r.x1, r.y1));
  const Rect b = g.Bounds();
  const double t = 1.0;
  add_box({b.min_m.x() - t, b.min_m.y() - t}, {b.max_m.x() + t, b.min_m.y()});
  add_box({b.min_m.x() - t, b.max_m.y()}, {b.max_m.x() + t, b.max_m.y() + t});
  add_box({b.min_m.x() - t, b.min_m.y()}, {b.min_m.x(), b.max_m.y()});
  add_box({b.max_m.x(), b.min_m.y()}, {b.max_m.x() + t, b.max_m.y()});
}

void World::ApplyFailures() {
  if (!failures_) return;
  failures_->Due(tick_, fail_now_, repair_now_);
  // a failed robot is a static body: it stops where it is and others cannot push it
  for (int i : repair_now_) {
    robots_[i].failed = false;
    bodies_[i]->SetType(b2_dynamicBody);
    bodies_[i]->SetAwake(true);
    ++disruptions_.repairs;
  }
  for (int i : fail_now_) {
    RobotState& r = robots_[i];
    r.failed = true;
    JoinSolve(i);  // an obstacle the others collide with
    r.demand_speed_mps = r.demand_turn_radps = 0.0;
    bodies_[i]->SetLinearVelocity(b2Vec2(0.0f, 0.0f));
    bodies_[i]->SetAngularVelocity(0.0f);
    bodies_[i]->SetType(b2_staticBody);
    ++disruptions_.failures;
  }
}

void World::ApplyMapEvents() {
  if (!map_events_) return;
  const OccupancyGrid& g = def_.grid;
  // a closing event waits while any robot's circumscribed circle reaches its cells
  const double reach = 0.5 * def_.robots.footprint_m * std::numbers::sqrt2;
  auto in_way = [&](const CellRect& c) {
    const Vec2 lo = g.origin_m + g.resolution_m * Vec2(c.x0, c.y0), hi = g.origin_m + g.resolution_m * Vec2(c.x1, c.y1);
    for (const RobotState& r : robots_) {
      const Vec2 nearest = r.position_m.cwiseMax(lo).cwiseMin(hi);
      if ((nearest - r.position_m).norm() < reach) return true;
    }
    return false;
  };
  const size_t before = map_events_->pending();
  if (!map_events_->Apply(tick_, def_.grid, in_way)) {
    disruptions_.map_events += int(before - map_events_->pending());
    return;
  }
  disruptions_.map_events += int(before - map_events_->pending());
  // the physics, every range sensor and the pictures read the changed grid from this tick on
  BuildGround();
  ranger_ = std::make_unique<Ranger>(def_.grid, 0.5 * def_.robots.footprint_m);
  ranger_->SetTargets(targets_);
  ranger_has_targets_ = true;
}

size_t World::pending_map_events() const { return map_events_ ? map_events_->pending() : 0; }

bool World::SetDemand(int robot, double speed_mps, double turn_rate_radps) {
  RobotState& r = robots_.at(robot);
  if (r.failed) return false;
  if (!std::isfinite(speed_mps) || !std::isfinite(turn_rate_radps)) return false;
  const double vmax = def_.robots.max_speed_mps, wmax = def_.robots.max_turn_rate_radps;
  r.demand_speed_mps = std::clamp(speed_mps, -vmax, vmax);
  r.demand_turn_radps = std::clamp(turn_rate_radps, -wmax, wmax);
  return r.demand_speed_mps == speed_mps && r.demand_turn_radps == turn_rate_radps;
}

void World::SetBroken(int robot) {
  RobotState& r = robots_.at(robot);
  r.broken = true;
  r.demand_speed_mps = r.demand_turn_radps = 0.0;
}

void World::Step() {
  using Clock = std::chrono::steady_clock;
  const auto started = Clock::now();
  const PhysicsDef& p = def_.physics;
  const float dt = float(p.tick_s / substeps_);
  beside_box2d_ = {};
  FindFree();
  bool any_free = false;
  for (size_t i = 0; i < robots_.size(); ++i) {
    const bool solved = !(p.free_kinematics && free_[i]);
    if (solved)
      JoinSolve(int(i));
    else
      LeaveSolve(int(i));
    any_free = any_free || !solved;
  }
  ++tick_;
  MoveFreeRobots(dt);
  if (SensesBesideBox2D()) {
    // the free robots' squares are this tick's, the solved robots' still the last tick's
    ranger_->SetTargets(targets_);
    ranger_has_targets_ = true;
    StepAndSense(dt, any_free);
    step_times_.physics_s = std::chrono::duration<double>(box2d_done_ - started).count();
    step_times_.sensors_s = std::chrono::duration<double>(Clock::now() - box2d_done_).count();
    return;
  }
  StepSolved(dt, any_free);
  MeasureSolvedMotion();
  const auto stepped = Clock::now();
  ApplyFailures();
  ApplyMapEvents();
  UpdateSensors();
  UpdateTask();
  step_times_ = {std::chrono::duration<double>(stepped - started).count(),
                 std::chrono::duration<double>(Clock::now() - stepped).count()};
}

void World::MoveFreeRobots(float dt) {
  // robots visited in index order: their motion reads and writes their own state only, so the
  // arrays stream through the cache; all of a robot's substeps are taken at once, and runs of
  // robots may move on different threads (from as many robots as FindFree splits)
  const size_t robots = robots_.size(), parts = FreeRobotParts(robots);
  std::vector<int64_t> stalled(parts, 0);
  auto move = [&](int part) {
    int64_t n = 0;  // counted here, written once: the threads' counts share a cache line
    const Run run = PartRun(robots, part, parts);
    for (int i = int(run.begin); i < int(run.end); ++i) {
      if (in_solve_[i]) continue;
      const RobotState& r = robots_[i];
      const bool stopped = r.broken || r.failed;
      const float v = stopped ? 0.0f : float(r.demand_speed_mps);
      const float w = stopped ? 0.0f : float(r.demand_turn_radps);
      for (int s = 0; s < substeps_; ++s) StepAlone(free_bodies_[i], v, w, dt);
      n += MeasureMotion(i);
    }
    stalled[part] = n;
  };
  if (parts > 1)
    pool_->Run(move);
  else
    move(0);
  for (const int64_t n : stalled) task_.stalled_robot_ticks += n;
  ranger_has_targets_ = false;
}

void World::StepSolved(float dt, bool any_free) {
  const PhysicsDef& p = def_.physics;
  // velocity follows the demand at every substep
  for (int s = 0; s < substeps_; ++s) {
    if (any_free) new_contacts_flag_->SetTransform(b2Vec2_zero, 0.0f);
    for (size_t i = 0; i < robots_.size(); ++i) {
      if (!in_solve_[i]) continue;
      const RobotState& r = robots_[i];
      const bool stopped = r.broken || r.failed;
      const float v = stopped ? 0.0f : float(r.demand_speed_mps);
      const float w = stopped ? 0.0f : float(r.demand_turn_radps);
      b2Body* body = bodies_[i];
      const b2Rot& q = body->GetTransform().q;  // cos and sin of the body's angle, as Box2D keeps them
      body->SetLinearVelocity(b2Vec2(v * q.c, v * q.s));
      body->SetAngularVelocity(w);
    }
    physics_->Step(dt, p.velocity_iterations, p.position_iterations);
  }
}

void World::MeasureSolvedMotion() {
  for (size_t i = 0; i < robots_.size(); ++i)
    if (in_solve_[i]) task_.stalled_robot_ticks += MeasureMotion(int(i));
  ranger_has_targets_ = false;
}

bool World::MeasureMotion(int i) {
  const PhysicsDef& p = def_.physics;
  // measured motion over the tick: what the wheel encoders report
  RobotState& r = robots_[i];
  const FreeBody body = MotionOf(i);
  const Vec2 pos(body.xf.p.x, body.xf.p.y);
  const double angle = body.angle;
  const Vec2 moved = pos - r.position_m;
  const double turned = WrapAngle(angle - r.angle_rad);
  // the robot's square as the sensors see it: Box2D's own rotation, no trigonometry
  RangeTarget& square = targets_[i];
  const b2Rot& q = body.xf.q;
  const Vec2 was(square.cos_a, square.sin_a), now(q.c, q.s);
  square = {pos, q.c, q.s};
  // speed along the mean heading of the tick, which the sum of the two headings points
  // along (a tick never turns half a circle)
  const Vec2 mean = was + now;
  const double mean_norm = mean.norm();
  const Vec2 along = mean_norm > 1e-9 ? Vec2(mean / mean_norm) : Heading(r.angle_rad + 0.5 * turned);
  r.encoder_speed_mps = moved.dot(along) / p.tick_s;
  r.encoder_turn_radps = turned / p.tick_s;
  r.odometer_m += moved.norm();
  r.position_m = pos;
  r.angle_rad = WrapAngle(angle);
  // odometric drift: a random walk whose variance grows with the distance travelled
  if (def_.noise.drift_m_per_sqrt_m > 0) {
    const double step = def_.noise.drift_m_per_sqrt_m * std::sqrt(moved.norm());
    r.drift_m += step * Vec2(noise_rng_[i].Normal(), noise_rng_[i].Normal());
  }
  r.stalled = touching_[i] > 0;
  return r.stalled;
}

bool World::SensesBesideBox2D() const {
  // map events may change what every robot senses, after the physics
  if (!pool_ || robots_.size() < kBesideBox2DRobots || pending_map_events() > 0) return false;
  return DueRange_m() > 0;
}

double World::DueRange_m() const {
  double range = 0;
  for (const SensorUnit* unit : carried_)
    if (unit->ranges && tick_ % unit->period_ticks == 0) range = std::max(range, unit->range_m);
  return range;
}

void World::StepAndSense(float dt, bool any_free) {
  // a robot that no solved robot can be seen from, before or after Box2D's step, reads the same
  // while Box2D steps as after: the sonar and laser see robots within their range plus a square's
  // reach (and a centimetre for rounding)
  const double seen_m = DueRange_m() + 0.5 * def_.robots.footprint_m * std::numbers::sqrt2 + 0.01;
  auto mark_solved = [&] {
    mask_.Reset(def_.grid.Bounds());
    for (size_t j = 0; j < robots_.size(); ++j)
      if (in_solve_[j]) mask_.Mark(targets_[j].center_m, seen_m);
  };
  mark_solved();
  ready_.clear();
  for (const int i : ranger_->TargetsInBucketOrder())
    if (!in_solve_[i] && mask_.Clear(robots_[i].position_m)) ready_.push_back(i);
  ready_noise_.resize(ready_.size());
  for (size_t k = 0; k < ready_.size(); ++k) ready_noise_[k] = noise_rng_[ready_[k]];
  StartReadings();
  // part 0 steps Box2D (and measures the solved robots' motion) while part 1 senses; then both
  // take the ready robots that are left, a run at a time
  std::atomic<size_t> next{0};
  pool_->Run([&](int part) {
    if (part == 0) {
      StepSolved(dt, any_free);
      MeasureSolvedMotion();
      box2d_done_ = std::chrono::steady_clock::now();
    }
    for (size_t begin; (begin = next.fetch_add(kSenseRun)) < ready_.size();)
      Sense(std::span<const int>(ready_).subspan(begin, std::min(kSenseRun, ready_.size() - begin)), part);
  });
  ApplyFailures();
  // no map event to apply: this path runs only with none pending (SensesBesideBox2D)
  // where a solved robot came into sight of a ready one, that one reads again, from the same noise
  mark_solved();
  sensed_.assign(robots_.size(), 0);
  for (size_t k = 0; k < ready_.size(); ++k) {
    const int i = ready_[k];
    if (mask_.Clear(robots_[i].position_m))
      sensed_[i] = 1;
    else
      noise_rng_[i] = ready_noise_[k];
  }
  ranger_->SetTargets(targets_);
  ranger_has_targets_ = true;
  visit_order_.clear();
  for (const int i : ranger_->TargetsInBucketOrder())
    if (!sensed_[i]) visit_order_.push_back(i);
  beside_box2d_ = {.sensed = ready_.size(), .sensed_again = ready_.size() + visit_order_.size() - robots_.size()};
  pool_->Run([&](int part) { Sense(PartOf(visit_order_, part, nearby_.size()), part); });
  FinishReadings();
  UpdateTask();
}

size_t World::FreeRobotParts(size_t robots) const {
  return pool_ && robots >= kFreeRobotsPerThread * nearby_.size() ? nearby_.size() : 1;
}

void World::FindFree() {
  if (!ranger_has_targets_) {
    ranger_->SetTargets(targets_);
    ranger_has_targets_ = true;
  }
  // a solved robot moves at most its top speed, and pushes (Box2D's solver trading impulses,
  // its position correction) add a little: half again and 5 cm, checked by
  // FreeMotion.FreeRobotsTouchNothingInTheirTick in crowds at the paper worlds' speed
  const double lead_s = def_.physics.tick_s * (substeps_ - 1) / substeps_;
  const FreeMotionBounds bounds{.circumradius_m = 0.5 * def_.robots.footprint_m * std::numbers::sqrt2,
                                .lead_s = lead_s,
                                .solved_reach_m = lead_s > 0 ? 1.5 * def_.robots.max_speed_mps * lead_s + 0.05 : 0.0};
  free_.resize(robots_.size());
  // in the ranger's bucket order, so that neighbours read the same part of the clearance field;
  // on the sensing threads when each has enough robots to repay its wake-up
  const std::span<const int> order = ranger_->TargetsInBucketOrder();
  const size_t parts = FreeRobotParts(order.size());
  auto decide = [&](int part) {
    FindFreeRobots(*ranger_, targets_, robots_, bounds, PartOf(order, part, parts), free_);
  };
  if (parts > 1)
    pool_->Run(decide);
  else
    decide(0);
}

void World::UpdateSensors() {
  const bool ranging = DueRange_m() > 0;
  if (ranging && !ranger_has_targets_) {
    ranger_->SetTargets(targets_);
    ranger_has_targets_ = true;
  }
  // each robot's readings depend on its own state and generator only, so any visiting order
  // gives the same readings; the ranger's bucket order keeps the map it reads in cache
  visit_order_.resize(robots_.size());
  if (ranging)
    std::ranges::copy(ranger_->TargetsInBucketOrder(), visit_order_.begin());
  else
    for (size_t i = 0; i < robots_.size(); ++i) visit_order_[i] = int(i);
  StartReadings();
  // each thread reads one contiguous run of the visiting order
  auto read_part = [&](int part) { Sense(PartOf(visit_order_, part, nearby_.size()), part); };
  if (pool_)
    pool_->Run(read_part);
  else
    read_part(0);
  FinishReadings();
}

void World::StartReadings() {
  for (RobotState& r : robots_) {
    r.reading.tick = tick_;
    r.reading.time_s = time_s();
  }
}

void World::Sense(std::span<const int> order, int part) {
  // unit by unit: a robot's units still read (and draw its noise) in registry order, so any
  // split of the robots gives the same readings
  const SensorContext ctx{.def = def_,
                          .ranger = *ranger_,
                          .robots = robots_,
                          .order = order,
                          .squares = targets_,
                          .noise = noise_rng_,
                          .nearby = nearby_[part],
                          .home_zone = home_,
                          .goal_zone = goal_,
                          .position_sigma_m = std::sqrt(def_.noise.position_variance_m2)};
  for (const SensorUnit* unit : carried_)
    if (tick_ % unit->period_ticks == 0) unit->update(ctx);
}

void World::FinishReadings() {
  for (const SensorUnit* unit : carried_) {
    const bool due = tick_ % unit->period_ticks == 0;
    if (unit->fresh)
      for (RobotState& r : robots_) r.reading.*unit->fresh = due;
  }
}

void World::UpdateTask() {
  for (size_t i = 0; i < robots_.size(); ++i) {
    RobotState& r = robots_[i];
    const bool in_home = home_ >= 0 && def_.zones[home_].rect.Contains(r.position_m);
    const bool in_goal = goal_ >= 0 && def_.zones[goal_].rect.Contains(r.position_m);
    // entering the goal unloaded loads a unit; entering home loaded delivers it
    if (in_goal && !r.loaded) {
      r.loaded = true;
      if (!task_.first_goal_s) {
        task_.first_goal_s = time_s();
        task_.first_goal_robot = int(i);
      }
    } else if (in_home && r.loaded) {
      r.loaded = false;
      ++r.deliveries;
      ++task_.deliveries;
    }
  }
}

uint64_t World::StateHash() const {
  Fnv f;
  f.Add(tick_);
  for (size_t i = 0; i < robots_.size(); ++i) {
    const FreeBody b = MotionOf(int(i));
    const RobotState& r = robots_[i];
    f.Add(b.xf.p.x);
    f.Add(b.xf.p.y);
    f.Add(b.angle);
    f.Add(b.velocity.x);
    f.Add(b.velocity.y);
    f.Add(b.turn);
    f.Add(r.loaded);
    f.Add(r.deliveries);
    f.Add(r.drift_m.x());
    f.Add(r.drift_m.y());
    f.Add(r.reading.position_m.x());
    f.Add(r.reading.position_m.y());
    f.Add(noise_rng_[i].StateDigest());
    if (failures_) f.Add(r.failed);
  }
  if (map_events_) f.Add(map_events_->pending());
  f.Add(task_.deliveries);
  return f.h;
}

}  // namespace arena

// Box2D 2.4's profiling clock, replaced. b2World::Step and every island's solve time their
// phases for b2World::GetProfile (7 gettimeofday calls per island, and every free robot is an
// island): at 1,000 robots that was 12% of Box2D's step (bench/README.md), for figures Arena
// never reads. Debian's libbox2d calls these through its PLT, so the executable's definitions
// take their place (ELF symbol interposition, as for malloc); where they did not, only the speed
// would differ. World.BoxProfileClockIsNotRead checks that they are in effect, and says why no
// Box2D option, wrapper or rebuild does this instead.
b2Timer::b2Timer() : m_start_sec(0), m_start_usec(0) {}
void b2Timer::Reset() {}
float b2Timer::GetMilliseconds() const { return 0.0f; }
