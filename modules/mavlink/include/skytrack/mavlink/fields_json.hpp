#pragma once
// Generic decoding of any message of a dialect into JSON (field name -> value), from the generator's
// table: for flight logs and for comparing with other MAVLink implementations. char arrays become
// strings cut at the first NUL; other arrays become JSON arrays; NaN becomes null.

#include <span>

#include <nlohmann/json.hpp>

#include "skytrack/mavlink/message_info.hpp"

namespace skytrack::mavlink {

// Fields in wire order; a truncated payload reads as zero past its end.
nlohmann::ordered_json fields_json(const MessageInfo& info, std::span<const uint8_t> payload);

}  // namespace skytrack::mavlink
