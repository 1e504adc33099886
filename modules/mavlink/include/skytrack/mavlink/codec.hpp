#pragma once
// MAVLink 2 framing (and MAVLink 1 on receive), message signing, and a streaming parser.
//
// Frame layouts (mavlink.io/en/guide/serialization.html):
//   v2: 0xFD len incompat compat seq sysid compid msgid[3] payload[len] crc[2] (signature[13])
//   v1: 0xFE len seq sysid compid msgid payload[len] crc[2]
// The CRC is X.25 (CRC-16/MCRF4XX) over every byte after the start marker up to the payload's end, then
// the message's CRC_EXTRA. A MAVLink 2 sender cuts the payload's trailing zero bytes (keeping at least
// one); a receiver reads missing bytes as zero.
// Signing (mavlink.io/en/guide/message_signing.html): incompat flag 0x01 adds link id (1 byte), a 48-bit
// timestamp in units of 10 us since 2015-01-01 UTC, and the first 6 bytes of
// SHA-256(secret key[32] + header[10] + payload + crc[2] + link id + timestamp[6]) (libsodium's SHA-256).
//
// The parser never allocates more than one frame's bytes beyond what it was fed: it keeps at most one
// frame's worth (280 bytes) of pending input, resynchronises one byte past any start marker whose frame
// fails (bad CRC, unknown id, unknown incompat flags, bad signature), so a valid frame after garbage is
// always found.

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

#include "skytrack/core/result.hpp"
#include "skytrack/mavlink/message_info.hpp"

namespace skytrack::mavlink {

inline constexpr uint8_t kStxV1 = 0xFE;
inline constexpr uint8_t kStxV2 = 0xFD;
inline constexpr uint8_t kIncompatSigned = 0x01;
inline constexpr std::size_t kHeaderV1 = 6;       // start marker included
inline constexpr std::size_t kHeaderV2 = 10;
inline constexpr std::size_t kSignatureLength = 13;
inline constexpr std::size_t kMaxFrame = kHeaderV2 + 255 + 2 + kSignatureLength;  // 280 bytes

// X.25 CRC as MAVLink accumulates it; start with 0xFFFF.
uint16_t crc_x25(std::span<const uint8_t> data, uint16_t crc = 0xFFFF);

// The messages a link understands: a definition file and every file it includes.
class Dialect {
 public:
  // "minimal", "standard", "common", "ardupilotmega", ... (errors: a file the generator was not given).
  static Result<Dialect> of(std::string_view file);
  static const Dialect& common();         // common + standard + minimal (PX4)
  static const Dialect& ardupilotmega();  // ardupilotmega and everything it includes (ArduPilot)

  [[nodiscard]] const MessageInfo* find(uint32_t id) const;
  [[nodiscard]] const MessageInfo* find(std::string_view name) const;
  [[nodiscard]] const std::vector<const MessageInfo*>& messages() const { return by_id_; }  // id order
  [[nodiscard]] const std::string& name() const { return name_; }

 private:
  std::string name_;
  std::vector<const MessageInfo*> by_id_;
};

struct SigningKey {
  std::array<uint8_t, 32> secret{};
  // SHA-256 of a passphrase, as MAVProxy and node-mavlink derive a key from one.
  static SigningKey from_passphrase(std::string_view passphrase);
};

struct Signature {
  uint8_t link_id = 0;
  uint64_t timestamp_10us = 0;  // since 2015-01-01T00:00:00Z, 48 bits
  std::array<uint8_t, 6> value{};
};

// 10 us units since 2015-01-01 UTC of a Unix time in microseconds (the signing timestamp's epoch).
uint64_t signing_timestamp_from_unix_us(uint64_t unix_us);

struct Frame {
  uint8_t version = 2;           // 1 or 2
  uint8_t incompat_flags = 0;
  uint8_t compat_flags = 0;
  uint8_t seq = 0;
  uint8_t sysid = 0;
  uint8_t compid = 0;
  uint32_t msgid = 0;
  std::vector<uint8_t> payload;  // as on the wire (MAVLink 2: possibly truncated)
  std::optional<Signature> signature;
  const MessageInfo* info = nullptr;  // the dialect's entry for msgid
  std::vector<uint8_t> raw;      // the whole frame as received (header to signature), for flight logs

  template <class M>
  [[nodiscard]] M as() const { return M::unpack(payload); }
};

// Who sends: ids, the sequence counter, and optional signing.
class Encoder {
 public:
  Encoder(uint8_t sysid, uint8_t compid) : sysid_(sysid), compid_(compid) {}
  // Sign every frame from now on with this key and link id.
  void enable_signing(const SigningKey& key, uint8_t link_id);
  void disable_signing() { key_.reset(); }
  // The signing timestamp of the next frame comes from this Unix time (us); it never goes backwards
  // and grows by at least one per signed frame, as the signing spec requires.
  void set_clock_unix_us(uint64_t unix_us) { clock_10us_ = signing_timestamp_from_unix_us(unix_us); }

  template <class M>
  std::vector<uint8_t> encode(const M& message) {
    std::array<uint8_t, M::kMaxLength == 0 ? 1 : M::kMaxLength> payload{};
    if constexpr (M::kMaxLength > 0) message.pack(std::span<uint8_t, M::kMaxLength>(payload.data(), M::kMaxLength));
    return encode_payload(M::kId, M::kCrcExtra, std::span<const uint8_t>(payload.data(), M::kMaxLength));
  }
  // A MAVLink 1 frame: base fields only (min_length bytes), id < 256, never signed.
  template <class M>
  std::vector<uint8_t> encode_v1(const M& message) {
    std::array<uint8_t, M::kMaxLength == 0 ? 1 : M::kMaxLength> payload{};
    if constexpr (M::kMaxLength > 0) message.pack(std::span<uint8_t, M::kMaxLength>(payload.data(), M::kMaxLength));
    return encode_payload_v1(M::kId, M::kCrcExtra, std::span<const uint8_t>(payload.data(), M::kMinLength));
  }
  // A full (untruncated) payload of message `msgid`: cut to its last non-zero byte, framed, signed if on.
  std::vector<uint8_t> encode_payload(uint32_t msgid, uint8_t crc_extra, std::span<const uint8_t> payload);
  std::vector<uint8_t> encode_payload_v1(uint32_t msgid, uint8_t crc_extra, std::span<const uint8_t> payload);

  [[nodiscard]] uint8_t next_sequence() const { return seq_; }
  [[nodiscard]] uint8_t sysid() const { return sysid_; }
  [[nodiscard]] uint8_t compid() const { return compid_; }

 private:
  uint8_t sysid_;
  uint8_t compid_;
  uint8_t seq_ = 0;
  std::optional<SigningKey> key_;
  uint8_t link_id_ = 0;
  uint64_t clock_10us_ = 0;
  uint64_t last_timestamp_ = 0;
};

struct ParserOptions {
  std::optional<SigningKey> key;  // verify signed frames with this key
  bool accept_unsigned = true;    // with a key: also accept frames that carry no signature
  bool accept_v1 = true;          // MAVLink 1 frames
};

struct ParserStats {
  uint64_t bytes = 0;            // fed
  uint64_t frames = 0;           // accepted
  uint64_t garbage_bytes = 0;    // skipped while looking for a start marker, or behind a failed one
  uint64_t bad_crc = 0;
  uint64_t unknown_id = 0;       // a message the dialect does not define (its CRC cannot be checked)
  uint64_t bad_length = 0;       // a v1 payload shorter than its message's base fields
  uint64_t bad_flags = 0;        // incompatibility flags we do not understand
  uint64_t bad_signature = 0;
  uint64_t replayed = 0;         // signed, with a timestamp older than the stream's (link, sysid, compid) last
  uint64_t unsigned_rejected = 0;
  uint64_t v1_rejected = 0;
};

struct SenderStats {
  uint64_t frames = 0;
  uint64_t lost = 0;   // sequence numbers skipped
  uint8_t last_seq = 0;
};

class Parser {
 public:
  explicit Parser(const Dialect& dialect, ParserOptions options = {});
  // Feeds bytes; appends each frame they complete, in order, to out.
  void feed(std::span<const uint8_t> bytes, std::vector<Frame>& out);
  // The input ended (end of a file, of a UDP datagram, which holds whole frames): an unfinished frame
  // was none, so the frames inside its bytes are looked for, and nothing stays pending.
  void flush(std::vector<Frame>& out);
  [[nodiscard]] const ParserStats& stats() const { return stats_; }
  // Per sender (sysid, compid): frames and lost packets; null for one never heard.
  [[nodiscard]] const SenderStats* sender(uint8_t sysid, uint8_t compid) const;
  [[nodiscard]] const std::map<std::pair<uint8_t, uint8_t>, SenderStats>& senders() const { return senders_; }

 private:
  enum class Attempt { kNeedMore, kFrame, kReject };
  void scan(std::span<const uint8_t> bytes, std::vector<Frame>& out, bool final);
  Attempt try_frame(const uint8_t* p, std::size_t n, Frame& frame, std::size_t& consumed);
  bool check_signature(const uint8_t* frame_bytes, std::size_t signed_length, Frame& frame);

  const Dialect* dialect_;
  ParserOptions options_;
  std::vector<uint8_t> pending_;  // an unfinished frame (less than kMaxFrame bytes) from a start marker on
  std::vector<uint8_t> work_;     // pending_ and the bytes of the current feed()
  ParserStats stats_;
  std::map<std::pair<uint8_t, uint8_t>, SenderStats> senders_;
  std::map<std::tuple<uint8_t, uint8_t, uint8_t>, uint64_t> last_timestamp_;  // (link, sysid, compid)
};

}  // namespace skytrack::mavlink
