#include "skytrack/mavlink/tlog.hpp"

#include <chrono>
#include <iterator>

namespace skytrack::mavlink {

uint64_t unix_time_us() {
  return static_cast<uint64_t>(
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch()).count());
}

Result<TlogWriter> TlogWriter::open(const std::string& path) {
  TlogWriter w;
  w.path_ = path;
  w.out_.open(path, std::ios::binary | std::ios::trunc);
  if (!w.out_) return make_error(ErrorCode::kIoError, "cannot write the flight log " + path);
  return w;
}

Status TlogWriter::write(uint64_t unix_us, std::span<const uint8_t> frame) {
  if (failed_) return make_error(ErrorCode::kIoError, "the flight log " + path_ + " failed earlier");
  uint8_t t[8];
  for (int k = 0; k < 8; ++k) t[k] = static_cast<uint8_t>(unix_us >> (56 - 8 * k));
  out_.write(reinterpret_cast<const char*>(t), 8);
  out_.write(reinterpret_cast<const char*>(frame.data()), static_cast<std::streamsize>(frame.size()));
  out_.flush();
  if (!out_) {
    failed_ = true;
    return make_error(ErrorCode::kIoError, "cannot write the flight log " + path_ + " (disk full?)");
  }
  ++records_;
  return ok_status();
}

Result<TlogContents> read_tlog(const std::string& path, const Dialect& dialect) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error(ErrorCode::kNotFound, "cannot read the flight log " + path);
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  TlogContents c;
  // Each record: 8 time bytes, then a frame whose length its header gives. A parser per record keeps a
  // bad record from swallowing the next one.
  ParserOptions options;
  options.accept_unsigned = true;
  std::size_t pos = 0;
  while (pos + 8 < bytes.size()) {
    uint64_t t = 0;
    for (int k = 0; k < 8; ++k) t = (t << 8) | bytes[pos + static_cast<std::size_t>(k)];
    const std::size_t start = pos + 8;
    const uint8_t stx = bytes[start];
    std::size_t total = 0;
    if (stx == 0xFD && start + 10 <= bytes.size()) {
      total = 12 + bytes[start + 1] + ((bytes[start + 2] & 0x01) != 0 ? 13 : 0);
    } else if (stx == 0xFE && start + 6 <= bytes.size()) {
      total = 8 + bytes[start + 1];
    }
    if (total == 0 || start + total > bytes.size()) {
      ++c.bad_records;
      // Resynchronise: the next position whose byte after 8 time bytes is a start marker.
      ++pos;
      while (pos + 8 < bytes.size() && bytes[pos + 8] != 0xFD && bytes[pos + 8] != 0xFE) ++pos;
      continue;
    }
    Parser parser(dialect, options);
    std::vector<Frame> frames;
    parser.feed(std::span<const uint8_t>(bytes).subspan(start, total), frames);
    parser.flush(frames);
    if (frames.size() != 1) {
      ++c.bad_records;
      ++pos;
      while (pos + 8 < bytes.size() && bytes[pos + 8] != 0xFD && bytes[pos + 8] != 0xFE) ++pos;
      continue;
    }
    c.records.push_back({t, std::move(frames.front())});
    pos = start + total;
  }
  return c;
}

}  // namespace skytrack::mavlink
