// libFuzzer target: the AR.Drone AT command parser (the emulator's side) on any datagram.
// Invariants: no crash or sanitizer finding; no more commands (good, malformed, unknown) than CRs + 1;
// every accepted command can be sent again by our encoder, and its text parses back to the same text.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "skytrack/ardrone/at.hpp"

using namespace skytrack::ardrone;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::span<const uint8_t> datagram(data, size);
  const AtDatagram d = parse_at_datagram(datagram);
  if (d.oversized) {
    if (size <= kAtMaxPacketBytes || !d.commands.empty()) std::abort();
    return 0;
  }
  const auto crs = static_cast<std::size_t>(std::count(data, data + size, static_cast<uint8_t>('\r')));
  if (d.commands.size() + d.malformed + d.unknown > crs + 1) std::abort();
  if (d.unknown_names.size() != d.unknown) std::abort();
  AtParser parser;
  parser.feed(datagram);
  if (parser.stats().commands + parser.stats().stale != d.commands.size()) std::abort();
  for (const ParsedAt& c : d.commands) {
    skytrack::Result<std::string> text = encode_at(c.command, c.sequence);
    if (!text.ok()) {
      // Only a command longer than the limit may fail to re-encode (our text can be longer than theirs,
      // e.g. "+1" read as 1 is shorter, but an unsigned argument re-sent signed can be longer).
      if (text.error().message.find("max_packet_bytes") == std::string::npos) std::abort();
      continue;
    }
    const AtDatagram again = parse_at_datagram(text.value());
    if (again.commands.size() != 1 || again.malformed != 0 || again.commands[0].sequence != c.sequence) std::abort();
    if (encode_at(again.commands[0].command, c.sequence).value() != text.value()) std::abort();
  }
  return 0;
}
