// Flight logs: what TlogWriter writes, read_tlog reads back record by record, in the telemetry-log layout
// (8 bytes big-endian Unix microseconds, then the frame as on the wire).
#include "skytrack/mavlink/tlog.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "skytrack/mavlink/gen/common.hpp"

namespace skytrack::mavlink {
namespace {

TEST(Tlog, WritesAndReadsBackEveryRecordAndSkipsABrokenOne) {
  const auto path = (std::filesystem::temp_directory_path() / "skytrack_tlog_test.tlog").string();
  Encoder enc(1, 191);
  Heartbeat hb;
  hb.type = MAV_TYPE_ONBOARD_CONTROLLER;
  CommandLong c;
  c.command = MAV_CMD_COMPONENT_ARM_DISARM;
  c.param1 = 1.0F;
  const auto f1 = enc.encode(hb);
  const auto f2 = enc.encode(c);
  {
    auto w = TlogWriter::open(path);
    ASSERT_TRUE(w.ok());
    ASSERT_TRUE(w->write(1'700'000'000'000'000ULL, f1).ok());
    ASSERT_TRUE(w->write(1'700'000'000'100'000ULL, f2).ok());
    EXPECT_EQ(w->records(), 2U);
  }
  {
    std::ifstream in(path, std::ios::binary);
    uint8_t t[8];
    in.read(reinterpret_cast<char*>(t), 8);
    EXPECT_EQ(t[0], 0x00);  // big-endian: the high byte first
    EXPECT_EQ(t[7], 0x00);
    uint8_t stx = 0;
    in.read(reinterpret_cast<char*>(&stx), 1);
    EXPECT_EQ(stx, 0xFD);
  }
  auto r = read_tlog(path);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->records.size(), 2U);
  EXPECT_EQ(r->records[0].unix_us, 1'700'000'000'000'000ULL);
  EXPECT_EQ(r->records[0].frame.msgid, Heartbeat::kId);
  EXPECT_EQ(r->records[1].frame.as<CommandLong>().command, MAV_CMD_COMPONENT_ARM_DISARM);
  EXPECT_EQ(r->records[1].frame.raw, f2);
  // A damaged byte in the first frame: that record is counted bad, the next one still read.
  {
    std::fstream f(path, std::ios::binary | std::ios::in | std::ios::out);
    f.seekp(8 + 12);
    f.put(static_cast<char>(0x5A));
  }
  r = read_tlog(path);
  ASSERT_TRUE(r.ok());
  EXPECT_GE(r->bad_records, 1U);
  ASSERT_FALSE(r->records.empty());
  EXPECT_EQ(r->records.back().frame.msgid, CommandLong::kId);
  EXPECT_EQ(r->records.back().unix_us, 1'700'000'000'100'000ULL);
  std::filesystem::remove(path);
  EXPECT_FALSE(read_tlog(path).ok());
}

}  // namespace
}  // namespace skytrack::mavlink
