// The codec against known truth: the CRC's published check value, CRC_EXTRA values of the MAVLink C
// library's generated headers, hand-built frames, and round trips through the parser for every message.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "skytrack/mavlink/codec.hpp"
#include "skytrack/mavlink/fields_json.hpp"
#include "skytrack/mavlink/gen/ardupilotmega.hpp"

namespace skytrack::mavlink {
namespace {

std::vector<Frame> parse(Parser& parser, const std::vector<uint8_t>& bytes) {
  std::vector<Frame> out;
  parser.feed(bytes, out);
  return out;
}

TEST(MavlinkCrc, MatchesTheCrc16Mcrf4xxCheckValue) {
  // CRC-16/MCRF4XX (X.25 as MAVLink uses it) of "123456789" is 0x6F91 (the CRC catalogue's check value).
  const std::string s = "123456789";
  EXPECT_EQ(crc_x25(std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(s.data()), s.size())), 0x6F91);
}

TEST(MavlinkCrc, CrcExtraOfWellKnownMessagesIsTheCLibrarysValue) {
  // The values the MAVLink C library's generated headers carry (MAVLINK_MSG_ID_*_CRC).
  EXPECT_EQ(Heartbeat::kCrcExtra, 50);
  EXPECT_EQ(SysStatus::kCrcExtra, 124);
  EXPECT_EQ(Attitude::kCrcExtra, 39);
  EXPECT_EQ(GlobalPositionInt::kCrcExtra, 104);
  EXPECT_EQ(CommandLong::kCrcExtra, 152);
  EXPECT_EQ(CommandAck::kCrcExtra, 143);
  EXPECT_EQ(SetPositionTargetLocalNed::kCrcExtra, 143);
  EXPECT_EQ(ParamValue::kCrcExtra, 220);
  EXPECT_EQ(Statustext::kCrcExtra, 83);
}

TEST(MavlinkCodec, FieldsGoOnTheWireSortedBySizeWithExtensionsLast) {
  // HEARTBEAT: custom_mode (uint32) first although the XML lists it third.
  const MessageInfo* hb = Dialect::common().find("HEARTBEAT");
  ASSERT_NE(hb, nullptr);
  EXPECT_STREQ(hb->fields[0].name, "custom_mode");
  EXPECT_EQ(hb->fields[0].offset, 0);
  EXPECT_EQ(hb->min_length, 9);
  // COMMAND_ACK: command (uint16), result (uint8), then the extensions in XML order.
  const MessageInfo* ack = Dialect::common().find(CommandAck::kId);
  ASSERT_NE(ack, nullptr);
  EXPECT_EQ(ack->min_length, 3);
  EXPECT_GT(ack->max_length, ack->min_length);
  EXPECT_STREQ(ack->fields[2].name, "progress");
  EXPECT_TRUE(ack->fields[2].extension);
}

TEST(MavlinkCodec, AHeartbeatFrameHasTheSpecifiedBytes) {
  Encoder enc(1, 191);
  Heartbeat hb;
  hb.type = MAV_TYPE_ONBOARD_CONTROLLER;
  hb.autopilot = MAV_AUTOPILOT_INVALID;
  hb.custom_mode = 0x01020304;
  hb.system_status = MAV_STATE_ACTIVE;
  hb.mavlink_version = 3;
  const auto bytes = enc.encode(hb);
  ASSERT_EQ(bytes.size(), kHeaderV2 + 9 + 2);
  const std::vector<uint8_t> head = {0xFD, 9, 0, 0, 0, 1, 191, 0, 0, 0, 0x04, 0x03, 0x02, 0x01, 18, 8, 0, 4, 3};
  EXPECT_EQ(std::vector<uint8_t>(bytes.begin(), bytes.begin() + 19), head);
  uint16_t crc = crc_x25(std::span<const uint8_t>(bytes.data() + 1, kHeaderV2 - 1 + 9));
  const uint8_t extra = 50;
  crc = crc_x25(std::span<const uint8_t>(&extra, 1), crc);
  EXPECT_EQ(bytes[19], crc & 0xFF);
  EXPECT_EQ(bytes[20], crc >> 8);
  EXPECT_EQ(enc.next_sequence(), 1);
}

TEST(MavlinkCodec, TrailingZerosAreCutAndReadBackAsZero) {
  Encoder enc(1, 1);
  CommandLong cmd;
  cmd.command = MAV_CMD_COMPONENT_ARM_DISARM;
  cmd.param1 = 1.0F;
  cmd.target_system = 0;
  cmd.target_component = 0;
  const auto bytes = enc.encode(cmd);
  // param1 is at offset 0 and command at 28: everything after command (targets, confirmation) is zero.
  EXPECT_EQ(bytes[1], 30);
  Parser parser(Dialect::common());
  const auto frames = parse(parser, bytes);
  ASSERT_EQ(frames.size(), 1U);
  EXPECT_EQ(frames[0].payload.size(), 30U);
  EXPECT_EQ(frames[0].as<CommandLong>(), cmd);
  // An all-zero payload keeps one byte.
  const auto zero = enc.encode(CommandLong{});
  EXPECT_EQ(zero[1], 1);
  const auto f0 = parse(parser, zero);
  ASSERT_EQ(f0.size(), 1U);
  EXPECT_EQ(f0[0].as<CommandLong>(), CommandLong{});
}

TEST(MavlinkCodec, ExtensionFieldsRoundTripAndAreZeroFromAVersion1Sender) {
  CommandAck ack;
  ack.command = MAV_CMD_DO_SET_MODE;
  ack.result = MAV_RESULT_IN_PROGRESS;
  ack.progress = 42;
  ack.result_param2 = -7;
  ack.target_system = 255;
  ack.target_component = 190;
  Encoder enc(1, 1);
  Parser parser(Dialect::common());
  auto frames = parse(parser, enc.encode(ack));
  ASSERT_EQ(frames.size(), 1U);
  EXPECT_EQ(frames[0].as<CommandAck>(), ack);
  frames = parse(parser, enc.encode_v1(ack));
  ASSERT_EQ(frames.size(), 1U);
  EXPECT_EQ(frames[0].version, 1);
  const auto v1 = frames[0].as<CommandAck>();
  EXPECT_EQ(v1.command, ack.command);
  EXPECT_EQ(v1.result, ack.result);
  EXPECT_EQ(v1.progress, 0);
  EXPECT_EQ(v1.target_component, 0);
}

TEST(MavlinkCodec, EveryMessageOfArdupilotmegaRoundTripsThroughTheParser) {
  std::mt19937 rng(7);
  Encoder enc(42, 7);
  Parser parser(Dialect::ardupilotmega());
  std::size_t n = 0;
  for (const MessageInfo* m : Dialect::ardupilotmega().messages()) {
    std::vector<uint8_t> payload(m->max_length);
    for (auto& b : payload) b = static_cast<uint8_t>(rng());
    if (!payload.empty()) payload.back() = 1;  // nothing to cut: the whole payload must come back
    const auto frames = parse(parser, enc.encode_payload(m->id, m->crc_extra, payload));
    ASSERT_EQ(frames.size(), 1U) << m->name;
    EXPECT_EQ(frames[0].msgid, m->id);
    EXPECT_EQ(frames[0].info, m);
    EXPECT_EQ(frames[0].payload, payload) << m->name;
    ++n;
  }
  EXPECT_GT(n, 300U);
  EXPECT_EQ(parser.stats().frames, n);
  EXPECT_EQ(parser.sender(42, 7)->lost, 0U);
}

TEST(MavlinkCodec, AMessageIdOutsideTheDialectIsCountedNotDecoded) {
  // A cubepilot message is in ardupilotmega but not in common.
  Encoder enc(1, 1);
  CubepilotRawRc rc;
  rc.rc_raw[0] = 3;
  const auto bytes = enc.encode(rc);
  Parser common(Dialect::common());
  EXPECT_TRUE(parse(common, bytes).empty());
  EXPECT_GE(common.stats().unknown_id, 1U);
  Parser apm(Dialect::ardupilotmega());
  EXPECT_EQ(parse(apm, bytes).size(), 1U);
}

TEST(MavlinkCodec, DialectOfAnUnknownFileNamesTheKnownOnes) {
  const auto d = Dialect::of("nosuch");
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.error().message.find("nosuch"), std::string::npos);
  EXPECT_NE(d.error().message.find("common"), std::string::npos);
}

TEST(MavlinkParser, FindsEveryFrameBetweenGarbageAndAcrossAnySplit) {
  std::mt19937 rng(11);
  Encoder enc(1, 1);
  std::vector<uint8_t> stream;
  std::vector<std::vector<uint8_t>> sent;
  for (int k = 0; k < 200; ++k) {
    const int junk = static_cast<int>(rng() % 40);
    for (int j = 0; j < junk; ++j) {
      // Garbage rich in start markers, the worst case for resynchronisation.
      const uint32_t r = rng();
      stream.push_back(r % 5 == 0 ? kStxV2 : r % 7 == 0 ? kStxV1 : static_cast<uint8_t>(r >> 8));
    }
    Attitude a;
    a.time_boot_ms = static_cast<uint32_t>(k);
    a.roll = 0.01F * static_cast<float>(k);
    const auto f = enc.encode(a);
    sent.push_back(f);
    stream.insert(stream.end(), f.begin(), f.end());
  }
  // Feed in random chunks, including single bytes.
  Parser parser(Dialect::common());
  std::vector<Frame> frames;
  for (std::size_t i = 0; i < stream.size();) {
    const std::size_t n = std::min<std::size_t>(stream.size() - i, rng() % 64);
    parser.feed(std::span<const uint8_t>(stream.data() + i, n), frames);
    i += n;
  }
  parser.flush(frames);  // garbage just before the end may look like the start of an unfinished frame
  std::vector<uint32_t> times;
  for (const Frame& f : frames)
    if (f.msgid == Attitude::kId) times.push_back(f.as<Attitude>().time_boot_ms);
  // Every sent frame is found, in order (garbage could in principle forge a frame, 1 in 65536 per try).
  std::vector<uint32_t> expected(200);
  for (uint32_t k = 0; k < 200; ++k) expected[k] = k;
  std::vector<uint32_t> found;
  for (uint32_t t : times)
    if (t < 200 && (found.empty() || t > found.back())) found.push_back(t);
  EXPECT_EQ(found, expected) << "found " << found.size() << " of 200; frames " << frames.size() << ", bad crc "
                             << parser.stats().bad_crc << ", unknown " << parser.stats().unknown_id << ", missing " << [&] {
                               std::string m;
                               for (uint32_t k = 0; k < 200; ++k)
                                 if (std::find(found.begin(), found.end(), k) == found.end()) m += std::to_string(k) + " ";
                               return m;
                             }();
  EXPECT_GT(parser.stats().garbage_bytes, 1000U);
}

TEST(MavlinkParser, RandomAndMutatedStreamsNeverCrashAndKeepLittlePending) {
  std::mt19937 rng(5);
  Encoder enc(3, 4);
  Parser parser(Dialect::ardupilotmega());
  std::vector<Frame> frames;
  const auto& msgs = Dialect::ardupilotmega().messages();
  for (int round = 0; round < 3000; ++round) {
    const MessageInfo* m = msgs[rng() % msgs.size()];
    std::vector<uint8_t> payload(m->max_length);
    for (auto& b : payload) b = static_cast<uint8_t>(rng());
    auto bytes = enc.encode_payload(m->id, m->crc_extra, payload);
    const int flips = static_cast<int>(rng() % 3);
    for (int k = 0; k < flips; ++k) bytes[rng() % bytes.size()] ^= static_cast<uint8_t>(1U << (rng() % 8));
    if (rng() % 4 == 0) bytes.resize(rng() % bytes.size());
    parser.feed(bytes, frames);
  }
  EXPECT_GT(parser.stats().frames, 500U);
  EXPECT_GT(parser.stats().bad_crc, 100U);
  for (const Frame& f : frames) {
    ASSERT_NE(f.info, nullptr);
    EXPECT_LE(f.payload.size(), f.info->max_length > 0 ? f.info->max_length : 1U);
  }
}

TEST(MavlinkParser, CountsLostPacketsPerSenderFromSequenceNumbers) {
  Encoder a(1, 1);
  Encoder b(2, 1);
  Parser parser(Dialect::common());
  std::vector<Frame> frames;
  for (int k = 0; k < 300; ++k) {
    const auto fa = a.encode(Heartbeat{});
    const auto fb = b.encode(Heartbeat{});
    if (k % 10 != 3) parser.feed(fa, frames);  // 30 of a's frames lost, across the 255 -> 0 wrap
    parser.feed(fb, frames);
  }
  EXPECT_EQ(parser.sender(1, 1)->lost, 30U);
  EXPECT_EQ(parser.sender(1, 1)->frames, 270U);
  EXPECT_EQ(parser.sender(2, 1)->lost, 0U);
  EXPECT_EQ(parser.sender(9, 9), nullptr);
}

TEST(MavlinkSigning, SignedFramesPassWithTheKeyAndFailWithAnother) {
  const SigningKey key = SigningKey::from_passphrase("qwerty");
  Encoder enc(1, 1);
  enc.enable_signing(key, 5);
  enc.set_clock_unix_us(1'800'000'000'000'000ULL);
  const auto bytes = enc.encode(Heartbeat{});
  ASSERT_EQ(bytes.size(), kHeaderV2 + 1 + 2 + kSignatureLength);
  EXPECT_EQ(bytes[2], kIncompatSigned);
  EXPECT_EQ(bytes[kHeaderV2 + 3], 5);  // link id

  Parser good(Dialect::common(), ParserOptions{key, false, true});
  const auto frames = parse(good, bytes);
  ASSERT_EQ(frames.size(), 1U);
  ASSERT_TRUE(frames[0].signature.has_value());
  EXPECT_EQ(frames[0].signature->link_id, 5);
  EXPECT_EQ(frames[0].signature->timestamp_10us, signing_timestamp_from_unix_us(1'800'000'000'000'000ULL));

  Parser bad(Dialect::common(), ParserOptions{SigningKey::from_passphrase("other"), false, true});
  EXPECT_TRUE(parse(bad, bytes).empty());
  EXPECT_EQ(bad.stats().bad_signature, 1U);

  // A replayed older frame and a tampered one are refused.
  const auto newer = enc.encode(Heartbeat{});
  EXPECT_EQ(parse(good, newer).size(), 1U);
  EXPECT_TRUE(parse(good, bytes).empty());
  EXPECT_EQ(good.stats().replayed, 1U);
  auto tampered = enc.encode(Heartbeat{});
  tampered[tampered.size() - 1] ^= 1;
  EXPECT_TRUE(parse(good, tampered).empty());
  EXPECT_EQ(good.stats().bad_signature, 1U);
  // The next genuine frame still passes: its timestamp grew.
  EXPECT_EQ(parse(good, enc.encode(Heartbeat{})).size(), 1U);
}

TEST(MavlinkSigning, UnsignedFramesAreRefusedOnlyWhenTheLinkRequiresSignatures) {
  const SigningKey key = SigningKey::from_passphrase("k");
  Encoder plain(1, 1);
  const auto bytes = plain.encode(Heartbeat{});
  Parser strict(Dialect::common(), ParserOptions{key, false, true});
  EXPECT_TRUE(parse(strict, bytes).empty());
  EXPECT_EQ(strict.stats().unsigned_rejected, 1U);
  Parser lenient(Dialect::common(), ParserOptions{key, true, true});
  EXPECT_EQ(parse(lenient, bytes).size(), 1U);
  // Unknown incompatibility flags are refused (the spec says such frames must be dropped).
  auto flagged = bytes;
  flagged[2] = 0x02;
  Parser p(Dialect::common());
  EXPECT_TRUE(parse(p, flagged).empty());
  EXPECT_EQ(p.stats().bad_flags, 1U);
}

TEST(MavlinkJson, DecodesFieldsByNameWithCharArraysAsStrings) {
  Statustext st;
  st.severity = MAV_SEVERITY_WARNING;
  const std::string text = "battery low";
  std::copy(text.begin(), text.end(), st.text.begin());
  std::array<uint8_t, Statustext::kMaxLength> payload{};
  st.pack(payload);
  const auto j = fields_json(*Dialect::common().find(Statustext::kId), payload);
  EXPECT_EQ(j["severity"], 4);
  EXPECT_EQ(j["text"], "battery low");
}

}  // namespace
}  // namespace skytrack::mavlink
