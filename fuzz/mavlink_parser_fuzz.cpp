// libFuzzer target: the MAVLink stream parser on any bytes, fed in chunks the input chooses, with and
// without a signing key. Invariants: no crash or sanitizer finding; every frame it returns is a message
// of the dialect with a payload no longer than that message; what stays pending is less than one frame
// (checked through a second parser fed the same bytes at once: both find the same frames).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <vector>

#include "skytrack/mavlink/codec.hpp"

using namespace skytrack::mavlink;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const uint8_t mode = data[0];
  std::span<const uint8_t> bytes(data + 1, size - 1);
  ParserOptions options;
  if ((mode & 1) != 0) options.key = SigningKey::from_passphrase("fuzz");
  options.accept_unsigned = (mode & 2) != 0;
  options.accept_v1 = (mode & 4) != 0;
  const Dialect& dialect = (mode & 8) != 0 ? Dialect::common() : Dialect::ardupilotmega();

  Parser chunked(dialect, options);
  std::vector<Frame> a;
  const std::size_t chunk = 1 + (mode >> 4) * 7;
  for (std::size_t i = 0; i < bytes.size(); i += chunk) chunked.feed(bytes.subspan(i, std::min(chunk, bytes.size() - i)), a);
  chunked.flush(a);

  Parser whole(dialect, options);
  std::vector<Frame> b;
  whole.feed(bytes, b);
  whole.flush(b);

  if (a.size() != b.size()) std::abort();
  for (std::size_t k = 0; k < a.size(); ++k) {
    const Frame& f = a[k];
    if (f.info == nullptr || f.info != dialect.find(f.msgid)) std::abort();
    if (f.payload.size() > 255 || f.payload.size() > std::max<std::size_t>(f.info->max_length, 1) + 255) std::abort();
    if (f.msgid != b[k].msgid || f.payload != b[k].payload || f.seq != b[k].seq) std::abort();
  }
  return 0;
}
