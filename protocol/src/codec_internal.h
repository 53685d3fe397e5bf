// Internal: the two halves of DecodeClient and DecodeServer, for tests that hold the fast path to the general one.
#pragma once

#include <string_view>

#include "arena/protocol/codec.h"

namespace arena::protocol::detail {

/// The demand fast path of DecodeClient alone: true, with out filled, only for a flat and valid demand.
bool FastDecodeDemandForTest(std::string_view line, Demand& out);

/// DecodeClient without its demand fast path: the reference the fast path must agree with.
DecodeResult<ClientMessage> DecodeClientGeneralForTest(std::string_view line);

/// The sensor fast path of DecodeServer alone: true, with out filled, only for a valid sensor message.
bool FastDecodeSensorForTest(std::string_view line, Sensor& out);

/// DecodeServer without its sensor fast path.
DecodeResult<ServerMessage> DecodeServerGeneralForTest(std::string_view line);

}  // namespace arena::protocol::detail
