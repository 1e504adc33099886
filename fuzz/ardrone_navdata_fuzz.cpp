// libFuzzer target: the AR.Drone navdata parser on any datagram (the first byte picks the options).
// Invariants: no crash or sanitizer finding; an accepted packet re-encodes to one that parses to the
// same header, state, sequence and demo fields, and encoding is idempotent from there on.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <span>

#include "skytrack/ardrone/navdata.hpp"

using namespace skytrack::ardrone;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  NavdataParams params;
  params.require_checksum = (data[0] & 1) == 0;
  params.accept_header_0x55667789 = (data[0] & 2) == 0;
  const std::span<const uint8_t> packet(data + 1, size - 1);
  NavdataParser parser(params);
  const std::optional<Navdata> nd = parser.feed(packet);
  if (parser.stats().accepted + parser.stats().dropped() != 1) std::abort();
  if (!nd) return 0;
  const std::vector<uint8_t> bytes = encode_navdata(*nd);
  NavdataParams strict;  // the encoder always writes a checksum
  strict.accept_header_0x55667789 = params.accept_header_0x55667789;
  skytrack::Result<Navdata> again = parse_navdata(bytes, strict);
  if (!again.ok()) std::abort();
  if (again->header != nd->header || again->drone_state != nd->drone_state || again->sequence != nd->sequence ||
      again->vision_flag != nd->vision_flag || again->demo.has_value() != nd->demo.has_value())
    std::abort();
  if (nd->demo && (again->demo->ctrl_state != nd->demo->ctrl_state || again->demo->altitude_mm != nd->demo->altitude_mm ||
                   std::memcmp(&again->demo->theta_mdeg, &nd->demo->theta_mdeg, sizeof(float)) != 0))
    std::abort();
  if (encode_navdata(again.value()) != bytes) std::abort();
  return 0;
}
