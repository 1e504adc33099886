#pragma once
// Flight logs in the telemetry-log format that QGroundControl writes and MAVProxy, pymavlink and
// MAVExplorer read (".tlog"): each record is the time it was logged, as 8 bytes of big-endian
// microseconds since the Unix epoch, followed by one MAVLink frame exactly as on the wire. A log holds
// both directions, interleaved in time order; whether a frame was sent or received is told by its system
// and component ids, as in QGroundControl's logs. Each record is flushed as it is written, so a process
// that is killed keeps every frame up to its end.

#include <cstdint>
#include <fstream>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "skytrack/core/result.hpp"
#include "skytrack/mavlink/codec.hpp"

namespace skytrack::mavlink {

class TlogWriter {
 public:
  // Creates (truncates) the file. Errors: it cannot be written.
  static Result<TlogWriter> open(const std::string& path);
  // Appends one record. Errors: the write failed (the disk is full, ...); later writes are not attempted.
  Status write(uint64_t unix_us, std::span<const uint8_t> frame);
  [[nodiscard]] uint64_t records() const { return records_; }
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::ofstream out_;
  uint64_t records_ = 0;
  bool failed_ = false;
};

struct TlogRecord {
  uint64_t unix_us = 0;
  Frame frame;
};

// Reads a whole log: every record's time and frame. A record whose frame does not parse (bad CRC, a cut
// end) is counted in `bad_records` and skipped by resynchronising on the next start marker.
struct TlogContents {
  std::vector<TlogRecord> records;
  uint64_t bad_records = 0;
};
Result<TlogContents> read_tlog(const std::string& path, const Dialect& dialect = Dialect::ardupilotmega());

// The current Unix time in microseconds (the tlog clock).
uint64_t unix_time_us();

}  // namespace skytrack::mavlink
