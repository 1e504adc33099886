// The codec against independent MAVLink implementations (npm, exact versions in test/peer/package.json,
// installed by scripts/install-peers.sh): node-mavlink 2.3.0's parser on its 3412-packet capture, and
// mavlink-mappings 1.0.0's CRC_EXTRA table. Skips, saying why, without Node.js or the installed peers.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <cctype>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "skytrack/mavlink/codec.hpp"
#include "skytrack/mavlink/fields_json.hpp"
#include "skytrack/mavlink/gen/ardupilotmega.hpp"
#include "skytrack/mavlink/transport.hpp"

namespace skytrack::mavlink {
namespace {

namespace fs = std::filesystem;

const fs::path kPeerDir = fs::path(SKYTRACK_SOURCE_DIR) / "modules/mavlink/test/peer";

std::string peer_missing() {
  if (std::system("node --version > /dev/null 2>&1") != 0) return "Node.js (node) is not on PATH";
  if (!fs::exists(kPeerDir / "node_modules/node-mavlink/package.json"))
    return "the npm peers are not installed (scripts/install-peers.sh installs them into " + kPeerDir.string() + ")";
  return "";
}

// stdout of `node script args`, or an empty string when it fails.
std::string run_node(const std::string& script, const std::string& arg = "") {
  const std::string cmd = "cd '" + kPeerDir.string() + "' && node " + script + (arg.empty() ? "" : " '" + arg + "'");
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return "";
  std::string out;
  char buf[65536];
  std::size_t n = 0;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  return pclose(p) == 0 ? out : "";
}

#define SKIP_WITHOUT_PEERS()                      \
  do {                                            \
    const std::string why = peer_missing();       \
    if (!why.empty()) GTEST_SKIP() << why;        \
  } while (0)

// camelCase (mavlink-mappings' field names) back to the XML's snake_case.
std::string snake(const std::string& camel) {
  std::string out;
  for (char c : camel) {
    if (std::isupper(static_cast<unsigned char>(c)) != 0) {
      out += '_';
      out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    } else {
      out += c;
    }
  }
  return out;
}

// CRC_EXTRA from a field list as mavlink-mappings gives it, with our CRC: "NAME " then "TYPE NAME " (and
// the array length) for each base field in wire order.
uint8_t crc_extra_of(const std::string& message, const nlohmann::json& fields) {
  auto add = [](const std::string& s, uint16_t crc) {
    return crc_x25(std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(s.data()), s.size()), crc);
  };
  uint16_t crc = add(message + " ", 0xFFFF);
  for (const auto& f : fields) {
    if (f[3].get<bool>()) continue;  // extension
    std::string type = f[1].get<std::string>();
    if (type.size() > 2 && type.ends_with("[]")) type.resize(type.size() - 2);
    if (type == "uint8_t_mavlink_version") type = "uint8_t";
    crc = add(type + " ", crc);
    crc = add(snake(f[0].get<std::string>()) + " ", crc);
    const auto len = f[2].get<int>();
    if (len > 0) {
      const auto b = static_cast<uint8_t>(len);
      crc = crc_x25(std::span<const uint8_t>(&b, 1), crc);
    }
  }
  return static_cast<uint8_t>((crc & 0xFF) ^ (crc >> 8));
}

// A field name without case or underscores: mavlink-mappings' camelCase and the XML's name compare equal.
std::string folded(const std::string& name) {
  std::string out;
  for (char c : name)
    if (c != '_') out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// Our base fields' names, types and array lengths in wire order, as mavlink-mappings writes them.
std::vector<std::tuple<std::string, std::string, int>> base_layout(const MessageInfo& m) {
  static const char* kNames[] = {"char", "uint8_t", "int8_t", "uint16_t", "int16_t", "uint32_t",
                                 "int32_t", "uint64_t", "int64_t", "float", "double"};
  std::vector<std::tuple<std::string, std::string, int>> out;
  for (uint16_t k = 0; k < m.field_count; ++k)
    if (!m.fields[k].extension)
      out.emplace_back(folded(m.fields[k].name), kNames[static_cast<int>(m.fields[k].type)], m.fields[k].array_length);
  return out;
}

std::vector<std::tuple<std::string, std::string, int>> base_layout(const nlohmann::json& fields) {
  std::vector<std::tuple<std::string, std::string, int>> out;
  for (const auto& f : fields) {
    if (f[3].get<bool>()) continue;
    std::string type = f[1].get<std::string>();
    if (type.ends_with("[]")) type.resize(type.size() - 2);
    if (type == "uint8_t_mavlink_version") type = "uint8_t";
    out.emplace_back(folded(f[0].get<std::string>()), type, f[2].get<int>());
  }
  return out;
}

TEST(MavlinkPeer, CrcExtraOfEveryMessageEqualsMavlinkMappings) {
  SKIP_WITHOUT_PEERS();
  const std::string out = run_node("crc_extra.cjs");
  ASSERT_FALSE(out.empty()) << "crc_extra.cjs failed";
  const auto theirs = nlohmann::json::parse(out);
  const Dialect& ours = Dialect::ardupilotmega();
  int compared = 0;
  int common_compared = 0;
  std::vector<std::string> only_theirs;
  std::vector<std::string> redefined;
  for (const auto& [id, m] : theirs.items()) {
    const MessageInfo* info = ours.find(static_cast<uint32_t>(std::stoul(id)));
    if (info == nullptr) {
      only_theirs.push_back(m["name"].get<std::string>());
      continue;
    }
    EXPECT_EQ(m["name"].get<std::string>(), info->name) << "id " << id;
    if (base_layout(*info) == base_layout(m["fields"])) {
      // The same base fields as in our definitions: the same CRC_EXTRA.
      EXPECT_EQ(m["crc_extra"].get<int>(), info->crc_extra) << info->name;
      ++compared;
      if (m["dialect"] == "common" || m["dialect"] == "minimal") ++common_compared;
    } else {
      // A message whose base fields the definitions changed since mavlink-mappings 1.0.0 (ESC_INFO's
      // temperature became int16_t; fields of OPEN_DRONE_ID_* were renamed or retyped): its CRC_EXTRA changes with them.
      redefined.push_back(info->name);
      // Their CRC_EXTRA, recomputed by our CRC from their own field list, is theirs: the algorithm agrees.
      EXPECT_EQ(crc_extra_of(info->name, m["fields"]), m["crc_extra"].get<int>()) << info->name;
      EXPECT_NE(m["crc_extra"].get<int>(), info->crc_extra) << info->name << ": a changed layout with the same CRC_EXTRA";
    }
  }
  std::ostringstream list;
  for (const auto& n : only_theirs) list << n << ' ';
  std::ostringstream changed;
  for (const auto& n : redefined) changed << n << ' ';
  RecordProperty("compared", compared);
  RecordProperty("redefined_since_1_0_0", changed.str());
  RecordProperty("only_in_mavlink_mappings", list.str());
  std::cout << "CRC_EXTRA equal for " << compared << " messages (" << common_compared << " of minimal/common); base fields "
            << "redefined since mavlink-mappings 1.0.0: " << changed.str() << "; only in mavlink-mappings: " << list.str() << "\n";
  EXPECT_GT(compared, 250);
  EXPECT_GT(common_compared, 180);
  EXPECT_LT(redefined.size(), 10U) << changed.str();
  EXPECT_LT(only_theirs.size(), 20U) << list.str();
}

// node-mavlink's value (64-bit integers as decimal strings) against ours; numbers exactly (a float read
// as a double is exact in both), arrays element by element.
bool same_value(const nlohmann::json& theirs, const nlohmann::ordered_json& ours) {
  if (theirs.is_array()) {
    if (!ours.is_array() || ours.size() != theirs.size()) return false;
    for (std::size_t i = 0; i < theirs.size(); ++i)
      if (!same_value(theirs[i], ours[i])) return false;
    return true;
  }
  if (theirs.is_string() && ours.is_number_unsigned()) return theirs.get<std::string>() == std::to_string(ours.get<uint64_t>());
  if (theirs.is_string() && ours.is_number_integer()) return theirs.get<std::string>() == std::to_string(ours.get<int64_t>());
  if (theirs.is_string() && ours.is_string()) return theirs.get<std::string>() == ours.get<std::string>();
  if (theirs.is_number() && ours.is_number()) return theirs.get<double>() == ours.get<double>();
  return theirs.is_null() && ours.is_null();
}

TEST(MavlinkPeer, EveryPacketOfNodeMavlinksCaptureDecodesAsNodeMavlinkDecodesIt) {
  SKIP_WITHOUT_PEERS();
  const fs::path capture = kPeerDir / "node_modules/node-mavlink/examples/mavlink-v2-3412-packets.bin";
  ASSERT_TRUE(fs::exists(capture)) << capture;
  std::ifstream in(capture, std::ios::binary);
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());

  // Ours: every frame the capture holds, whatever its id (a frame of an id we do not know cannot have its
  // CRC checked, so it is counted apart).
  Parser parser(Dialect::ardupilotmega());
  std::vector<Frame> frames;
  parser.feed(bytes, frames);

  std::istringstream lines(run_node("decode.cjs", capture.string()));
  std::vector<nlohmann::json> theirs;
  std::set<uint32_t> node_knows;
  for (std::string line; std::getline(lines, line);) {
    if (line.empty()) continue;
    auto j = nlohmann::json::parse(line);
    if (j.contains("known_ids")) {
      for (const auto& id : j["known_ids"]) node_knows.insert(id.get<uint32_t>());
    } else {
      theirs.push_back(std::move(j));
    }
  }
  ASSERT_FALSE(theirs.empty()) << "decode.cjs failed";
  ASSERT_FALSE(node_knows.empty()) << "decode.cjs printed no known ids";

  // The capture's name says 3412 packets: we find them all, every CRC good.
  EXPECT_EQ(frames.size(), 3412U);
  EXPECT_EQ(parser.stats().bad_crc, 0U);
  EXPECT_EQ(parser.stats().garbage_bytes, 0U);
  // node-mavlink drops the frames of ids it has no CRC_EXTRA for (its mappings predate them); every other
  // frame both decode alike, in the same order.
  std::vector<const Frame*> comparable;
  std::map<std::string, int> node_lacks;
  for (const Frame& f : frames) {
    if (node_knows.count(f.msgid) != 0) {
      comparable.push_back(&f);
    } else {
      ++node_lacks[f.info->name];
    }
  }
  std::ostringstream lacks;
  for (const auto& [name, n] : node_lacks) lacks << name << " x" << n << ' ';
  std::cout << frames.size() << " frames; node-mavlink decodes " << theirs.size() << "; ids it lacks: " << lacks.str() << "\n";
  RecordProperty("node_mavlink_lacks", lacks.str());
  ASSERT_EQ(comparable.size(), theirs.size()) << lacks.str();
  int fields_compared = 0;
  for (std::size_t k = 0; k < comparable.size(); ++k) {
    const Frame& f = *comparable[k];
    const auto& t = theirs[k];
    ASSERT_EQ(t["msgid"].get<uint32_t>(), f.msgid) << "packet " << k;
    EXPECT_EQ(t["sysid"].get<int>(), f.sysid) << "packet " << k;
    EXPECT_EQ(t["compid"].get<int>(), f.compid) << "packet " << k;
    EXPECT_EQ(t["seq"].get<int>(), f.seq) << "packet " << k;
    EXPECT_EQ(t["length"].get<std::size_t>(), f.payload.size()) << "packet " << k;
    ASSERT_TRUE(t.contains("fields")) << "node-mavlink has no class for id " << f.msgid;
    const auto mine = fields_json(*f.info, f.payload);
    for (const auto& [name, value] : t["fields"].items()) {
      ASSERT_TRUE(mine.contains(name)) << f.info->name << "." << name;
      EXPECT_TRUE(same_value(value, mine[name])) << f.info->name << "." << name << " packet " << k << ": node-mavlink "
                                                  << value.dump() << ", ours " << mine[name].dump();
      ++fields_compared;
    }
  }
  RecordProperty("packets", static_cast<int>(frames.size()));
  RecordProperty("fields_compared", fields_compared);
  EXPECT_GT(fields_compared, 20000);
}

// One message of the exchange: its name, its payload as we pack it, and how it is sent.
struct Sent {
  const MessageInfo* info;
  std::vector<uint8_t> payload;  // untruncated
  bool is_signed;
};

template <class M>
void add(std::vector<Sent>& out, const M& m) {
  std::vector<uint8_t> payload(M::kMaxLength);
  m.pack(std::span<uint8_t, M::kMaxLength>(payload.data(), M::kMaxLength));
  for (bool is_signed : {false, true}) out.push_back({Dialect::common().find(M::kId), payload, is_signed});
}

// The messages the issue names: what a companion sends an autopilot (and a heartbeat).
std::vector<Sent> exchange_messages() {
  std::vector<Sent> out;
  Heartbeat hb;
  hb.type = MAV_TYPE_QUADROTOR;
  hb.autopilot = MAV_AUTOPILOT_PX4;
  hb.base_mode = MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | MAV_MODE_FLAG_SAFETY_ARMED;
  hb.custom_mode = 6U << 16;  // PX4 main mode OFFBOARD
  hb.system_status = MAV_STATE_ACTIVE;
  hb.mavlink_version = 3;
  add(out, hb);
  CommandLong cmd;
  cmd.command = MAV_CMD_DO_SET_MODE;
  cmd.param1 = MAV_MODE_FLAG_CUSTOM_MODE_ENABLED;
  cmd.param2 = 6.0F;
  cmd.target_system = 1;
  cmd.target_component = 1;
  add(out, cmd);
  SetPositionTargetLocalNed sp;
  sp.time_boot_ms = 123456;
  sp.coordinate_frame = MAV_FRAME_LOCAL_NED;
  sp.type_mask = 0x05C7;  // velocity and yaw rate only
  sp.vx = 1.5F;
  sp.vy = -0.25F;
  sp.vz = 0.1F;
  sp.yaw_rate = 0.3F;
  sp.target_system = 1;
  sp.target_component = 1;
  add(out, sp);
  GimbalManagerSetPitchyaw g;
  g.target_system = 1;
  g.target_component = 1;
  g.pitch = -0.7F;
  g.yaw = 0.2F;
  g.pitch_rate = 0.05F;
  g.yaw_rate = -0.1F;
  add(out, g);
  FollowTarget ft;
  ft.timestamp = 987654321;
  ft.est_capabilities = 3;
  ft.lat = 473977420;
  ft.lon = 85455940;
  ft.alt = 488.5F;
  ft.vel = {1.25F, -0.5F, 0.0F};
  ft.acc = {0.0F, 0.125F, 0.0F};
  ft.attitude_q = {1.0F, 0.0F, 0.0F, 0.0F};
  ft.rates = {0.0F, 0.0F, 0.25F};
  ft.position_cov = {0.5F, 0.5F, 1.0F};
  ft.custom_state = 7;
  add(out, ft);
  return out;
}

TEST(MavlinkPeer, NodeMavlinkAndWeUnderstandEachOtherOverUdpSignedAndUnsigned) {
  SKIP_WITHOUT_PEERS();
  const std::string passphrase = "skytrack peer test";
  const SigningKey key = SigningKey::from_passphrase(passphrase);
  const auto sent = exchange_messages();

  auto link = open_transport("udp://127.0.0.1:0");
  ASSERT_TRUE(link.ok()) << link.error().describe();
  Transport& udp = **link;

  // The spec node-mavlink sends from: the same messages, by field name.
  nlohmann::json spec = nlohmann::json::array();
  for (const Sent& m : sent)
    spec.push_back({{"name", m.info->name}, {"signed", m.is_signed}, {"sysid", 1}, {"compid", 1},
                    {"fields", nlohmann::json::parse(fields_json(*m.info, m.payload).dump())}});
  const fs::path spec_path = fs::temp_directory_path() / ("skytrack_mavlink_spec_" + std::to_string(::getpid()) + ".json");
  std::ofstream(spec_path) << spec.dump();

  const std::string cmd = "cd '" + kPeerDir.string() + "' && timeout 20 node udp_peer.cjs " + std::to_string(udp.local_port()) +
                          " '" + passphrase + "' '" + spec_path.string() + "'";
  FILE* node = popen(cmd.c_str(), "r");
  ASSERT_NE(node, nullptr);
  auto read_line = [&]() -> std::string {
    char buf[65536];
    return fgets(buf, sizeof buf, node) != nullptr ? std::string(buf) : std::string();
  };
  const std::string first = read_line();
  ASSERT_FALSE(first.empty()) << "udp_peer.cjs printed nothing";
  ASSERT_TRUE(nlohmann::json::parse(first).contains("port")) << first;

  // node-mavlink -> us: every message, each signature good.
  Parser parser(Dialect::common(), ParserOptions{key, true, true});
  std::vector<Frame> frames;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (frames.size() < sent.size() && std::chrono::steady_clock::now() < deadline) {
    auto bytes = udp.receive(std::chrono::milliseconds(200));
    ASSERT_TRUE(bytes.ok()) << bytes.error().describe();
    parser.feed(*bytes, frames);
    parser.flush(frames);
  }
  ASSERT_EQ(frames.size(), sent.size()) << "received " << frames.size() << " of node-mavlink's packets";
  EXPECT_EQ(parser.stats().bad_signature, 0U);
  for (std::size_t k = 0; k < sent.size(); ++k) {
    EXPECT_EQ(frames[k].msgid, sent[k].info->id) << k;
    EXPECT_EQ(frames[k].signature.has_value(), sent[k].is_signed) << sent[k].info->name;
    EXPECT_EQ(fields_json(*frames[k].info, frames[k].payload), fields_json(*sent[k].info, sent[k].payload))
        << sent[k].info->name << (sent[k].is_signed ? " signed" : "");
  }

  // us -> node-mavlink: the same messages from our encoder (replies go to node's socket).
  Encoder plain(1, 191);
  Encoder signer(1, 191);
  signer.enable_signing(key, 7);
  signer.set_clock_unix_us(static_cast<uint64_t>(
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch()).count()));
  for (const Sent& m : sent) {
    Encoder& enc = m.is_signed ? signer : plain;
    const auto status = udp.send(enc.encode_payload(m.info->id, m.info->crc_extra, m.payload));
    ASSERT_TRUE(status.ok()) << status.error().describe();
  }
  std::vector<nlohmann::json> decoded;
  for (std::string line = read_line(); !line.empty(); line = read_line()) {
    auto j = nlohmann::json::parse(line);
    if (j.contains("done")) break;
    decoded.push_back(std::move(j));
  }
  pclose(node);
  fs::remove(spec_path);
  ASSERT_EQ(decoded.size(), sent.size()) << "node-mavlink decoded " << decoded.size() << " of our packets";
  for (std::size_t k = 0; k < sent.size(); ++k) {
    const auto& d = decoded[k];
    EXPECT_EQ(d["name"], sent[k].info->name) << k;
    EXPECT_EQ(d["sysid"], 1);
    EXPECT_EQ(d["compid"], 191);
    EXPECT_EQ(d["signed"].get<bool>(), sent[k].is_signed) << sent[k].info->name;
    if (sent[k].is_signed) EXPECT_TRUE(d["signature_ok"].get<bool>()) << sent[k].info->name << ": node-mavlink rejects our signature";
    const auto mine = fields_json(*sent[k].info, sent[k].payload);
    for (const auto& [name, value] : d["fields"].items())
      EXPECT_TRUE(same_value(value, mine[name])) << sent[k].info->name << "." << name << ": node-mavlink " << value.dump()
                                                 << ", ours " << mine[name].dump();
  }
}

}  // namespace
}  // namespace skytrack::mavlink
