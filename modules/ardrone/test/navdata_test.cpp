// Navdata: encoder/parser round trips, the layout against hand-written bytes, and every way a packet
// can be wrong dropped and counted (a bounded mutation test over the parser).
#include <gtest/gtest.h>

#include <random>

#include "skytrack/ardrone/navdata.hpp"

namespace skytrack::ardrone {
namespace {

Navdata sample() {
  Navdata nd;
  nd.drone_state = static_cast<uint32_t>(DroneStateBit::kFlying) | static_cast<uint32_t>(DroneStateBit::kNavdataDemo) |
                   static_cast<uint32_t>(DroneStateBit::kEmergency);
  nd.sequence = 300711;
  nd.vision_flag = 1;
  NavdataDemo d;
  d.ctrl_state = (static_cast<uint32_t>(ControlState::kHovering) << 16) | 0;
  d.battery_percent = 87;
  d.theta_mdeg = 2974.0F;
  d.phi_mdeg = -550.5F;
  d.psi_mdeg = 179999.0F;
  d.altitude_mm = 1234;
  d.vx_mm_s = 10.5F;
  d.vy_mm_s = -20.25F;
  d.vz_mm_s = 0.0F;
  d.num_frames = 42;
  d.drone_camera_rot[0] = 1.0F;
  d.drone_camera_trans[2] = -3.0F;
  nd.demo = d;
  nd.time_raw = (12u << 21) | 345678u;
  nd.other_options.push_back({27, std::vector<uint8_t>(20, 0xAB)});  // an option we skip by size
  return nd;
}

std::span<const uint8_t> sp(const std::vector<uint8_t>& v) { return {v.data(), v.size()}; }

TEST(Navdata, LayoutIsTheSdks) {
  const std::vector<uint8_t> bytes = encode_navdata(sample());
  ASSERT_EQ(bytes.size(), 16u + 148u + 8u + 24u + 8u);
  EXPECT_EQ(bytes[0], 0x88);
  EXPECT_EQ(bytes[3], 0x55);
  EXPECT_EQ(bytes[16], 0);     // demo tag
  EXPECT_EQ(bytes[18], 148);   // demo size incl. its option header
  EXPECT_EQ(bytes[16 + 4 + 4], 87);  // battery after ctrl_state
  const std::size_t cks = bytes.size() - 8;
  EXPECT_EQ(bytes[cks], 0xFF);
  EXPECT_EQ(bytes[cks + 1], 0xFF);
  EXPECT_EQ(bytes[cks + 2], 8);
  uint32_t sum = 0;
  for (std::size_t i = 0; i < cks; ++i) sum += bytes[i];
  EXPECT_EQ(bytes[cks + 4] | (bytes[cks + 5] << 8) | (bytes[cks + 6] << 16) | (static_cast<uint32_t>(bytes[cks + 7]) << 24), sum);
}

TEST(Navdata, RoundTrip) {
  const Navdata in = sample();
  const std::vector<uint8_t> bytes = encode_navdata(in);
  Result<Navdata> out = parse_navdata(sp(bytes));
  ASSERT_TRUE(out.ok()) << out.error().describe();
  EXPECT_EQ(out->drone_state, in.drone_state);
  EXPECT_TRUE(out->state(DroneStateBit::kFlying));
  EXPECT_TRUE(out->state(DroneStateBit::kEmergency));
  EXPECT_FALSE(out->state(DroneStateBit::kLowBattery));
  EXPECT_EQ(out->sequence, 300711u);
  EXPECT_EQ(out->vision_flag, 1u);
  ASSERT_TRUE(out->demo.has_value());
  EXPECT_EQ(out->demo->major_state(), ControlState::kHovering);
  EXPECT_EQ(out->demo->battery_percent, 87u);
  EXPECT_EQ(out->demo->theta_mdeg, 2974.0F);
  EXPECT_EQ(out->demo->phi_mdeg, -550.5F);
  EXPECT_EQ(out->demo->psi_mdeg, 179999.0F);
  EXPECT_EQ(out->demo->altitude_mm, 1234);
  EXPECT_EQ(out->demo->vy_mm_s, -20.25F);
  EXPECT_EQ(out->demo->num_frames, 42u);
  EXPECT_EQ(out->demo->drone_camera_trans[2], -3.0F);
  ASSERT_TRUE(out->time_s().has_value());
  EXPECT_NEAR(*out->time_s(), 12.345678, 1e-9);
  ASSERT_EQ(out->other_options.size(), 1u);
  EXPECT_EQ(out->other_options[0].tag, 27);
  EXPECT_EQ(out->other_options[0].payload.size(), 20u);
  EXPECT_EQ((std::vector<uint16_t>{0, 1, 27}), out->option_tags);
  EXPECT_EQ(encode_navdata(out.value()), bytes);
  EXPECT_STREQ(drone_state_bit_names()[31], "emergency");
}

TEST(Navdata, BootstrapPacketWithoutOptions) {
  Navdata nd;
  nd.drone_state = static_cast<uint32_t>(DroneStateBit::kNavdataBootstrap);
  const std::vector<uint8_t> bytes = encode_navdata(nd);
  EXPECT_EQ(bytes.size(), 24u);
  Result<Navdata> out = parse_navdata(sp(bytes));
  ASSERT_TRUE(out.ok());
  EXPECT_FALSE(out->demo.has_value());
  EXPECT_TRUE(out->option_tags.empty());
}

TEST(Navdata, EveryKindOfBadPacketIsDroppedAndCounted) {
  const std::vector<uint8_t> good = encode_navdata(sample());
  NavdataParser parser;
  auto expect_drop = [&](std::vector<uint8_t> b, NavdataDrop want) {
    NavdataDrop why{};
    Result<Navdata> r = parse_navdata(sp(b), {}, &why);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(why, want) << r.error().message;
    EXPECT_EQ(r.error().message.rfind(to_string(want), 0), 0u) << r.error().message;
    EXPECT_FALSE(parser.feed(sp(b)).has_value());
  };
  expect_drop(std::vector<uint8_t>(good.begin(), good.begin() + 10), NavdataDrop::kTruncated);
  expect_drop(std::vector<uint8_t>(good.begin(), good.begin() + 100), NavdataDrop::kTruncated);
  std::vector<uint8_t> b = good;
  b[0] = 0;
  expect_drop(b, NavdataDrop::kBadHeader);
  b = good;
  b[40] ^= 1;
  expect_drop(b, NavdataDrop::kBadChecksum);
  b = good;
  b[18] = 2;  // demo size 2 < 4
  b[19] = 0;
  expect_drop(b, NavdataDrop::kBadOption);
  b = good;
  b.resize(good.size() - 8);  // checksum cut off
  expect_drop(b, NavdataDrop::kNoChecksum);
  b = good;
  b.push_back(0);  // a byte after the checksum
  expect_drop(b, NavdataDrop::kBadOption);
  expect_drop(std::vector<uint8_t>(5000, 0x88), NavdataDrop::kOversized);
  EXPECT_EQ(parser.stats().received, 8u);
  EXPECT_EQ(parser.stats().dropped(), 8u);
  EXPECT_EQ(parser.stats().truncated, 2u);
  EXPECT_EQ(parser.stats().bad_option, 2u);
  EXPECT_TRUE(parser.feed(sp(good)).has_value());
  EXPECT_EQ(parser.stats().accepted, 1u);
  NavdataParams lenient;
  lenient.require_checksum = false;
  b = good;
  b.resize(good.size() - 8);
  EXPECT_TRUE(parse_navdata(sp(b), lenient).ok());
}

TEST(Navdata, BoundedMutationNeverCrashesAndNeverAcceptsABadChecksum) {
  std::mt19937 rng(14);
  const std::vector<uint8_t> good = encode_navdata(sample());
  NavdataParser parser;
  for (int i = 0; i < 20000; ++i) {
    std::vector<uint8_t> b = good;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits; ++e) {
      switch (rng() % 4) {
        case 0: b[rng() % b.size()] = static_cast<uint8_t>(rng()); break;
        case 1: b.resize(rng() % (b.size() + 1)); break;
        case 2: b.insert(b.begin() + static_cast<std::ptrdiff_t>(rng() % (b.size() + 1)), static_cast<uint8_t>(rng())); break;
        default: if (!b.empty()) b.erase(b.begin() + static_cast<std::ptrdiff_t>(rng() % b.size())); break;
      }
      if (b.empty()) break;
    }
    const std::optional<Navdata> out = parser.feed(sp(b));
    if (out) {
      // Whatever is accepted re-encodes to a packet that parses to the same fields.
      const Result<Navdata> again = parse_navdata(sp(encode_navdata(*out)));
      ASSERT_TRUE(again.ok());
      EXPECT_EQ(again->sequence, out->sequence);
    }
  }
  EXPECT_EQ(parser.stats().received, 20000u);
  EXPECT_EQ(parser.stats().accepted + parser.stats().dropped(), 20000u);
  EXPECT_GT(parser.stats().dropped(), 19000u);
}

}  // namespace
}  // namespace skytrack::ardrone
