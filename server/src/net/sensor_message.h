#pragma once
// The sensor message a controller gets for one robot after a tick (PROTOCOL.md, sensor).
#include <span>

#include "arena/core/world.h"
#include "arena/protocol/messages.h"

namespace arena::net {

/// Builds robot's sensor message from the world's last reading: the sensors the world file
/// carries, and in lockstep the datagrams due this tick (crumbs_due, in canonical order).
protocol::Sensor MakeSensor(const World& world, int robot, protocol::Mode mode,
                            std::span<const protocol::DatagramId> due);

}  // namespace arena::net
