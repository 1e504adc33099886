#include "skytrack/ardrone/navdata.hpp"

#include <bit>
#include <cstring>

namespace skytrack::ardrone {

namespace {

uint16_t get_u16(const uint8_t* p) { return static_cast<uint16_t>(p[0] | (p[1] << 8)); }
uint32_t get_u32(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) | (static_cast<uint32_t>(p[2]) << 16) |
         (static_cast<uint32_t>(p[3]) << 24);
}
float get_f32(const uint8_t* p) { return std::bit_cast<float>(get_u32(p)); }

void put_u16(std::vector<uint8_t>& out, uint16_t v) {
  out.push_back(static_cast<uint8_t>(v));
  out.push_back(static_cast<uint8_t>(v >> 8));
}
void put_u32(std::vector<uint8_t>& out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<uint8_t>(v >> (8 * i)));
}
void put_f32(std::vector<uint8_t>& out, float v) { put_u32(out, std::bit_cast<uint32_t>(v)); }

NavdataDemo read_demo(const uint8_t* p, std::size_t n) {
  NavdataDemo d;
  d.ctrl_state = get_u32(p + 0);
  d.battery_percent = get_u32(p + 4);
  d.theta_mdeg = get_f32(p + 8);
  d.phi_mdeg = get_f32(p + 12);
  d.psi_mdeg = get_f32(p + 16);
  d.altitude_mm = static_cast<int32_t>(get_u32(p + 20));
  d.vx_mm_s = get_f32(p + 24);
  d.vy_mm_s = get_f32(p + 28);
  d.vz_mm_s = get_f32(p + 32);
  d.num_frames = get_u32(p + 36);
  if (n >= kNavdataDemoPayloadBytes) {
    std::size_t o = 40;
    for (float& f : d.detection_camera_rot) f = get_f32(p + (o += 4) - 4);
    for (float& f : d.detection_camera_trans) f = get_f32(p + (o += 4) - 4);
    d.detection_tag_index = get_u32(p + o);
    d.detection_camera_type = get_u32(p + o + 4);
    o += 8;
    for (float& f : d.drone_camera_rot) f = get_f32(p + (o += 4) - 4);
    for (float& f : d.drone_camera_trans) f = get_f32(p + (o += 4) - 4);
  }
  return d;
}

void write_demo(std::vector<uint8_t>& out, const NavdataDemo& d) {
  put_u16(out, kNavdataDemoTag);
  put_u16(out, static_cast<uint16_t>(kNavdataDemoPayloadBytes + 4));
  put_u32(out, d.ctrl_state);
  put_u32(out, d.battery_percent);
  put_f32(out, d.theta_mdeg);
  put_f32(out, d.phi_mdeg);
  put_f32(out, d.psi_mdeg);
  put_u32(out, static_cast<uint32_t>(d.altitude_mm));
  put_f32(out, d.vx_mm_s);
  put_f32(out, d.vy_mm_s);
  put_f32(out, d.vz_mm_s);
  put_u32(out, d.num_frames);
  for (float f : d.detection_camera_rot) put_f32(out, f);
  for (float f : d.detection_camera_trans) put_f32(out, f);
  put_u32(out, d.detection_tag_index);
  put_u32(out, d.detection_camera_type);
  for (float f : d.drone_camera_rot) put_f32(out, f);
  for (float f : d.drone_camera_trans) put_f32(out, f);
}

uint32_t byte_sum(std::span<const uint8_t> bytes) {
  uint32_t s = 0;
  for (uint8_t b : bytes) s += b;
  return s;
}

Error drop(NavdataDrop reason, NavdataDrop* why, const std::string& detail) {
  if (why != nullptr) *why = reason;
  return make_error(ErrorCode::kParseError, std::string(to_string(reason)) + ": navdata " + detail);
}

}  // namespace

const std::array<const char*, 32>& drone_state_bit_names() {
  static const std::array<const char*, 32> names = {
      "flying",          "video_enabled",        "vision_enabled",      "angular_speed_control",
      "altitude_control_active", "user_feedback_start", "command_ack",  "camera_ready",
      "travelling_enabled", "usb_ready",         "navdata_demo",        "navdata_bootstrap",
      "motors_problem",  "communication_lost",   "software_fault",      "low_battery",
      "user_emergency_landing", "timer_elapsed", "magnetometer_needs_calibration", "angles_out_of_range",
      "too_much_wind",   "ultrasound_deaf",      "cutout_detected",     "pic_version_ok",
      "at_codec_thread_on", "navdata_thread_on", "video_thread_on",     "acquisition_thread_on",
      "control_watchdog_delay", "adc_watchdog_delay", "com_watchdog_problem", "emergency"};
  return names;
}

const char* to_string(NavdataDrop why) {
  switch (why) {
    case NavdataDrop::kTruncated: return "truncated";
    case NavdataDrop::kOversized: return "oversized";
    case NavdataDrop::kBadHeader: return "bad_header";
    case NavdataDrop::kBadOption: return "bad_option";
    case NavdataDrop::kBadChecksum: return "bad_checksum";
    case NavdataDrop::kNoChecksum: return "no_checksum";
  }
  return "unknown";
}

std::optional<double> Navdata::time_s() const {
  if (!time_raw) return std::nullopt;
  return static_cast<double>(*time_raw >> 21) + static_cast<double>(*time_raw & 0x1FFFFF) * 1e-6;
}

Result<Navdata> parse_navdata(std::span<const uint8_t> packet, const NavdataParams& params, NavdataDrop* why) {
  const std::size_t n = packet.size();
  if (static_cast<int64_t>(n) > params.max_packet_bytes)
    return drop(NavdataDrop::kOversized, why, std::to_string(n) + " bytes, over max_packet_bytes = " + std::to_string(params.max_packet_bytes));
  if (n < 16) return drop(NavdataDrop::kTruncated, why, std::to_string(n) + " bytes, shorter than the 16-byte header");
  const uint8_t* p = packet.data();
  Navdata nd;
  nd.header = get_u32(p);
  if (nd.header != kNavdataHeader && !(params.accept_header_0x55667789 && nd.header == 0x55667789u))
    return drop(NavdataDrop::kBadHeader, why, "header " + std::to_string(nd.header) + " is not 0x55667788");
  nd.drone_state = get_u32(p + 4);
  nd.sequence = get_u32(p + 8);
  nd.vision_flag = get_u32(p + 12);
  std::size_t pos = 16;
  bool have_checksum = false;
  while (pos < n) {
    if (n - pos < 4) return drop(NavdataDrop::kTruncated, why, "option header at byte " + std::to_string(pos) + " cut off");
    const uint16_t tag = get_u16(p + pos);
    const uint16_t size = get_u16(p + pos + 2);
    if (size < 4) return drop(NavdataDrop::kBadOption, why, "option " + std::to_string(tag) + " at byte " + std::to_string(pos) + " has size " + std::to_string(size) + " < 4");
    if (size > n - pos)
      return drop(NavdataDrop::kTruncated, why, "option " + std::to_string(tag) + " at byte " + std::to_string(pos) + " of size " + std::to_string(size) + " runs past the packet's " + std::to_string(n) + " bytes");
    const uint8_t* q = p + pos + 4;
    const std::size_t len = size - 4u;
    if (tag == kNavdataChecksumTag) {
      if (len < 4) return drop(NavdataDrop::kBadOption, why, "checksum option of size " + std::to_string(size));
      if (pos + size != n) return drop(NavdataDrop::kBadOption, why, "bytes after the checksum option");
      nd.checksum = get_u32(q);
      const uint32_t expected = byte_sum(packet.first(pos));
      if (nd.checksum != expected)
        return drop(NavdataDrop::kBadChecksum, why, "checksum " + std::to_string(nd.checksum) + ", the bytes sum to " + std::to_string(expected));
      have_checksum = true;
      pos = n;
      break;
    }
    nd.option_tags.push_back(tag);
    if (tag == kNavdataDemoTag) {
      if (len < kNavdataDemoMinPayloadBytes)
        return drop(NavdataDrop::kBadOption, why, "navdata_demo of " + std::to_string(len) + " payload bytes, under " + std::to_string(kNavdataDemoMinPayloadBytes));
      nd.demo = read_demo(q, len);
    } else if (tag == kNavdataTimeTag && len >= 4) {
      nd.time_raw = get_u32(q);
    } else {
      nd.other_options.push_back(NavdataRawOption{tag, std::vector<uint8_t>(q, q + len)});
    }
    pos += size;
  }
  if (!have_checksum && params.require_checksum) return drop(NavdataDrop::kNoChecksum, why, "without its checksum option");
  return nd;
}

std::vector<uint8_t> encode_navdata(const Navdata& nd) {
  std::vector<uint8_t> out;
  out.reserve(16 + (nd.demo ? 148 : 0) + 8 + 8);
  put_u32(out, nd.header);
  put_u32(out, nd.drone_state);
  put_u32(out, nd.sequence);
  put_u32(out, nd.vision_flag);
  if (nd.demo) write_demo(out, *nd.demo);
  if (nd.time_raw) {
    put_u16(out, kNavdataTimeTag);
    put_u16(out, 8);
    put_u32(out, *nd.time_raw);
  }
  for (const NavdataRawOption& o : nd.other_options) {
    const std::size_t len = std::min<std::size_t>(o.payload.size(), 0xFFFF - 4);
    put_u16(out, o.tag);
    put_u16(out, static_cast<uint16_t>(len + 4));
    out.insert(out.end(), o.payload.begin(), o.payload.begin() + static_cast<std::ptrdiff_t>(len));
  }
  const uint32_t sum = byte_sum(out);
  put_u16(out, kNavdataChecksumTag);
  put_u16(out, 8);
  put_u32(out, sum);
  return out;
}

std::optional<Navdata> NavdataParser::feed(std::span<const uint8_t> packet) {
  ++stats_.received;
  NavdataDrop why{};
  Result<Navdata> r = parse_navdata(packet, params_, &why);
  if (!r.ok()) {
    switch (why) {
      case NavdataDrop::kTruncated: ++stats_.truncated; break;
      case NavdataDrop::kOversized: ++stats_.oversized; break;
      case NavdataDrop::kBadHeader: ++stats_.bad_header; break;
      case NavdataDrop::kBadOption: ++stats_.bad_option; break;
      case NavdataDrop::kBadChecksum: ++stats_.bad_checksum; break;
      case NavdataDrop::kNoChecksum: ++stats_.no_checksum; break;
    }
    return std::nullopt;
  }
  ++stats_.accepted;
  Navdata nd = std::move(r).value();
  if (last_sequence_ && nd.sequence <= *last_sequence_) ++stats_.out_of_order;
  last_sequence_ = nd.sequence;
  return nd;
}

}  // namespace skytrack::ardrone
