#pragma once
// Navdata of the Parrot AR.Drone 2.0 (UDP 5554): parser and encoder. Pure code.
//
// Source: Parrot, "AR.Drone Developer Guide", SDK 2.0, chapter 7 "Navigation data", and the SDK's
// navdata_common.h / config.h (layouts and state bits). All fields little-endian:
//   header   uint32 0x55667788
//   state    uint32 drone state bits (DroneStateBit)
//   sequence uint32
//   vision   uint32 vision flag
//   options  { uint16 tag, uint16 size (bytes, including these 4), payload } ...
//   checksum option: tag 0xFFFF, size 8, uint32 = the sum of every byte of the packet before it
// The client starts the stream by sending any few bytes to port 5554 (kNavdataStartBytes); in demo
// mode (general:navdata_demo = TRUE) the drone sends only navdata_demo at 15 Hz, otherwise every
// option at 200 Hz.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "skytrack/core/result.hpp"

namespace skytrack::ardrone {

inline constexpr uint16_t kNavdataPort = 5554;
inline constexpr uint32_t kNavdataHeader = 0x55667788u;
inline constexpr std::array<uint8_t, 4> kNavdataStartBytes = {1, 0, 0, 0};  // "wake up" datagram to 5554
inline constexpr uint16_t kNavdataDemoTag = 0;
inline constexpr uint16_t kNavdataTimeTag = 1;
inline constexpr uint16_t kNavdataChecksumTag = 0xFFFF;
inline constexpr std::size_t kNavdataDemoPayloadBytes = 144;  // navdata_demo_t less its 4-byte option header
inline constexpr std::size_t kNavdataDemoMinPayloadBytes = 40;  // up to num_frames: what we need

// The drone state bits (SDK config.h, ARDRONE_*_MASK), by bit index.
enum class DroneStateBit : uint32_t {
  kFlying = 1u << 0,
  kVideoEnabled = 1u << 1,
  kVisionEnabled = 1u << 2,
  kAngularSpeedControl = 1u << 3,   // 0 euler angles control, 1 angular speed control
  kAltitudeControlActive = 1u << 4,
  kUserFeedbackStart = 1u << 5,     // start button state
  kCommandAck = 1u << 6,            // AT*CONFIG acknowledged
  kCameraReady = 1u << 7,
  kTravellingEnabled = 1u << 8,
  kUsbReady = 1u << 9,
  kNavdataDemo = 1u << 10,          // 1: only navdata_demo is sent
  kNavdataBootstrap = 1u << 11,     // 1: no navdata options sent
  kMotorsProblem = 1u << 12,
  kCommunicationLost = 1u << 13,
  kSoftwareFault = 1u << 14,
  kLowBattery = 1u << 15,
  kUserEmergencyLanding = 1u << 16,
  kTimerElapsed = 1u << 17,
  kMagnetometerNeedsCalibration = 1u << 18,
  kAnglesOutOfRange = 1u << 19,
  kTooMuchWind = 1u << 20,
  kUltrasoundDeaf = 1u << 21,
  kCutoutDetected = 1u << 22,
  kPicVersionOk = 1u << 23,
  kAtCodecThreadOn = 1u << 24,
  kNavdataThreadOn = 1u << 25,
  kVideoThreadOn = 1u << 26,
  kAcquisitionThreadOn = 1u << 27,
  kControlWatchdogDelay = 1u << 28,  // control loop late (> 5 ms)
  kAdcWatchdogDelay = 1u << 29,
  kComWatchdogProblem = 1u << 30,    // no AT command for too long: the client must send AT*COMWDG
  kEmergency = 1u << 31,
};

// The 32 bits' names (snake_case), by bit index.
const std::array<const char*, 32>& drone_state_bit_names();

inline bool has(uint32_t state, DroneStateBit bit) { return (state & static_cast<uint32_t>(bit)) != 0; }

// ctrl_state of navdata_demo: the major state in the high 16 bits, the minor in the low 16.
enum class ControlState : uint16_t {
  kDefault = 0, kInit = 1, kLanded = 2, kFlying = 3, kHovering = 4, kTest = 5,
  kTakeoff = 6, kGotoFix = 7, kLanding = 8, kLooping = 9,
};

// navdata_demo_t (tag 0).
struct NavdataDemo {
  uint32_t ctrl_state = 0;         // (major ControlState << 16) | minor (fly state)
  uint32_t battery_percent = 0;    // vbat_flying_percentage, %
  float theta_mdeg = 0.0F;         // pitch, millidegrees
  float phi_mdeg = 0.0F;           // roll, millidegrees
  float psi_mdeg = 0.0F;           // yaw, millidegrees
  int32_t altitude_mm = 0;         // millimetres
  float vx_mm_s = 0.0F;            // estimated velocity, mm/s (body frame as the SDK gives it)
  float vy_mm_s = 0.0F;
  float vz_mm_s = 0.0F;
  uint32_t num_frames = 0;         // streamed frame index (deprecated in SDK 2.0)
  // The rest of navdata_demo_t (deprecated detection fields); kept for a byte-exact round trip.
  std::array<float, 9> detection_camera_rot{};
  std::array<float, 3> detection_camera_trans{};
  uint32_t detection_tag_index = 0;
  uint32_t detection_camera_type = 0;
  std::array<float, 9> drone_camera_rot{};
  std::array<float, 3> drone_camera_trans{};

  [[nodiscard]] ControlState major_state() const { return static_cast<ControlState>(ctrl_state >> 16); }
  [[nodiscard]] uint16_t minor_state() const { return static_cast<uint16_t>(ctrl_state & 0xFFFF); }
};

// An option we do not decode: kept by tag with its payload (without the 4-byte option header).
struct NavdataRawOption {
  uint16_t tag = 0;
  std::vector<uint8_t> payload;
};

struct Navdata {
  uint32_t header = kNavdataHeader;
  uint32_t drone_state = 0;        // DroneStateBit
  uint32_t sequence = 0;
  uint32_t vision_flag = 0;
  std::optional<NavdataDemo> demo;
  std::optional<uint32_t> time_raw;  // tag 1: seconds in the high 11 bits, microseconds in the low 21
  std::vector<NavdataRawOption> other_options;  // in packet order
  std::vector<uint16_t> option_tags;            // every option's tag in packet order (incl. demo and time, not the checksum)
  uint32_t checksum = 0;             // as received (and verified) or as encoded

  [[nodiscard]] bool state(DroneStateBit bit) const { return has(drone_state, bit); }
  // time_raw in seconds, if present.
  [[nodiscard]] std::optional<double> time_s() const;
};

struct NavdataParams {
  int32_t max_packet_bytes = 4096;  // bytes: the SDK's NAVDATA_MAX_SIZE; larger datagrams are dropped
  bool require_checksum = true;     // the drone always ends with the checksum option; without it the packet is dropped
  bool accept_header_0x55667789 = true;  // a header some firmware sends (accepted by the ar-drone client too)

  template <class V>
  void visit(V& v) {
    v.field("max_packet_bytes", max_packet_bytes, 16, 65507);
    v.field("require_checksum", require_checksum);
    v.field("accept_header_0x55667789", accept_header_0x55667789);
  }
};

// Why a packet was dropped.
enum class NavdataDrop { kTruncated, kOversized, kBadHeader, kBadOption, kBadChecksum, kNoChecksum };
const char* to_string(NavdataDrop why);

// The packet, or an error (kParseError) whose message starts with the drop reason's name.
Result<Navdata> parse_navdata(std::span<const uint8_t> packet, const NavdataParams& params = {},
                              NavdataDrop* why = nullptr);

// Bytes of a packet: header, state, sequence, vision flag, demo (if set), time (if set), the other
// options, then the checksum option computed over all of it (navdata.checksum is ignored).
std::vector<uint8_t> encode_navdata(const Navdata& navdata);

// Counts over a stream of datagrams.
struct NavdataStats {
  uint64_t received = 0;
  uint64_t accepted = 0;
  uint64_t truncated = 0;
  uint64_t oversized = 0;
  uint64_t bad_header = 0;
  uint64_t bad_option = 0;
  uint64_t bad_checksum = 0;
  uint64_t no_checksum = 0;
  uint64_t out_of_order = 0;   // accepted, but its sequence number was not above the last one
  [[nodiscard]] uint64_t dropped() const {
    return truncated + oversized + bad_header + bad_option + bad_checksum + no_checksum;
  }
};

class NavdataParser {
 public:
  explicit NavdataParser(NavdataParams params = {}) : params_(params) {}
  // The navdata, or nullopt for a dropped packet (counted in stats()).
  std::optional<Navdata> feed(std::span<const uint8_t> packet);
  [[nodiscard]] const NavdataStats& stats() const { return stats_; }

 private:
  NavdataParams params_;
  NavdataStats stats_;
  std::optional<uint32_t> last_sequence_;
};

}  // namespace skytrack::ardrone
