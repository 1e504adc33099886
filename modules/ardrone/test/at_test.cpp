// AT commands against the Developer Guide's own numbers (SDK 2.0, chapter 6) and round trips through
// our parser; bad input counted, never a crash.
#include <gtest/gtest.h>

#include <random>

#include "skytrack/ardrone/at.hpp"

namespace skytrack::ardrone {
namespace {

std::string enc(const AtCommand& c, uint32_t seq, const AtParams& p = {}) {
  Result<std::string> r = encode_at(c, seq, p);
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().describe());
  return r.ok() ? r.value() : "";
}

TEST(AtEncode, FloatAsIeeeBitPatternAsInTheGuide) {
  // Developer Guide 6.1.1: -0.8 is stored as 0xBF4CCCCD = -1085485875.
  EXPECT_EQ(float_to_at_int(-0.8F), -1085485875);
  EXPECT_EQ(float_to_at_int(0.0F), 0);
  EXPECT_EQ(float_to_at_int(-0.0F), std::numeric_limits<int32_t>::min());
  EXPECT_EQ(float_to_at_int(1.0F), 0x3F800000);
  EXPECT_EQ(at_int_to_float(-1085485875), -0.8F);
}

TEST(AtEncode, RefTakeoffLandEmergencyOnTheBaseBits) {
  // Developer Guide, AT*REF: take off 0x11540200 = 290718208, land 0x11540000 = 290717696, emergency bit 8.
  EXPECT_EQ(enc(Ref{.takeoff = true}, 1), "AT*REF=1,290718208\r");
  EXPECT_EQ(enc(Ref{}, 2), "AT*REF=2,290717696\r");
  EXPECT_EQ(enc(Ref{.emergency = true}, 3), "AT*REF=3,290717952\r");
  AtParams no_base;
  no_base.ref_base_bits = 0;
  EXPECT_EQ(enc(Ref{.takeoff = true}, 4, no_base), "AT*REF=4,512\r");
}

TEST(AtEncode, EveryCommand) {
  EXPECT_EQ(enc(Pcmd{kPcmdProgressive, -0.8F, 0.0F, 0.5F, 1.0F}, 5), "AT*PCMD=5,1,-1085485875,0,1056964608,1065353216\r");
  EXPECT_EQ(enc(Pcmd{}, 6), "AT*PCMD=6,0,0,0,0,0\r");
  EXPECT_EQ(enc(PcmdMag{kPcmdProgressive | kPcmdAbsoluteControl, 0, 0, 0, 0, -0.8F, 0.5F}, 7),
            "AT*PCMD_MAG=7,5,0,0,0,0,-1085485875,1056964608\r");
  EXPECT_EQ(enc(Ftrim{}, 8), "AT*FTRIM=8\r");
  EXPECT_EQ(enc(Config{"general:navdata_demo", "TRUE"}, 9), "AT*CONFIG=9,\"general:navdata_demo\",\"TRUE\"\r");
  EXPECT_EQ(enc(ConfigIds{"d2e081a3", "be27e2e4", "d87f7e0c"}, 10), "AT*CONFIG_IDS=10,\"d2e081a3\",\"be27e2e4\",\"d87f7e0c\"\r");
  EXPECT_EQ(enc(Comwdg{}, 11), "AT*COMWDG=11\r");
  EXPECT_EQ(enc(Ctrl{5, 0}, 12), "AT*CTRL=12,5,0\r");
}

TEST(AtEncode, BadStringsAndOversizedCommandsAreRejectedByName) {
  Result<std::string> r = encode_at(Config{"a\"b", "x"}, 1);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("'key'"), std::string::npos);
  r = encode_at(ConfigIds{"s", "u", "a\rb"}, 1);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("application_id"), std::string::npos);
  r = encode_at(Config{"k", std::string(1100, 'x')}, 1);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("max_packet_bytes"), std::string::npos);
}

TEST(AtEncoder, NumbersAndBatchesWithinTheLimit) {
  AtEncoder encoder;
  EXPECT_EQ(encoder.next_sequence(), 1u);
  std::vector<AtCommand> cmds;
  for (int i = 0; i < 100; ++i) cmds.emplace_back(Pcmd{kPcmdProgressive, -0.123F * static_cast<float>(i), 0.25F, -0.5F, 0.75F});
  Result<std::vector<std::string>> packets = encoder.encode(cmds);
  ASSERT_TRUE(packets.ok());
  EXPECT_GT(packets->size(), 1u);
  std::size_t total = 0;
  uint32_t expect_seq = 1;
  for (const std::string& p : *packets) {
    EXPECT_LE(p.size(), kAtMaxPacketBytes);
    AtDatagram d = parse_at_datagram(p);
    EXPECT_EQ(d.malformed, 0u);
    for (const ParsedAt& c : d.commands) EXPECT_EQ(c.sequence, expect_seq++);
    total += d.commands.size();
  }
  EXPECT_EQ(total, 100u);
  EXPECT_EQ(encoder.next_sequence(), 101u);
  // A failing batch consumes nothing.
  std::vector<AtCommand> bad = {Ftrim{}, Config{"\"", ""}};
  EXPECT_FALSE(encoder.encode(bad).ok());
  EXPECT_EQ(encoder.next_sequence(), 101u);
}

TEST(AtParse, RoundTripEveryCommand) {
  const std::vector<AtCommand> cmds = {Ref{true, false}, Ref{false, true},
                                       Pcmd{3, -0.8F, 0.1F, -0.0F, 1.0F},
                                       PcmdMag{5, 0.5F, -0.5F, 0.25F, -0.25F, 0.9F, 0.1F},
                                       Ftrim{}, Config{"control:altitude_max", "3000"},
                                       Config{"leds:leds_anim", "9,1073741824,3"},
                                       ConfigIds{"a", "b", "c"}, Comwdg{}, Ctrl{4, 0}};
  AtEncoder encoder;
  auto packets = encoder.encode(cmds);
  ASSERT_TRUE(packets.ok());
  ASSERT_EQ(packets->size(), 1u);
  AtDatagram d = parse_at_datagram(packets->front());
  EXPECT_EQ(d.malformed, 0u);
  EXPECT_EQ(d.unknown, 0u);
  ASSERT_EQ(d.commands.size(), cmds.size());
  for (std::size_t i = 0; i < cmds.size(); ++i) {
    // Same command: re-encoding gives the same text.
    EXPECT_EQ(enc(d.commands[i].command, 7), enc(cmds[i], 7)) << i;
  }
  const auto& pcmd = std::get<Pcmd>(d.commands[2].command);
  EXPECT_TRUE(std::signbit(pcmd.vertical_speed_fraction));
  EXPECT_EQ(pcmd.roll_fraction, -0.8F);
}

TEST(AtParse, MalformedAndUnknownAreCountedAndSkipped) {
  const std::string text =
      "AT*REF=1,290718208\r"      // ok
      "AT*PCMD=2,1,0,0\r"         // too few arguments
      "AT*CALIB=3,0\r"            // unknown to us (valid syntax)
      "XX*REF=4,0\r"              // not AT
      "AT*REF=x,0\r"              // bad sequence
      "AT*REF=5,99999999999\r"    // beyond 32 bits
      "AT*CONFIG=6,\"a\",\"b\r"   // unterminated string
      "AT*CONFIG=7,1,2\r"         // numbers where strings belong
      "AT*FTRIM=8\r"              // ok
      "AT*COMWDG=9";              // no final CR: truncated
  AtDatagram d = parse_at_datagram(text);
  EXPECT_EQ(d.commands.size(), 2u);
  EXPECT_EQ(d.unknown, 1u);
  ASSERT_EQ(d.unknown_names.size(), 1u);
  EXPECT_EQ(d.unknown_names[0], "CALIB");
  EXPECT_EQ(d.malformed, 7u);
  // Over the size limit: the whole datagram is rejected.
  std::string big;
  while (big.size() <= 1024) big += "AT*FTRIM=1\r";
  AtDatagram o = parse_at_datagram(big);
  EXPECT_TRUE(o.oversized);
  EXPECT_TRUE(o.commands.empty());
}

TEST(AtParser, SequenceRulesOfTheDrone) {
  AtParser parser;
  auto feed = [&](const std::string& s) {
    return parser.feed(std::span(reinterpret_cast<const uint8_t*>(s.data()), s.size())).size();
  };
  EXPECT_EQ(feed("AT*FTRIM=5\rAT*FTRIM=6\r"), 2u);
  EXPECT_EQ(feed("AT*FTRIM=6\rAT*FTRIM=3\r"), 0u);  // stale
  EXPECT_EQ(feed("AT*FTRIM=1\r"), 1u);              // 1 resets
  EXPECT_EQ(feed("AT*FTRIM=2\r"), 1u);
  EXPECT_EQ(parser.stats().stale, 2u);
  EXPECT_EQ(parser.stats().commands, 4u);
  EXPECT_EQ(parser.stats().datagrams, 4u);
}

TEST(AtParse, BoundedRandomAndMutatedInputNeverCrash) {
  std::mt19937 rng(14);  // fixed seed: the same inputs every run
  AtEncoder encoder;
  const std::vector<AtCommand> cmds = {Ref{true, false}, Pcmd{1, 0.5F, -0.5F, 0.1F, 0.2F}, Config{"k", "v"}, Ctrl{5, 0}};
  const std::string good = encoder.encode(cmds).value().front();
  std::size_t total_ok = 0;
  for (int i = 0; i < 5000; ++i) {
    std::string s = good;
    const int edits = 1 + static_cast<int>(rng() % 6);
    for (int e = 0; e < edits; ++e) {
      const std::size_t at = rng() % (s.size() + 1);
      switch (rng() % 3) {
        case 0: if (at < s.size()) s[at] = static_cast<char>(rng()); break;
        case 1: s.insert(at, 1, static_cast<char>(rng())); break;
        default: if (at < s.size()) s.erase(at, 1); break;
      }
    }
    if (i % 7 == 0) s.resize(rng() % (s.size() + 1));  // truncated
    AtDatagram d = parse_at_datagram(s);
    EXPECT_LE(d.commands.size() + d.malformed + d.unknown, 1 + static_cast<std::size_t>(std::count(s.begin(), s.end(), '\r')));
    total_ok += d.commands.size();
  }
  EXPECT_GT(total_ok, 0u);
}

}  // namespace
}  // namespace skytrack::ardrone
