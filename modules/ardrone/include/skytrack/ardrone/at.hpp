#pragma once
// AT commands of the Parrot AR.Drone 2.0 (UDP 5556), both ways: an encoder for the client side and a
// parser for the drone (emulator) side. Pure code: structs in, text out; bytes in, structs out.
//
// Source: Parrot, "AR.Drone Developer Guide", SDK 2.0 (2012), chapter 6 "AT Commands" (section numbers
// below as we read them; the command names are the stable reference):
//   - 6.1 syntax: "AT*" NAME "=" SEQ {"," ARG} "\r"; integer arguments in decimal, strings in double
//     quotes; floats sent as the signed decimal of the int32 that has the float's IEEE-754 bit pattern
//     (6.1.1: -0.8 -> 0xBF4CCCCD -> -1085485875); one UDP packet may carry several commands, and a line
//     of commands longer than 1024 characters is rejected by the drone as a whole.
//   - sequence numbers: the drone ignores a command whose number is not above the last one
//     received, except 1, which resets the count.
//   - AT*REF: bits 18, 20, 22, 24 and 28 always set (0x11540000), bit 9 take-off (1) or land (0),
//     bit 8 emergency toggle.
//   - AT*PCMD, AT*PCMD_MAG: flag (bit 0 progressive, bit 1 combined yaw, bit 2 absolute
//     control), roll, pitch, gaz, yaw as fractions in [-1, 1]; PCMD_MAG adds the magnetometer psi and
//     its accuracy.
//   - AT*FTRIM (flat trim), AT*CONFIG (key, value), AT*CONFIG_IDS (session, user, application ids that
//     must precede a CONFIG in multi-configuration mode), AT*COMWDG (reset the communication
//     watchdog), AT*CTRL (control mode, e.g. 4 = get the configuration, 5 = ACK the last CONFIG).
//   - the drone falls back to hover when it receives no command for 2 s (the client resends every
//     30 ms to stay well inside it).

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "skytrack/core/result.hpp"

namespace skytrack::ardrone {

inline constexpr uint16_t kAtPort = 5556;                 // UDP, client -> drone (Developer Guide 6)
inline constexpr std::size_t kAtMaxPacketBytes = 1024;    // Developer Guide 6.1: longer lines are rejected
inline constexpr uint32_t kRefBaseBits = 0x11540000u;     // AT*REF bits 18, 20, 22, 24, 28 (Developer Guide, AT*REF)
inline constexpr uint32_t kRefTakeoffBit = 1u << 9;       // 1 take off, 0 land
inline constexpr uint32_t kRefEmergencyBit = 1u << 8;     // toggles the emergency state

inline constexpr uint32_t kPcmdProgressive = 1u << 0;     // 0: hover (the angles are ignored)
inline constexpr uint32_t kPcmdCombinedYaw = 1u << 1;
inline constexpr uint32_t kPcmdAbsoluteControl = 1u << 2; // PCMD_MAG: psi is the magnetometer heading

// AT*REF: take off / land / emergency.
struct Ref {
  bool takeoff = false;    // bit 9: 1 = take off (or stay flying), 0 = land
  bool emergency = false;  // bit 8: emergency toggle
};

// AT*PCMD: progressive command. Each value is a fraction of the drone's configured maximum.
struct Pcmd {
  uint32_t flags = 0;                  // kPcmdProgressive | kPcmdCombinedYaw; 0 = hover
  float roll_fraction = 0.0F;          // left-right tilt, of euler_angle_max, [-1, 1]; negative = left
  float pitch_fraction = 0.0F;         // front-back tilt, of euler_angle_max, [-1, 1]; negative = nose down (forward)
  float vertical_speed_fraction = 0.0F;// gaz, of control_vz_max, [-1, 1]; positive = up
  float yaw_rate_fraction = 0.0F;      // of control_yaw, [-1, 1]; positive = clockwise (seen from above)
};

// AT*PCMD_MAG: PCMD with the magnetometer heading.
struct PcmdMag {
  uint32_t flags = 0;
  float roll_fraction = 0.0F;
  float pitch_fraction = 0.0F;
  float vertical_speed_fraction = 0.0F;
  float yaw_rate_fraction = 0.0F;
  float psi_fraction = 0.0F;           // magnetometer heading, [-1, 1] for [-180, 180) deg
  float psi_accuracy_fraction = 0.0F;  // its accuracy, [-1, 1]
};

struct Ftrim {};   // AT*FTRIM: flat trim (on the ground)
struct Comwdg {};  // AT*COMWDG: resets the communication watchdog

// AT*CONFIG: "key","value" (strings; neither may contain a double quote, CR or LF).
struct Config {
  std::string key;
  std::string value;
};

// AT*CONFIG_IDS: session, user and application ids (8 hex digits each in the SDK).
struct ConfigIds {
  std::string session_id;
  std::string user_id;
  std::string application_id;
};

// AT*CTRL: control mode and its argument (the SDK's ARDRONE_CONTROL_MODE: 4 CFG_GET_CONTROL_MODE,
// 5 ACK_CONTROL_MODE).
struct Ctrl {
  int32_t mode = 0;
  int32_t argument = 0;
};

using AtCommand = std::variant<Ref, Pcmd, PcmdMag, Ftrim, Config, ConfigIds, Comwdg, Ctrl>;

// The command's name as sent after "AT*" ("REF", "PCMD", ...).
const char* at_name(const AtCommand& command);

// The int32 whose bits are the float's IEEE-754 pattern (Developer Guide 6.1.1). -0.0 stays distinct.
int32_t float_to_at_int(float value);
float at_int_to_float(int32_t value);

struct AtParams {
  double resend_period_s = 0.030;                // s: how often the client resends its current command; Developer Guide ch. 6, issue 14 (30 ms)
  int32_t max_packet_bytes = 1024;               // bytes: one datagram of commands; the drone rejects longer lines (Guide 6.1)
  uint32_t ref_base_bits = kRefBaseBits;         // AT*REF bits always set (Developer Guide, AT*REF); 0 reproduces clients that omit them
  double watchdog_s = 2.0;                       // s: the drone hovers when no command arrives for this long (Developer Guide, AT*COMWDG; issue 14)

  template <class V>
  void visit(V& v) {
    v.field("resend_period_s", resend_period_s, 0.001, 1.0);
    v.field("max_packet_bytes", max_packet_bytes, 64, 65507);
    v.field("ref_base_bits", ref_base_bits, 0u, 0xFFFFFFFFu);
    v.field("watchdog_s", watchdog_s, 0.1, 60.0);
  }
};

// One command with its sequence number: "AT*NAME=SEQ,ARGS\r". An error names a string argument that
// cannot be sent (a double quote, CR or LF in it) or a command longer than max_packet_bytes.
Result<std::string> encode_at(const AtCommand& command, uint32_t sequence, const AtParams& params = {});

// Numbers commands and packs them into datagrams of at most params.max_packet_bytes, in order. The
// first sequence number is 1 (the drone treats 1 as a reset, Developer Guide).
class AtEncoder {
 public:
  explicit AtEncoder(AtParams params = {}, uint32_t first_sequence = 1)
      : params_(params), next_sequence_(first_sequence) {}

  // Datagrams for the commands; on error nothing is consumed (the sequence does not advance).
  Result<std::vector<std::string>> encode(std::span<const AtCommand> commands);
  Result<std::vector<std::string>> encode(const AtCommand& command) { return encode(std::span(&command, 1)); }

  [[nodiscard]] uint32_t next_sequence() const { return next_sequence_; }
  void reset_sequence(uint32_t next = 1) { next_sequence_ = next; }
  [[nodiscard]] const AtParams& params() const { return params_; }

 private:
  AtParams params_;
  uint32_t next_sequence_;
};

// ---- the drone side ----

struct ParsedAt {
  uint32_t sequence = 0;
  AtCommand command;
};

// What one datagram held. A malformed command (bad syntax, wrong argument count or type, a number out
// of the int32 range, a missing final CR) is skipped and counted; parsing goes on at the next CR.
struct AtDatagram {
  std::vector<ParsedAt> commands;
  std::size_t malformed = 0;         // commands that are not valid AT syntax or have wrong arguments
  std::size_t unknown = 0;           // valid syntax but a command we do not handle (AT*CALIB, AT*LED, ...)
  std::vector<std::string> unknown_names;
  bool oversized = false;            // longer than max_packet_bytes: rejected whole, as the drone does
};

AtDatagram parse_at_datagram(std::span<const uint8_t> datagram, const AtParams& params = {});
inline AtDatagram parse_at_datagram(std::string_view datagram, const AtParams& params = {}) {
  return parse_at_datagram(std::span(reinterpret_cast<const uint8_t*>(datagram.data()), datagram.size()), params);
}

// Counts over a stream of datagrams.
struct AtParserStats {
  uint64_t datagrams = 0;
  uint64_t commands = 0;            // accepted
  uint64_t malformed = 0;
  uint64_t unknown = 0;
  uint64_t oversized_datagrams = 0;
  uint64_t stale = 0;               // accepted syntax but a sequence number not above the last (ignored, Developer Guide)
};

// The drone's view: parses datagrams and drops commands whose sequence number is not above the last
// accepted one (1 resets the count).
class AtParser {
 public:
  explicit AtParser(AtParams params = {}) : params_(params) {}
  std::vector<ParsedAt> feed(std::span<const uint8_t> datagram);
  [[nodiscard]] const AtParserStats& stats() const { return stats_; }
  [[nodiscard]] uint32_t last_sequence() const { return last_sequence_; }

 private:
  AtParams params_;
  AtParserStats stats_;
  uint32_t last_sequence_ = 0;
};

}  // namespace skytrack::ardrone
