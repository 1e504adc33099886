#include "skytrack/mavlink/codec.hpp"

#include <sodium.h>

#include <algorithm>
#include <cstring>
#include <set>

namespace skytrack::mavlink {

uint16_t crc_x25(std::span<const uint8_t> data, uint16_t crc) {
  for (const uint8_t b : data) {
    uint8_t tmp = b ^ static_cast<uint8_t>(crc & 0xFF);
    tmp ^= static_cast<uint8_t>(tmp << 4);
    crc = static_cast<uint16_t>((crc >> 8) ^ (tmp << 8) ^ (tmp << 3) ^ (tmp >> 4));
  }
  return crc;
}

namespace {

const DefinitionFile* find_file(std::string_view name) {
  for (const DefinitionFile& f : definition_files())
    if (name == f.name) return &f;
  return nullptr;
}

void collect(const DefinitionFile& file, std::set<std::string>& seen, std::vector<const MessageInfo*>& out) {
  if (!seen.insert(file.name).second) return;
  for (const char* const* inc = file.includes; *inc != nullptr; ++inc)
    if (const DefinitionFile* f = find_file(*inc)) collect(*f, seen, out);
  for (const MessageInfo& m : file.messages()) out.push_back(&m);
}

void put_u16(std::vector<uint8_t>& out, uint16_t v) {
  out.push_back(static_cast<uint8_t>(v & 0xFF));
  out.push_back(static_cast<uint8_t>(v >> 8));
}

// First 6 bytes of SHA-256(key + signed bytes + link id + timestamp).
std::array<uint8_t, 6> signature_of(const SigningKey& key, const uint8_t* bytes, std::size_t length, uint8_t link_id,
                                    uint64_t timestamp_10us) {
  static const int sodium_ready = sodium_init();  // >= 0: ready (1: already initialised)
  (void)sodium_ready;
  crypto_hash_sha256_state state;
  crypto_hash_sha256_init(&state);
  crypto_hash_sha256_update(&state, key.secret.data(), key.secret.size());
  crypto_hash_sha256_update(&state, bytes, length);
  uint8_t tail[7];
  tail[0] = link_id;
  for (int i = 0; i < 6; ++i) tail[1 + i] = static_cast<uint8_t>(timestamp_10us >> (8 * i));
  crypto_hash_sha256_update(&state, tail, sizeof tail);
  uint8_t digest[crypto_hash_sha256_BYTES];
  crypto_hash_sha256_final(&state, digest);
  std::array<uint8_t, 6> out{};
  std::memcpy(out.data(), digest, out.size());
  return out;
}

}  // namespace

Result<Dialect> Dialect::of(std::string_view file) {
  const DefinitionFile* f = find_file(file);
  if (f == nullptr) {
    std::string known;
    for (const DefinitionFile& d : definition_files()) known += std::string(known.empty() ? "" : ", ") + d.name;
    return make_error(ErrorCode::kNotFound, "MAVLink dialect '" + std::string(file) + "' is not built in (known: " + known + ")");
  }
  Dialect d;
  d.name_ = f->name;
  std::set<std::string> seen;
  collect(*f, seen, d.by_id_);
  std::sort(d.by_id_.begin(), d.by_id_.end(), [](const MessageInfo* a, const MessageInfo* b) { return a->id < b->id; });
  return d;
}

const Dialect& Dialect::common() {
  static const Dialect d = Dialect::of("common").value();
  return d;
}

const Dialect& Dialect::ardupilotmega() {
  static const Dialect d = Dialect::of("ardupilotmega").value();
  return d;
}

const MessageInfo* Dialect::find(uint32_t id) const {
  auto it = std::lower_bound(by_id_.begin(), by_id_.end(), id, [](const MessageInfo* m, uint32_t v) { return m->id < v; });
  return it != by_id_.end() && (*it)->id == id ? *it : nullptr;
}

const MessageInfo* Dialect::find(std::string_view name) const {
  for (const MessageInfo* m : by_id_)
    if (name == m->name) return m;
  return nullptr;
}

SigningKey SigningKey::from_passphrase(std::string_view passphrase) {
  SigningKey key;
  crypto_hash_sha256(key.secret.data(), reinterpret_cast<const unsigned char*>(passphrase.data()), passphrase.size());
  return key;
}

uint64_t signing_timestamp_from_unix_us(uint64_t unix_us) {
  constexpr uint64_t kEpoch2015Us = 1420070400ULL * 1000000ULL;
  return unix_us > kEpoch2015Us ? (unix_us - kEpoch2015Us) / 10 : 0;
}

void Encoder::enable_signing(const SigningKey& key, uint8_t link_id) {
  key_ = key;
  link_id_ = link_id;
}

std::vector<uint8_t> Encoder::encode_payload(uint32_t msgid, uint8_t crc_extra, std::span<const uint8_t> payload) {
  std::size_t len = std::min<std::size_t>(payload.size(), 255);
  while (len > 1 && payload[len - 1] == 0) --len;  // MAVLink 2 truncation; an empty payload stays one byte
  std::vector<uint8_t> out;
  out.reserve(kHeaderV2 + len + 2 + kSignatureLength);
  out.push_back(kStxV2);
  out.push_back(static_cast<uint8_t>(len));
  out.push_back(key_ ? kIncompatSigned : 0);
  out.push_back(0);
  out.push_back(seq_++);
  out.push_back(sysid_);
  out.push_back(compid_);
  out.push_back(static_cast<uint8_t>(msgid & 0xFF));
  out.push_back(static_cast<uint8_t>((msgid >> 8) & 0xFF));
  out.push_back(static_cast<uint8_t>((msgid >> 16) & 0xFF));
  if (len > 0 && !payload.empty()) out.insert(out.end(), payload.begin(), payload.begin() + static_cast<std::ptrdiff_t>(std::min(len, payload.size())));
  while (out.size() < kHeaderV2 + len) out.push_back(0);  // an empty message still sends one zero byte
  uint16_t crc = crc_x25(std::span<const uint8_t>(out.data() + 1, out.size() - 1));
  crc = crc_x25(std::span<const uint8_t>(&crc_extra, 1), crc);
  put_u16(out, crc);
  if (key_) {
    const uint64_t ts = std::max(clock_10us_, last_timestamp_ + 1) & 0xFFFFFFFFFFFFULL;
    last_timestamp_ = ts;
    const auto sig = signature_of(*key_, out.data(), out.size(), link_id_, ts);
    out.push_back(link_id_);
    for (int i = 0; i < 6; ++i) out.push_back(static_cast<uint8_t>(ts >> (8 * i)));
    out.insert(out.end(), sig.begin(), sig.end());
  }
  return out;
}

std::vector<uint8_t> Encoder::encode_payload_v1(uint32_t msgid, uint8_t crc_extra, std::span<const uint8_t> payload) {
  const std::size_t len = std::min<std::size_t>(payload.size(), 255);
  std::vector<uint8_t> out;
  out.reserve(kHeaderV1 + len + 2);
  out.push_back(kStxV1);
  out.push_back(static_cast<uint8_t>(len));
  out.push_back(seq_++);
  out.push_back(sysid_);
  out.push_back(compid_);
  out.push_back(static_cast<uint8_t>(msgid & 0xFF));
  out.insert(out.end(), payload.begin(), payload.begin() + static_cast<std::ptrdiff_t>(len));
  uint16_t crc = crc_x25(std::span<const uint8_t>(out.data() + 1, out.size() - 1));
  crc = crc_x25(std::span<const uint8_t>(&crc_extra, 1), crc);
  put_u16(out, crc);
  return out;
}

Parser::Parser(const Dialect& dialect, ParserOptions options) : dialect_(&dialect), options_(std::move(options)) {
  pending_.reserve(kMaxFrame);
}

const SenderStats* Parser::sender(uint8_t sysid, uint8_t compid) const {
  auto it = senders_.find({sysid, compid});
  return it == senders_.end() ? nullptr : &it->second;
}

bool Parser::check_signature(const uint8_t* bytes, std::size_t signed_length, Frame& frame) {
  const uint8_t* s = bytes + signed_length;
  Signature sig;
  sig.link_id = s[0];
  for (int i = 0; i < 6; ++i) sig.timestamp_10us |= static_cast<uint64_t>(s[1 + i]) << (8 * i);
  std::memcpy(sig.value.data(), s + 7, 6);
  frame.signature = sig;
  if (!options_.key) return true;  // no key: signed frames pass unverified, as on an unsigned link
  const auto expected = signature_of(*options_.key, bytes, signed_length, sig.link_id, sig.timestamp_10us);
  if (expected != sig.value) {
    ++stats_.bad_signature;
    return false;
  }
  // Older than the stream's last accepted timestamp: a replay (the rule of the C library's
  // mavlink_signature_check; an equal one passes, as senders like node-mavlink 2.3.0 stamp frames of
  // the same millisecond alike).
  auto [it, first] = last_timestamp_.try_emplace({sig.link_id, frame.sysid, frame.compid}, sig.timestamp_10us);
  uint64_t& last = it->second;
  if (!first && sig.timestamp_10us < last) {
    ++stats_.replayed;
    return false;
  }
  last = sig.timestamp_10us;
  return true;
}

Parser::Attempt Parser::try_frame(const uint8_t* p, std::size_t n, Frame& frame, std::size_t& consumed) {
  const bool v2 = p[0] == kStxV2;
  const std::size_t header = v2 ? kHeaderV2 : kHeaderV1;
  if (n < header) return Attempt::kNeedMore;
  const std::size_t len = p[1];
  const bool is_signed = v2 && (p[2] & kIncompatSigned) != 0;
  if (v2 && (p[2] & ~kIncompatSigned) != 0) {
    ++stats_.bad_flags;
    return Attempt::kReject;
  }
  const std::size_t total = header + len + 2 + (is_signed ? kSignatureLength : 0);
  const uint32_t msgid = v2 ? static_cast<uint32_t>(p[7]) | (static_cast<uint32_t>(p[8]) << 8) | (static_cast<uint32_t>(p[9]) << 16)
                            : p[5];
  const MessageInfo* info = dialect_->find(msgid);
  if (n < total) {
    // Reject early what cannot become a frame, so garbage does not stall the stream by up to 280 bytes.
    if (info == nullptr) {
      ++stats_.unknown_id;
      return Attempt::kReject;
    }
    return Attempt::kNeedMore;
  }
  if (info == nullptr) {
    ++stats_.unknown_id;
    return Attempt::kReject;
  }
  uint16_t crc = crc_x25(std::span<const uint8_t>(p + 1, header - 1 + len));
  crc = crc_x25(std::span<const uint8_t>(&info->crc_extra, 1), crc);
  const uint16_t wire_crc = static_cast<uint16_t>(p[header + len] | (p[header + len + 1] << 8));
  if (crc != wire_crc) {
    ++stats_.bad_crc;
    return Attempt::kReject;
  }
  if (!v2 && len < info->min_length) {
    ++stats_.bad_length;
    return Attempt::kReject;
  }
  frame = Frame{};
  frame.version = v2 ? 2 : 1;
  frame.incompat_flags = v2 ? p[2] : 0;
  frame.compat_flags = v2 ? p[3] : 0;
  frame.seq = v2 ? p[4] : p[2];
  frame.sysid = v2 ? p[5] : p[3];
  frame.compid = v2 ? p[6] : p[4];
  frame.msgid = msgid;
  frame.info = info;
  if (!v2 && !options_.accept_v1) {
    ++stats_.v1_rejected;
    return Attempt::kReject;
  }
  if (is_signed) {
    if (!check_signature(p, header + len + 2, frame)) return Attempt::kReject;
  } else if (options_.key && !options_.accept_unsigned) {
    ++stats_.unsigned_rejected;
    consumed = total;  // a whole, valid frame: skip it, its bytes are no start of another
    return Attempt::kReject;
  }
  frame.payload.assign(p + header, p + header + len);
  frame.raw.assign(p, p + total);
  consumed = total;
  return Attempt::kFrame;
}

void Parser::flush(std::vector<Frame>& out) { scan({}, out, true); }

void Parser::feed(std::span<const uint8_t> bytes, std::vector<Frame>& out) { scan(bytes, out, false); }

void Parser::scan(std::span<const uint8_t> bytes, std::vector<Frame>& out, bool final) {
  stats_.bytes += bytes.size();
  // The unfinished frame of the last call, then the new bytes. work_ is reused: it grows to the largest
  // chunk fed, and what stays pending between calls is less than one frame.
  work_.assign(pending_.begin(), pending_.end());
  work_.insert(work_.end(), bytes.begin(), bytes.end());
  std::size_t pos = 0;
  while (pos < work_.size()) {
    const uint8_t b = work_[pos];
    if (b != kStxV2 && b != kStxV1) {
      ++stats_.garbage_bytes;
      ++pos;
      continue;
    }
    Frame frame;
    std::size_t consumed = 0;
    const Attempt a = try_frame(work_.data() + pos, work_.size() - pos, frame, consumed);
    if (a == Attempt::kNeedMore) {
      if (!final) break;
      ++stats_.garbage_bytes;  // the input ended inside this frame: it was no frame
      ++pos;
      continue;
    }
    if (a == Attempt::kFrame) {
      ++stats_.frames;
      auto& s = senders_[{frame.sysid, frame.compid}];
      if (s.frames > 0) s.lost += static_cast<uint8_t>(frame.seq - static_cast<uint8_t>(s.last_seq + 1));
      s.last_seq = frame.seq;
      ++s.frames;
      out.push_back(std::move(frame));
      pos += consumed;
    } else if (consumed > 0) {
      pos += consumed;  // a whole, valid frame that we refuse (unsigned on a signed link, ...)
    } else {
      // A start marker that begins no frame: drop it alone and look again from the next byte, which
      // may begin a real frame.
      ++stats_.garbage_bytes;
      ++pos;
    }
  }
  pending_.assign(work_.begin() + static_cast<std::ptrdiff_t>(pos), work_.end());
}

}  // namespace skytrack::mavlink
