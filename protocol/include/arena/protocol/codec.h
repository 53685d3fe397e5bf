// Encoding messages to JSON lines and decoding lines back to messages. Bytes in, structs out.
//
// Encoders write compact JSON with every double in shortest round-trip form, so decoding gives back
// the same bits. Decoders never throw and never crash: every failure is a DecodeError.
#pragma once

#include <string>
#include <string_view>

#include "arena/protocol/error.h"
#include "arena/protocol/messages.h"

namespace arena::protocol {

/// Appends one sensor message to out as a JSON line ending in "\n"; the fast path the server runs per robot per tick.
void EncodeSensor(const Sensor& sensor, std::string& out);

/// Appends one server message to out as a JSON line ending in "\n".
void EncodeTo(const ServerMessage& message, std::string& out);

/// Appends one client message to out as a JSON line ending in "\n".
void EncodeTo(const ClientMessage& message, std::string& out);

/// Encodes one server message as a JSON line ending in "\n".
std::string Encode(const ServerMessage& message);

/// Encodes one client message as a JSON line ending in "\n".
std::string Encode(const ClientMessage& message);

/// The wire "type" of a message, e.g. "sensor"; the view points at static storage.
std::string_view MessageType(const ServerMessage& message);

/// The wire "type" of a message, e.g. "demand"; the view points at static storage.
std::string_view MessageType(const ClientMessage& message);

/// Decodes one line a client sent (a trailing "\n" or "\r\n" is allowed); fails on anything PROTOCOL.md does not allow.
DecodeResult<ClientMessage> DecodeClient(std::string_view line);

/// Decodes one line the server sent (a trailing "\n" or "\r\n" is allowed); fails on anything PROTOCOL.md does not
/// allow.
DecodeResult<ServerMessage> DecodeServer(std::string_view line);

}  // namespace arena::protocol
