// libFuzzer target: the PaVE stream reader on any bytes, fed in chunks the first byte chooses, against
// the same reader fed everything at once. Invariants: no crash or sanitizer finding; both find the same
// frames; every frame's payload is its header's payload_size, within the limit; every byte is either in
// a frame, counted as skipped, or still buffered, and what is buffered stays under one frame.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <vector>

#include "skytrack/ardrone/pave.hpp"

using namespace skytrack::ardrone;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const std::size_t chunk = 1 + data[0];
  const std::span<const uint8_t> bytes(data + 1, size - 1);
  PaveParams params;
  params.max_payload_bytes = 1 << 16;
  params.max_header_bytes = 256;

  PaveReader chunked(params);
  std::vector<PaveFrame> a;
  for (std::size_t i = 0; i < bytes.size(); i += chunk) chunked.feed(bytes.subspan(i, std::min(chunk, bytes.size() - i)), a);
  PaveReader whole(params);
  std::vector<PaveFrame> b;
  whole.feed(bytes, b);

  if (a.size() != b.size()) std::abort();
  std::size_t in_frames = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (a[k].header != b[k].header || a[k].payload != b[k].payload) std::abort();
    if (a[k].payload.size() != a[k].header.payload_size || a[k].payload.size() > static_cast<std::size_t>(params.max_payload_bytes)) std::abort();
    if (a[k].header.header_size < kPaveMinHeaderBytes || a[k].header.header_size > params.max_header_bytes) std::abort();
    in_frames += a[k].header.header_size + a[k].payload.size();
  }
  for (const PaveReader* r : {&chunked, &whole}) {
    if (r->stats().bytes_in != bytes.size()) std::abort();
    if (in_frames + r->stats().bytes_skipped + r->buffered_bytes() != bytes.size()) std::abort();
    if (r->buffered_bytes() >= static_cast<std::size_t>(params.max_header_bytes + params.max_payload_bytes)) std::abort();
  }
  return 0;
}
