// Decode and encode rates on node-mavlink's 3412-packet capture (the same packets bench.cjs gives
// node-mavlink). scripts/bench_mavlink.sh runs both on one core and prints the ratios.
//   decode: frames found, CRC checked, and every field decoded by name (fields_json, what a flight log
//           or a generic consumer does; node-mavlink's protocol.data() builds the same object)
//   encode: every decoded frame framed again from its payload (truncation, CRC)
#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "skytrack/mavlink/codec.hpp"
#include "skytrack/mavlink/fields_json.hpp"

namespace {

using namespace skytrack::mavlink;

const std::vector<uint8_t>& capture() {
  static const std::vector<uint8_t> bytes = [] {
    const auto path = std::filesystem::path(SKYTRACK_SOURCE_DIR) /
                      "modules/mavlink/test/peer/node_modules/node-mavlink/examples/mavlink-v2-3412-packets.bin";
    std::ifstream in(path, std::ios::binary);
    return std::vector<uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }();
  return bytes;
}

// The capture, or null with the benchmark skipped when the peers are not installed.
const std::vector<uint8_t>* capture_or_skip(benchmark::State& state) {
  if (capture().empty()) {
    state.SkipWithError("capture missing: run scripts/install-peers.sh");
    return nullptr;
  }
  return &capture();
}

void BM_DecodeFrames(benchmark::State& state) {
  const auto* capture_bytes = capture_or_skip(state);
  if (capture_bytes == nullptr) return;
  const auto& bytes = *capture_bytes;
  std::vector<Frame> frames;
  std::size_t n = 0;
  for (auto _ : state) {
    Parser parser(Dialect::ardupilotmega());
    frames.clear();
    parser.feed(bytes, frames);
    n += frames.size();
    benchmark::DoNotOptimize(frames.data());
  }
  state.counters["msgs_per_s"] = benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_DecodeFrames)->Unit(benchmark::kMillisecond);

void BM_DecodeFramesAndFields(benchmark::State& state) {
  const auto* capture_bytes = capture_or_skip(state);
  if (capture_bytes == nullptr) return;
  const auto& bytes = *capture_bytes;
  std::vector<Frame> frames;
  std::size_t n = 0;
  for (auto _ : state) {
    Parser parser(Dialect::ardupilotmega());
    frames.clear();
    parser.feed(bytes, frames);
    for (const Frame& f : frames) {
      auto j = fields_json(*f.info, f.payload);
      benchmark::DoNotOptimize(j);
    }
    n += frames.size();
  }
  state.counters["msgs_per_s"] = benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_DecodeFramesAndFields)->Unit(benchmark::kMillisecond);

void BM_Encode(benchmark::State& state) {
  const auto* capture_bytes = capture_or_skip(state);
  if (capture_bytes == nullptr) return;
  const auto& bytes = *capture_bytes;
  Parser parser(Dialect::ardupilotmega());
  std::vector<Frame> frames;
  parser.feed(bytes, frames);
  std::vector<std::vector<uint8_t>> payloads;
  for (const Frame& f : frames) {
    std::vector<uint8_t> p(f.info->max_length, 0);
    std::copy(f.payload.begin(), f.payload.end(), p.begin());
    payloads.push_back(std::move(p));
  }
  Encoder enc(1, 1);
  std::size_t n = 0;
  for (auto _ : state) {
    for (std::size_t k = 0; k < frames.size(); ++k) {
      auto out = enc.encode_payload(frames[k].msgid, frames[k].info->crc_extra, payloads[k]);
      benchmark::DoNotOptimize(out.data());
    }
    n += frames.size();
  }
  state.counters["msgs_per_s"] = benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Encode)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
