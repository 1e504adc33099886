// The protocol code against an independent AR.Drone 2.0 client: npm ar-drone 0.3.3 (exact version in
// test/peer/package.json, installed by scripts/install-peers.sh). Its real captures (navdata.bin,
// pave.bin, pave-68.bin, read from node_modules, not copied into the tree) are parsed by both sides and
// compared field by field; its AT command builder and ours must emit byte-identical text. Skips,
// saying why, without Node.js or the installed package.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "skytrack/ardrone/at.hpp"
#include "skytrack/ardrone/navdata.hpp"
#include "skytrack/ardrone/pave.hpp"

namespace skytrack::ardrone {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const fs::path kPeerDir = fs::path(SKYTRACK_SOURCE_DIR) / "modules/ardrone/test/peer";
const fs::path kFixtures = kPeerDir / "node_modules/ar-drone/test/fixtures";

std::string peer_missing() {
  if (std::system("node --version > /dev/null 2>&1") != 0) return "Node.js (node) is not on PATH";
  if (!fs::exists(kPeerDir / "node_modules/ar-drone/package.json"))
    return "npm ar-drone 0.3.3 is not installed (scripts/install-peers.sh installs it into " + kPeerDir.string() + ")";
  return "";
}

#define SKIP_WITHOUT_PEER()                  \
  do {                                       \
    const std::string why = peer_missing();  \
    if (!why.empty()) GTEST_SKIP() << why;   \
  } while (0)

// stdout of the shell command run in the peer folder; empty when it fails.
std::string run(const std::string& command) {
  const std::string cmd = "cd '" + kPeerDir.string() + "' && " + command + " 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return "";
  std::string out;
  char buf[65536];
  std::size_t n = 0;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  return pclose(p) == 0 ? out : "";
}

std::vector<uint8_t> read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(ArdronePeer, NavdataCaptureReadsToTheSameValues) {
  SKIP_WITHOUT_PEER();
  const fs::path file = kFixtures / "navdata.bin";
  const std::string text = run("node navdata.cjs '" + file.string() + "'");
  ASSERT_FALSE(text.empty()) << "ar-drone's parser failed on " << file;
  const json peer = json::parse(text);
  const std::vector<uint8_t> bytes = read_file(file);
  Result<Navdata> r = parse_navdata(bytes);
  ASSERT_TRUE(r.ok()) << r.error().describe();
  const Navdata& nd = r.value();
  int fields = 0;
  auto eq = [&fields](const auto& ours, const json& theirs, const std::string& what) {
    ++fields;
    EXPECT_EQ(static_cast<double>(ours), theirs.get<double>()) << what;
  };
  eq(nd.header, peer["header"], "header");
  eq(nd.sequence, peer["sequence"], "sequence");
  eq(nd.vision_flag, peer["vision_flag"], "vision_flag");
  ASSERT_EQ(peer["state_bits"].size(), 32u);
  for (int bit = 0; bit < 32; ++bit) {
    const json& b = peer["state_bits"][std::to_string(bit)];
    eq((nd.drone_state >> bit) & 1u, b["value"], std::string("state bit ") + std::to_string(bit) + " " +
                                                    drone_state_bit_names()[bit] + " / " + b["name"].get<std::string>());
  }
  ASSERT_TRUE(nd.demo.has_value());
  const json& d = peer["demo"];
  eq(nd.demo->minor_state(), d["fly_state"], "fly_state");
  eq(static_cast<uint16_t>(nd.demo->major_state()), d["control_state"], "control_state");
  eq(nd.demo->battery_percent, d["battery_percent"], "battery_percent");
  eq(static_cast<double>(nd.demo->theta_mdeg) / 1000.0, d["theta_deg"], "theta");
  eq(static_cast<double>(nd.demo->phi_mdeg) / 1000.0, d["phi_deg"], "phi");
  eq(static_cast<double>(nd.demo->psi_mdeg) / 1000.0, d["psi_deg"], "psi");
  eq(static_cast<double>(nd.demo->altitude_mm) / 1000.0, d["altitude_m"], "altitude");
  eq(nd.demo->vx_mm_s, d["vx_mm_s"], "vx");
  eq(nd.demo->vy_mm_s, d["vy_mm_s"], "vy");
  eq(nd.demo->vz_mm_s, d["vz_mm_s"], "vz");
  eq(nd.demo->num_frames, d["frame_index"], "num_frames");
  eq(nd.demo->drone_camera_trans[2], d["drone_camera_translation_z"], "drone_camera_trans.z");
  ASSERT_TRUE(nd.time_s().has_value());
  eq(*nd.time_s() * 1000.0, peer["time_ms"], "time");
  EXPECT_EQ(nd.option_tags, peer["option_tags"].get<std::vector<uint16_t>>());
  ++fields;
  std::cout << "navdata.bin: " << bytes.size() << " bytes, " << nd.option_tags.size() << " options, " << fields
            << " fields compared\n";
}

void compare_pave(const std::string& name) {
  const fs::path file = kFixtures / name;
  const std::string text = run("node pave.cjs '" + file.string() + "' 1000");
  ASSERT_FALSE(text.empty()) << "ar-drone's PaVE parser failed on " << file;
  std::vector<json> theirs;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    json j = json::parse(line);
    if (j.contains("end")) {
      EXPECT_TRUE(j["error"].is_null()) << j.dump();
    } else {
      theirs.push_back(std::move(j));
    }
  }
  const std::vector<uint8_t> bytes = read_file(file);
  for (std::size_t chunk : {std::size_t{1}, std::size_t{1000}, bytes.size()}) {
    PaveReader reader;
    std::vector<PaveFrame> ours;
    for (std::size_t i = 0; i < bytes.size(); i += chunk)
      reader.feed(std::span(bytes).subspan(i, std::min(chunk, bytes.size() - i)), ours);
    ASSERT_EQ(ours.size(), theirs.size()) << name << " chunk " << chunk;
    EXPECT_EQ(reader.stats().bytes_skipped, 0u);
    for (std::size_t k = 0; k < ours.size(); ++k) {
      const PaveHeader& h = ours[k].header;
      const json& t = theirs[k];
      EXPECT_EQ(t["signature"], "PaVE");
      EXPECT_EQ(h.version, t["version"]);
      EXPECT_EQ(h.video_codec, t["video_codec"]);
      EXPECT_EQ(h.header_size, t["header_size"]);
      EXPECT_EQ(h.payload_size, t["payload_size"]);
      EXPECT_EQ(ours[k].payload.size(), t["payload_length"].get<std::size_t>());
      EXPECT_EQ(h.encoded_width_px, t["encoded_stream_width"]);
      EXPECT_EQ(h.encoded_height_px, t["encoded_stream_height"]);
      EXPECT_EQ(h.display_width_px, t["display_width"]);
      EXPECT_EQ(h.display_height_px, t["display_height"]);
      EXPECT_EQ(h.frame_number, t["frame_number"]) << k;
      EXPECT_EQ(h.timestamp_ms, t["timestamp"]);
      EXPECT_EQ(h.total_chunks, t["total_chunks"]);
      EXPECT_EQ(h.chunk_index, t["chunk_index"]);
      EXPECT_EQ(h.frame_type, t["frame_type"]);
      EXPECT_EQ(h.control, t["control"]);
      EXPECT_EQ(h.stream_byte_position_lw, t["stream_byte_position_lw"]);
      EXPECT_EQ(h.stream_byte_position_uw, t["stream_byte_position_uw"]);
      EXPECT_EQ(h.stream_id, t["stream_id"]);
      EXPECT_EQ(h.total_slices, t["total_slices"]);
      EXPECT_EQ(h.slice_index, t["slice_index"]);
      EXPECT_EQ(h.header1_size, t["header1_size"]);
      EXPECT_EQ(h.header2_size, t["header2_size"]);
      EXPECT_EQ(h.advertised_size, t["advertised_size"]);
    }
    if (chunk == 1000)
      std::cout << name << ": " << bytes.size() << " bytes, " << ours.size() << " frames (both), frame numbers "
                << ours.front().header.frame_number << ".." << ours.back().header.frame_number << ", "
                << reader.buffered_bytes() << " bytes left pending\n";
  }
  // Our reader also finds them all again after garbage between frames (ar-drone's stops at the first
  // bad signature: it has no resynchronisation).
  std::vector<uint8_t> noisy;
  std::size_t pos = 0;
  for (const json& t : theirs) {
    const std::size_t len = t["header_size"].get<std::size_t>() + t["payload_size"].get<std::size_t>();
    noisy.insert(noisy.end(), {'P', 'a', 'V', 0x13, 0x37});
    noisy.insert(noisy.end(), bytes.begin() + static_cast<std::ptrdiff_t>(pos), bytes.begin() + static_cast<std::ptrdiff_t>(pos + len));
    pos += len;
  }
  PaveReader reader;
  std::vector<PaveFrame> again;
  reader.feed(noisy, again);
  ASSERT_EQ(again.size(), theirs.size());
  EXPECT_EQ(reader.stats().bytes_skipped, 5 * theirs.size());
}

TEST(ArdronePeer, PaveCapturesGiveTheSameFrames) {
  SKIP_WITHOUT_PEER();
  compare_pave("pave.bin");
}

TEST(ArdronePeer, Pave68CaptureGivesTheSameFrames) {
  SKIP_WITHOUT_PEER();
  compare_pave("pave-68.bin");
}

// Our encoders against its parsers: what the emulator will send must read right to a real client.
TEST(ArdronePeer, ItsParsersReadOurEncoders) {
  SKIP_WITHOUT_PEER();
  const fs::path dir = fs::temp_directory_path() / ("skytrack_ardrone_enc_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  // Navdata: demo-mode packets with varied values, and one with every state bit set.
  int packets = 0;
  for (int k = 0; k < 6; ++k) {
    Navdata nd;
    nd.drone_state = k == 5 ? 0xFFFFFFFFu : (0x0F0F0F0Fu >> k) ^ (1u << (20 + k));
    nd.sequence = 1000u + static_cast<uint32_t>(k) * 77u;
    nd.vision_flag = static_cast<uint32_t>(k & 1);
    NavdataDemo d;
    d.ctrl_state = (static_cast<uint32_t>(k + 2) << 16) | static_cast<uint32_t>(k % 7);
    d.battery_percent = 100u - static_cast<uint32_t>(k) * 17u;
    d.theta_mdeg = -12345.5F + static_cast<float>(k) * 1000.25F;
    d.phi_mdeg = 0.125F * static_cast<float>(k);
    d.psi_mdeg = -179999.0F + static_cast<float>(k);
    d.altitude_mm = 250 * k;
    d.vx_mm_s = -1500.75F + static_cast<float>(k);
    d.vy_mm_s = 33.3F * static_cast<float>(k);
    d.vz_mm_s = -7.0F;
    d.num_frames = static_cast<uint32_t>(k) * 3u;
    d.drone_camera_trans[2] = -243.0F + static_cast<float>(k);
    nd.demo = d;
    if (k % 2 == 0) nd.time_raw = (static_cast<uint32_t>(k) << 21) | 999999u;
    const std::vector<uint8_t> bytes = encode_navdata(nd);
    const fs::path file = dir / ("navdata" + std::to_string(k) + ".bin");
    std::ofstream(file, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    const std::string text = run("node navdata.cjs '" + file.string() + "'");
    ASSERT_FALSE(text.empty()) << "ar-drone's parser rejected our packet " << k;
    const json peer = json::parse(text);
    EXPECT_EQ(peer["sequence"].get<uint32_t>(), nd.sequence);
    EXPECT_EQ(peer["vision_flag"].get<uint32_t>(), nd.vision_flag);
    for (int bit = 0; bit < 32; ++bit)
      EXPECT_EQ(peer["state_bits"][std::to_string(bit)]["value"].get<uint32_t>(), (nd.drone_state >> bit) & 1u) << k << " bit " << bit;
    const json& pd = peer["demo"];
    EXPECT_EQ(pd["fly_state"].get<uint32_t>(), d.ctrl_state & 0xFFFFu);
    EXPECT_EQ(pd["control_state"].get<uint32_t>(), d.ctrl_state >> 16);
    EXPECT_EQ(pd["battery_percent"].get<uint32_t>(), d.battery_percent);
    EXPECT_EQ(pd["theta_deg"].get<double>(), static_cast<double>(d.theta_mdeg) / 1000.0);
    EXPECT_EQ(pd["phi_deg"].get<double>(), static_cast<double>(d.phi_mdeg) / 1000.0);
    EXPECT_EQ(pd["psi_deg"].get<double>(), static_cast<double>(d.psi_mdeg) / 1000.0);
    EXPECT_EQ(pd["altitude_m"].get<double>(), d.altitude_mm / 1000.0);
    EXPECT_EQ(pd["vx_mm_s"].get<double>(), static_cast<double>(d.vx_mm_s));
    EXPECT_EQ(pd["vy_mm_s"].get<double>(), static_cast<double>(d.vy_mm_s));
    EXPECT_EQ(pd["vz_mm_s"].get<double>(), static_cast<double>(d.vz_mm_s));
    EXPECT_EQ(pd["frame_index"].get<uint32_t>(), d.num_frames);
    EXPECT_EQ(pd["drone_camera_translation_z"].get<double>(), static_cast<double>(d.drone_camera_trans[2]));
    EXPECT_EQ(peer.contains("time_ms"), nd.time_raw.has_value());
    ++packets;
  }
  // PaVE: a stream of our headers (64 and 68 bytes) with dummy payloads.
  std::vector<uint8_t> stream;
  std::vector<PaveHeader> headers;
  for (uint32_t f = 0; f < 12; ++f) {
    PaveHeader h;
    h.header_size = f % 3 == 0 ? 68 : 64;
    h.payload_size = 500 + f * 321;
    h.encoded_width_px = 640;
    h.encoded_height_px = 368;
    h.display_width_px = 640;
    h.display_height_px = 360;
    h.frame_number = 7000 + f;
    h.timestamp_ms = 123456 + 33 * f;
    h.frame_type = static_cast<uint8_t>(f % 4 == 0 ? PaveFrameType::kIdr : PaveFrameType::kP);
    h.stream_byte_position_lw = f * 4000;
    h.stream_id = 5;
    h.advertised_size = h.payload_size;
    headers.push_back(h);
    const std::vector<uint8_t> hb = encode_pave_header(h).value();
    stream.insert(stream.end(), hb.begin(), hb.end());
    stream.insert(stream.end(), h.payload_size, static_cast<uint8_t>(f));
  }
  const fs::path pave = dir / "pave.bin";
  std::ofstream(pave, std::ios::binary).write(reinterpret_cast<const char*>(stream.data()), static_cast<std::streamsize>(stream.size()));
  const std::string text = run("node pave.cjs '" + pave.string() + "' 777");
  fs::remove_all(dir);
  ASSERT_FALSE(text.empty());
  std::istringstream lines(text);
  std::size_t k = 0;
  for (std::string line; std::getline(lines, line);) {
    const json t = json::parse(line);
    if (t.contains("end")) continue;
    ASSERT_LT(k, headers.size());
    EXPECT_EQ(t["frame_number"].get<uint32_t>(), headers[k].frame_number);
    EXPECT_EQ(t["header_size"].get<uint32_t>(), headers[k].header_size);
    EXPECT_EQ(t["payload_length"].get<uint32_t>(), headers[k].payload_size);
    EXPECT_EQ(t["timestamp"].get<uint32_t>(), headers[k].timestamp_ms);
    EXPECT_EQ(t["frame_type"].get<uint32_t>(), headers[k].frame_type);
    EXPECT_EQ(t["stream_id"].get<uint32_t>(), headers[k].stream_id);
    EXPECT_EQ(t["encoded_stream_height"].get<uint32_t>(), headers[k].encoded_height_px);
    ++k;
  }
  EXPECT_EQ(k, headers.size());
  std::cout << packets << " of our navdata packets and " << k << " of our PaVE frames read by ar-drone\n";
}

// ar-drone's pcmd() takes {left, right, front, back, up, down, clockwise, counterClockwise}; ours takes
// the signed fractions. The same command both ways.
Pcmd pcmd_from(const json& options) {
  Pcmd p;
  for (const auto& [key, value] : options.items()) {
    const float v = static_cast<float>(value.get<double>());
    p.flags |= kPcmdProgressive;
    if (key == "right") p.roll_fraction = v;
    if (key == "left") p.roll_fraction = -v;
    if (key == "back") p.pitch_fraction = v;
    if (key == "front") p.pitch_fraction = -v;
    if (key == "up") p.vertical_speed_fraction = v;
    if (key == "down") p.vertical_speed_fraction = -v;
    if (key == "clockwise") p.yaw_rate_fraction = v;
    if (key == "counterClockwise") p.yaw_rate_fraction = -v;
  }
  return p;
}

TEST(ArdronePeer, AtCommandsAreByteIdentical) {
  SKIP_WITHOUT_PEER();
  // ar-drone sends AT*REF without the SDK's always-set bits (0x11540000): 512 for take-off, 0 for land.
  // Ours reproduces it with ref_base_bits = 0 (the default keeps the Developer Guide's bits).
  AtParams params;
  params.ref_base_bits = 0;
  json cases = json::array();
  std::vector<AtCommand> ours;
  uint32_t seq = 0;
  auto add = [&](const std::string& method, json args, AtCommand command) {
    cases.push_back({{"seq", seq++}, {"method", method}, {"args", std::move(args)}});
    ours.push_back(std::move(command));
  };
  add("ref", json::array({json::object()}), Ref{});
  add("ref", json::array({{{"fly", true}}}), Ref{.takeoff = true});
  add("ref", json::array({{{"emergency", true}}}), Ref{.emergency = true});
  add("ref", json::array({{{"fly", true}, {"emergency", true}}}), Ref{true, true});
  const std::vector<json> pcmds = {
      json::object(),
      {{"front", 0.5}},
      {{"back", 0.25}, {"left", 0.1}},
      {{"right", 1.0}, {"up", 0.3333}, {"clockwise", 0.75}},
      {{"down", 0.8}, {"counterClockwise", 1e-7}},
      {{"left", 0.0}},                       // -0.0: the int32 -2147483648
      {{"front", -0.2}, {"up", -1.0}},       // negative arguments invert twice
      {{"right", 0.123456789}, {"back", 0.987654321}, {"up", 0.000001}, {"clockwise", -0.5}},
  };
  for (const json& o : pcmds) add("pcmd", json::array({o}), pcmd_from(o));
  add("ftrim", json::array(), Ftrim{});
  add("config", json::array({"general:navdata_demo", "TRUE"}), Config{"general:navdata_demo", "TRUE"});
  add("config", json::array({"control:altitude_max", "3000"}), Config{"control:altitude_max", "3000"});
  add("config", json::array({"video:video_channel", "3"}), Config{"video:video_channel", "3"});
  add("config", json::array({"leds:leds_anim", "9,1073741824,3"}), Config{"leds:leds_anim", "9,1073741824,3"});
  add("ctrl", json::array({5, 0}), Ctrl{5, 0});
  add("ctrl", json::array({4, 0}), Ctrl{4, 0});
  add("ctrl", json::array({-3, 2147483647}), Ctrl{-3, 2147483647});
  // One datagram of its UdpControl (sequence numbers from 0) against our encoder's batch.
  const json batch = json::array({{{"method", "ref"}, {"args", json::array({{{"fly", true}}})}},
                                  {{"method", "pcmd"}, {"args", json::array({{{"front", 0.1}, {"clockwise", -0.3}}})}},
                                  {{"method", "ftrim"}},
                                  {{"method", "ctrl"}, {"args", json::array({5, 0})}}});
  cases.push_back({{"batch", batch}});

  const fs::path in = fs::temp_directory_path() / ("skytrack_ardrone_at_" + std::to_string(::getpid()) + ".json");
  std::ofstream(in) << cases.dump();
  const std::string text = run("node at.cjs < '" + in.string() + "'");
  fs::remove(in);
  ASSERT_FALSE(text.empty()) << "ar-drone's AT builder failed";
  const json theirs = json::parse(text);
  ASSERT_EQ(theirs.size(), ours.size() + 1);
  for (std::size_t i = 0; i < ours.size(); ++i) {
    Result<std::string> mine = encode_at(ours[i], cases[i]["seq"].get<uint32_t>(), params);
    ASSERT_TRUE(mine.ok());
    EXPECT_EQ(mine.value(), theirs[i].get<std::string>()) << cases[i].dump();
    // And our parser reads their text back to the same command.
    AtDatagram d = parse_at_datagram(theirs[i].get<std::string>(), params);
    ASSERT_EQ(d.commands.size(), 1u) << theirs[i];
    EXPECT_EQ(encode_at(d.commands[0].command, d.commands[0].sequence, params).value(), theirs[i].get<std::string>());
  }
  AtEncoder encoder(params, 0);
  const std::vector<AtCommand> batch_ours = {Ref{.takeoff = true}, pcmd_from({{"front", 0.1}, {"clockwise", -0.3}}), Ftrim{}, Ctrl{5, 0}};
  Result<std::vector<std::string>> packets = encoder.encode(batch_ours);
  ASSERT_TRUE(packets.ok());
  ASSERT_EQ(packets->size(), 1u);
  EXPECT_EQ(packets->front(), theirs.back().get<std::string>());
  std::cout << ours.size() << " commands and 1 four-command datagram compared\n";
}

}  // namespace
}  // namespace skytrack::ardrone
