# Writes the C++ header of protocol/constants.json: cmake -DIN=<json> -DOUT=<header> -P GenerateConstants.cmake
file(READ "${IN}" json)

function(get_value out)
  string(JSON value GET "${json}" ${ARGN})
  set(${out} "${value}" PARENT_SCOPE)
endfunction()

# a number as a C++ double literal
function(as_double out value)
  if(value MATCHES "^-?[0-9]+$")
    set(value "${value}.0")
  endif()
  set(${out} "${value}" PARENT_SCOPE)
endfunction()

# radians of a degree count as pi / (180 / deg): exact for pi/2, pi/6, pi/12 and pi/360
function(as_radians out deg)
  as_double(d "${deg}")
  if(d EQUAL 0)
    set(${out} "0.0" PARENT_SCOPE)
  else()
    set(${out} "std::numbers::pi / (180.0 / ${d})" PARENT_SCOPE)
  endif()
endfunction()

get_value(version_major protocol version_major)
get_value(version_minor protocol version_minor)
get_value(max_line_bytes protocol max_line_bytes)
get_value(max_datagram_bytes protocol max_datagram_bytes)
get_value(datagram_version protocol datagram_version)
get_value(tick_s tick_s)
as_double(tick_s "${tick_s}")
get_value(slow_period slow_sensor_period_ticks)
get_value(sonar_beams sonar beams)
get_value(sonar_min sonar min_range_m)
as_double(sonar_min "${sonar_min}")
get_value(sonar_max sonar max_range_m)
as_double(sonar_max "${sonar_max}")
string(JSON angle_count LENGTH "${json}" sonar angles_deg)
if(NOT angle_count EQUAL sonar_beams)
  message(FATAL_ERROR "${IN}: sonar.angles_deg has ${angle_count} angles for ${sonar_beams} beams")
endif()
set(angles_deg "")
set(angles_rad "")
math(EXPR last "${angle_count} - 1")
foreach(i RANGE ${last})
  get_value(deg sonar angles_deg ${i})
  as_double(d "${deg}")
  as_radians(r "${deg}")
  list(APPEND angles_deg "${d}")
  list(APPEND angles_rad "${r}")
endforeach()
list(JOIN angles_deg ", " angles_deg)
list(JOIN angles_rad ",\n    " angles_rad)
get_value(laser_beams laser beams)
get_value(laser_first laser first_deg)
get_value(laser_step laser step_deg)
get_value(laser_max laser max_range_m)
as_double(laser_first_deg "${laser_first}")
as_double(laser_step_deg "${laser_step}")
as_double(laser_max "${laser_max}")
as_radians(laser_first_rad "${laser_first}")
as_radians(laser_step_rad "${laser_step}")
get_value(region_count regions count)

file(WRITE "${OUT}.tmp" "#pragma once
// Generated from protocol/constants.json by cmake/GenerateConstants.cmake: edit the JSON, not this file.
#include <array>
#include <cstddef>
#include <numbers>
#include <string_view>

namespace arena::protocol {

/// Protocol MAJOR version: a peer with a different MAJOR is refused with version_mismatch.
inline constexpr int kVersionMajor = ${version_major};

/// Protocol MINOR version: a peer with a different MINOR is accepted.
inline constexpr int kVersionMinor = ${version_minor};

/// The version as sent in hello and join.
inline constexpr std::string_view kVersion = \"${version_major}.${version_minor}\";

/// Longest line, in bytes, excluding the terminating \"\\n\" (or \"\\r\\n\").
inline constexpr std::size_t kMaxLineBytes = ${max_line_bytes};

/// Largest crumb datagram, in bytes of JSON text, that senders produce and receivers accept.
inline constexpr std::size_t kMaxDatagramBytes = ${max_datagram_bytes};

/// Version of the datagram format, sent as \"v\".
inline constexpr int kDatagramVersion = ${datagram_version};

/// Default simulated time per tick, seconds (the paper's 10 Hz).
inline constexpr double kTick_s = ${tick_s};

/// The laser and the region detectors read every this many ticks (5 Hz at the default tick).
inline constexpr int kSlowSensorPeriod = ${slow_period};

/// Sonar beams per robot, at kSonarAnglesDeg.
inline constexpr std::size_t kSonarBeams = ${sonar_beams};

/// Sonar beam directions relative to the heading, degrees, left positive (paper, Table 1).
inline constexpr std::array<double, kSonarBeams> kSonarAnglesDeg = {${angles_deg}};

/// kSonarAnglesDeg in radians.
inline constexpr std::array<double, kSonarBeams> kSonarAngles_rad = {
    ${angles_rad}};

/// Closest sonar reading, metres: anything nearer reads this.
inline constexpr double kSonarMinRange_m = ${sonar_min};

/// Farthest sonar reading, metres: nothing within this range reads this.
inline constexpr double kSonarMaxRange_m = ${sonar_max};

/// Laser beams per scan: beam i points at kLaserFirstDeg + i * kLaserStepDeg.
inline constexpr std::size_t kLaserBeams = ${laser_beams};

/// Direction of laser beam 0 relative to the heading, degrees (the right-hand end of the scan).
inline constexpr double kLaserFirstDeg = ${laser_first_deg};

/// Angle between neighbouring laser beams, degrees.
inline constexpr double kLaserStepDeg = ${laser_step_deg};

/// kLaserFirstDeg in radians.
inline constexpr double kLaserFirst_rad = ${laser_first_rad};

/// kLaserStepDeg in radians.
inline constexpr double kLaserStep_rad = ${laser_step_rad};

/// Farthest laser reading, metres: nothing within this range reads this.
inline constexpr double kLaserMaxRange_m = ${laser_max};

/// Region detectors per robot; unused detectors read false.
inline constexpr std::size_t kRegionCount = ${region_count};

}  // namespace arena::protocol
")
# rewrite only on change, so that a reconfigure does not rebuild everything
file(COPY_FILE "${OUT}.tmp" "${OUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUT}.tmp")
