// Every message of the Arena wire protocol as a plain struct (PROTOCOL.md is the contract).
//
// Field names are the wire names. Units are SI and radians; angles are counter-clockwise (left)
// positive. Optional wire fields are std::optional; an absent field and a JSON null are the same.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "arena/protocol/constants.h"
#include "arena/protocol/crumbs.h"
#include "arena/protocol/error.h"

namespace arena::protocol {

/// A MAJOR.MINOR protocol version.
struct Version {
  int major = 0;
  int minor = 0;

  friend auto operator<=>(const Version&, const Version&) = default;
};

/// Parses "MAJOR.MINOR" (decimal digits, e.g. "1.0"); std::nullopt when the text is not of that form.
std::optional<Version> ParseVersion(std::string_view text);

/// True when a peer speaking version can talk to this build (same MAJOR).
inline bool IsCompatible(Version version) { return version.major == kVersionMajor; }

/// How the server paces ticks.
enum class Mode {
  kLockstep,  ///< the server waits for every live robot's demand each tick
  kRealtime,  ///< ticks follow the wall clock (times a speed-up factor)
};

/// Returns the wire spelling of a mode: "lockstep" or "realtime".
std::string_view ToString(Mode mode);

/// Parses a mode's wire spelling.
template <>
std::optional<Mode> FromString<Mode>(std::string_view text);

// server -> client

/// First line the server sends on every connection.
struct Hello {
  std::string protocol = std::string(kVersion);  ///< "MAJOR.MINOR"
  std::string server;                            ///< e.g. "arena-server 0.1.0"
  std::vector<std::string> capabilities;         ///< e.g. "lockstep", "crumbs", "laser"
  Mode mode = Mode::kLockstep;
  double tick_s = kTick_s;       ///< simulated time per tick, seconds
  int robots = 0;                ///< robots in the world, free or not
  std::vector<int> free_robots;  ///< ids nobody drives yet, ascending
  int crumb_port = 0;            ///< UDP port of the crumb channel, 0..65535
  std::string crumb_address;     ///< broadcast address of the crumb channel, e.g. "127.255.255.255"
  std::string run;               ///< run id; crumb datagrams carry it
  std::int64_t max_line_bytes = static_cast<std::int64_t>(kMaxLineBytes);

  friend bool operator==(const Hello&, const Hello&) = default;
};

/// Answer to a successful join.
struct Welcome {
  std::vector<int> robots;  ///< ids this connection now drives
  Mode mode = Mode::kLockstep;
  std::int64_t tick = 0;  ///< current tick
  std::string run;
  double deadline_s = 0.0;  ///< lockstep per-tick deadline, wall seconds; 0 in realtime
  std::string crumb_key;    ///< 64 hex digits that sign crumb datagrams (PROTOCOL.md, section 9); "" when absent
  std::string transport;    ///< "shm" when the server granted the shared-memory transport (PROTOCOL.md); "" otherwise

  friend bool operator==(const Welcome&, const Welcome&) = default;
};

/// One robot's readings for one tick; absent fields are sensors the robot lacks or that did not update.
struct Sensor {
  int robot = 0;
  std::int64_t tick = 0;
  double time_s = 0.0;                                     ///< simulated time at the end of the tick, seconds
  std::optional<std::array<double, 2>> position_m;         ///< position estimate (x, y), metres
  std::optional<double> heading_rad;                       ///< compass, (-pi, pi], 0 = +x
  std::optional<double> speed_mps;                         ///< forward speed, m/s
  std::optional<double> turn_rate_radps;                   ///< turn rate, rad/s, left positive
  std::optional<std::array<double, kSonarBeams>> sonar_m;  ///< ranges at kSonarAnglesDeg, metres
  std::optional<std::array<double, kLaserBeams>> laser_m;  ///< ranges, beam i at -90 + 0.5 i deg, metres; 5 Hz
  std::optional<std::array<bool, kRegionCount>> regions;   ///< inside each region detector; 5 Hz
  std::optional<double> home_bearing_rad;                  ///< bearing to home relative to the heading, left positive
  std::optional<double> goal_bearing_rad;  ///< bearing to the goal relative to the heading, left positive
  bool loaded = false;                     ///< carrying a unit of resource
  bool stalled = false;                    ///< pushing against something
  int deliveries = 0;                      ///< units delivered home so far
  bool failed = false;  ///< the robot has failed (since 1.2; on the wire only when true): its demands are refused
  std::optional<std::vector<DatagramId>> crumbs_due;  ///< lockstep: datagrams to apply first, canonical order

  friend bool operator==(const Sensor&, const Sensor&) = default;
};

/// A typed error; when fatal the server closes the session after sending it.
struct Error {
  ErrorCode code = ErrorCode::kInternal;  ///< a code this build does not know decodes as kInternal
  std::string message;
  std::optional<int> robot;  ///< the robot concerned, if any
  bool fatal = false;

  friend bool operator==(const Error&, const Error&) = default;
};

/// Answer to fetch: the requested datagrams the server holds.
struct Datagrams {
  std::vector<CrumbDatagram> items;

  friend bool operator==(const Datagrams&, const Datagrams&) = default;
};

/// The run is over; the server closes the session after this.
struct End {
  std::string reason;  ///< "time_limit", "goal_window", "shutdown", ...
  std::int64_t tick = 0;

  friend bool operator==(const End&, const End&) = default;
};

// client -> server

/// Claims robots: either the listed ids or the count lowest free ids; exactly one of the two is set.
struct Join {
  std::string protocol = std::string(kVersion);
  std::string name;                        ///< controller name, for logs and metrics
  std::optional<std::vector<int>> robots;  ///< distinct ids, at least one
  std::optional<int> count;                ///< >= 1
  std::string transport;                   ///< "shm" asks for the shared-memory transport; "" (or "socket"): none

  friend bool operator==(const Join&, const Join&) = default;
};

/// Speed and turn-rate demand for one robot, answering the sensor message of tick.
struct Demand {
  int robot = 0;
  std::int64_t tick = 0;                             ///< the sensor tick this answers
  double speed_mps = 0.0;                            ///< finite; the server clamps it to the robot's limits
  double turn_rate_radps = 0.0;                      ///< finite, left positive; clamped by the server
  std::optional<std::vector<CrumbDatagram>> crumbs;  ///< lockstep: datagrams sent while handling tick

  friend bool operator==(const Demand&, const Demand&) = default;
};

/// Asks the server for crumb datagrams the crumb channel lost (lockstep).
struct Fetch {
  std::vector<DatagramId> ids;

  friend bool operator==(const Fetch&, const Fetch&) = default;
};

/// Controller statistics the server copies into its metrics.
struct Report {
  int robot = 0;
  std::map<std::string, double> values;  ///< finite numbers by name

  friend bool operator==(const Report&, const Report&) = default;
};

/// Clean goodbye.
struct Bye {
  friend bool operator==(const Bye&, const Bye&) = default;
};

/// Any message the server sends.
using ServerMessage = std::variant<Hello, Welcome, Sensor, Error, Datagrams, End>;

/// Any message a client sends.
using ClientMessage = std::variant<Join, Demand, Fetch, Report, Bye>;

}  // namespace arena::protocol
