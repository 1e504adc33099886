#include "skytrack/ardrone/at.hpp"

#include <bit>
#include <charconv>
#include <limits>
#include <optional>

namespace skytrack::ardrone {

namespace {

template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};
template <class... F>
Overloaded(F...) -> Overloaded<F...>;

void append_int(std::string& out, int64_t v) {
  out += ',';
  out += std::to_string(v);
}
void append_float(std::string& out, float v) { append_int(out, float_to_at_int(v)); }

Status append_string(std::string& out, const std::string& s, const char* what) {
  for (char c : s) {
    if (c == '"' || c == '\r' || c == '\n')
      return make_error(ErrorCode::kInvalidArgument,
                        std::string("AT command string argument '") + what + "' contains a double quote, CR or LF: '" + s + "'");
  }
  out += ",\"";
  out += s;
  out += '"';
  return ok_status();
}

}  // namespace

int32_t float_to_at_int(float value) { return std::bit_cast<int32_t>(value); }
float at_int_to_float(int32_t value) { return std::bit_cast<float>(value); }

const char* at_name(const AtCommand& command) {
  return std::visit(Overloaded{
                        [](const Ref&) { return "REF"; },
                        [](const Pcmd&) { return "PCMD"; },
                        [](const PcmdMag&) { return "PCMD_MAG"; },
                        [](const Ftrim&) { return "FTRIM"; },
                        [](const Config&) { return "CONFIG"; },
                        [](const ConfigIds&) { return "CONFIG_IDS"; },
                        [](const Comwdg&) { return "COMWDG"; },
                        [](const Ctrl&) { return "CTRL"; },
                    },
                    command);
}

Result<std::string> encode_at(const AtCommand& command, uint32_t sequence, const AtParams& params) {
  std::string out = "AT*";
  out += at_name(command);
  out += '=';
  out += std::to_string(sequence);
  Status status = ok_status();
  std::visit(Overloaded{
                 [&](const Ref& c) {
                   uint32_t v = params.ref_base_bits;
                   if (c.takeoff) v |= kRefTakeoffBit;
                   if (c.emergency) v |= kRefEmergencyBit;
                   append_int(out, static_cast<int32_t>(v));
                 },
                 [&](const Pcmd& c) {
                   append_int(out, static_cast<int32_t>(c.flags));
                   append_float(out, c.roll_fraction);
                   append_float(out, c.pitch_fraction);
                   append_float(out, c.vertical_speed_fraction);
                   append_float(out, c.yaw_rate_fraction);
                 },
                 [&](const PcmdMag& c) {
                   append_int(out, static_cast<int32_t>(c.flags));
                   append_float(out, c.roll_fraction);
                   append_float(out, c.pitch_fraction);
                   append_float(out, c.vertical_speed_fraction);
                   append_float(out, c.yaw_rate_fraction);
                   append_float(out, c.psi_fraction);
                   append_float(out, c.psi_accuracy_fraction);
                 },
                 [&](const Ftrim&) {},
                 [&](const Comwdg&) {},
                 [&](const Config& c) {
                   status = append_string(out, c.key, "key");
                   if (status.ok()) status = append_string(out, c.value, "value");
                 },
                 [&](const ConfigIds& c) {
                   status = append_string(out, c.session_id, "session_id");
                   if (status.ok()) status = append_string(out, c.user_id, "user_id");
                   if (status.ok()) status = append_string(out, c.application_id, "application_id");
                 },
                 [&](const Ctrl& c) {
                   append_int(out, c.mode);
                   append_int(out, c.argument);
                 },
             },
             command);
  if (!status.ok()) return status.error();
  out += '\r';
  if (static_cast<int64_t>(out.size()) > params.max_packet_bytes)
    return make_error(ErrorCode::kInvalidArgument, "AT*" + std::string(at_name(command)) + " is " + std::to_string(out.size()) +
                                                      " bytes, over max_packet_bytes = " + std::to_string(params.max_packet_bytes));
  return out;
}

Result<std::vector<std::string>> AtEncoder::encode(std::span<const AtCommand> commands) {
  std::vector<std::string> packets;
  uint32_t seq = next_sequence_;
  std::string current;
  for (const AtCommand& c : commands) {
    Result<std::string> one = encode_at(c, seq, params_);
    if (!one.ok()) return one.error();
    ++seq;
    if (!current.empty() && static_cast<int64_t>(current.size() + one.value().size()) > params_.max_packet_bytes) {
      packets.push_back(std::move(current));
      current.clear();
    }
    current += one.value();
  }
  if (!current.empty()) packets.push_back(std::move(current));
  next_sequence_ = seq;
  return packets;
}

// ---- parser ----

namespace {

struct Arg {
  bool is_string = false;
  int32_t number = 0;
  std::string text;
};

// One command's text between "AT*" and its CR (exclusive). nullopt when malformed.
struct RawCommand {
  std::string name;
  uint32_t sequence = 0;
  std::vector<Arg> args;
};

std::optional<int64_t> parse_int(std::string_view s) {
  if (s.empty()) return std::nullopt;
  int64_t v = 0;
  const char* b = s.data();
  const char* e = s.data() + s.size();
  if (*b == '+') {
    ++b;
    if (b == e || *b == '-') return std::nullopt;
  }
  auto [p, ec] = std::from_chars(b, e, v);
  if (ec != std::errc() || p != e) return std::nullopt;
  return v;
}

std::optional<RawCommand> split_command(std::string_view line) {
  if (line.size() < 3 || line.substr(0, 3) != "AT*") return std::nullopt;
  line.remove_prefix(3);
  const std::size_t eq = line.find('=');
  if (eq == std::string_view::npos || eq == 0) return std::nullopt;
  RawCommand raw;
  raw.name = std::string(line.substr(0, eq));
  for (char c : raw.name) {
    if (!((c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_')) return std::nullopt;
  }
  std::string_view rest = line.substr(eq + 1);
  // Sequence number first.
  std::size_t comma = rest.find(',');
  std::string_view seq_text = rest.substr(0, comma);
  const std::optional<int64_t> seq = parse_int(seq_text);
  if (!seq || *seq < 0 || *seq > std::numeric_limits<uint32_t>::max() || seq_text[0] == '-') return std::nullopt;
  raw.sequence = static_cast<uint32_t>(*seq);
  if (comma == std::string_view::npos) return raw;
  rest.remove_prefix(comma + 1);
  while (true) {
    Arg arg;
    if (!rest.empty() && rest[0] == '"') {
      const std::size_t close = rest.find('"', 1);
      if (close == std::string_view::npos) return std::nullopt;
      arg.is_string = true;
      arg.text = std::string(rest.substr(1, close - 1));
      if (arg.text.find('\n') != std::string::npos) return std::nullopt;  // as the encoder refuses to send
      rest.remove_prefix(close + 1);
      raw.args.push_back(std::move(arg));
      if (rest.empty()) return raw;
      if (rest[0] != ',') return std::nullopt;
      rest.remove_prefix(1);
      continue;
    }
    comma = rest.find(',');
    const std::string_view text = rest.substr(0, comma);
    const std::optional<int64_t> v = parse_int(text);
    if (!v || *v < std::numeric_limits<int32_t>::min() || *v > std::numeric_limits<uint32_t>::max()) return std::nullopt;
    // A uint32 written without sign (e.g. AT*REF's 0x11540200 by a client that prints unsigned) keeps its bits.
    arg.number = static_cast<int32_t>(static_cast<uint32_t>(*v & 0xFFFFFFFF));
    raw.args.push_back(std::move(arg));
    if (comma == std::string_view::npos) return raw;
    rest.remove_prefix(comma + 1);
  }
}

bool all_numbers(const std::vector<Arg>& a, std::size_t n) {
  if (a.size() != n) return false;
  for (const Arg& x : a)
    if (x.is_string) return false;
  return true;
}
bool all_strings(const std::vector<Arg>& a, std::size_t n) {
  if (a.size() != n) return false;
  for (const Arg& x : a)
    if (!x.is_string) return false;
  return true;
}

enum class Decoded { kOk, kMalformed, kUnknown };

Decoded decode(const RawCommand& raw, AtCommand& out) {
  const auto& a = raw.args;
  if (raw.name == "REF") {
    if (!all_numbers(a, 1)) return Decoded::kMalformed;
    const auto v = static_cast<uint32_t>(a[0].number);
    out = Ref{(v & kRefTakeoffBit) != 0, (v & kRefEmergencyBit) != 0};
  } else if (raw.name == "PCMD") {
    if (!all_numbers(a, 5)) return Decoded::kMalformed;
    out = Pcmd{static_cast<uint32_t>(a[0].number), at_int_to_float(a[1].number), at_int_to_float(a[2].number),
               at_int_to_float(a[3].number), at_int_to_float(a[4].number)};
  } else if (raw.name == "PCMD_MAG") {
    if (!all_numbers(a, 7)) return Decoded::kMalformed;
    out = PcmdMag{static_cast<uint32_t>(a[0].number), at_int_to_float(a[1].number), at_int_to_float(a[2].number),
                  at_int_to_float(a[3].number),       at_int_to_float(a[4].number), at_int_to_float(a[5].number),
                  at_int_to_float(a[6].number)};
  } else if (raw.name == "FTRIM") {
    if (!a.empty()) return Decoded::kMalformed;
    out = Ftrim{};
  } else if (raw.name == "COMWDG") {
    if (!a.empty()) return Decoded::kMalformed;
    out = Comwdg{};
  } else if (raw.name == "CONFIG") {
    if (!all_strings(a, 2)) return Decoded::kMalformed;
    out = Config{a[0].text, a[1].text};
  } else if (raw.name == "CONFIG_IDS") {
    if (!all_strings(a, 3)) return Decoded::kMalformed;
    out = ConfigIds{a[0].text, a[1].text, a[2].text};
  } else if (raw.name == "CTRL") {
    if (!all_numbers(a, 2)) return Decoded::kMalformed;
    out = Ctrl{a[0].number, a[1].number};
  } else {
    return Decoded::kUnknown;
  }
  return Decoded::kOk;
}

}  // namespace

AtDatagram parse_at_datagram(std::span<const uint8_t> datagram, const AtParams& params) {
  AtDatagram result;
  if (static_cast<int64_t>(datagram.size()) > params.max_packet_bytes) {
    result.oversized = true;
    return result;
  }
  const std::string_view text(reinterpret_cast<const char*>(datagram.data()), datagram.size());
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t cr = text.find('\r', pos);
    if (cr == std::string_view::npos) {
      // A command without its final CR: truncated (a trailing LF alone is tolerated as padding).
      const std::string_view tail = text.substr(pos);
      if (tail.find_first_not_of("\n") != std::string_view::npos) ++result.malformed;
      break;
    }
    std::string_view line = text.substr(pos, cr - pos);
    pos = cr + 1;
    while (!line.empty() && line.front() == '\n') line.remove_prefix(1);  // some clients send CR LF
    if (line.empty()) continue;
    const std::optional<RawCommand> raw = split_command(line);
    if (!raw) {
      ++result.malformed;
      continue;
    }
    ParsedAt parsed;
    parsed.sequence = raw->sequence;
    switch (decode(*raw, parsed.command)) {
      case Decoded::kOk: result.commands.push_back(std::move(parsed)); break;
      case Decoded::kMalformed: ++result.malformed; break;
      case Decoded::kUnknown:
        ++result.unknown;
        result.unknown_names.push_back(raw->name);
        break;
    }
  }
  return result;
}

std::vector<ParsedAt> AtParser::feed(std::span<const uint8_t> datagram) {
  ++stats_.datagrams;
  AtDatagram d = parse_at_datagram(datagram, params_);
  if (d.oversized) ++stats_.oversized_datagrams;
  stats_.malformed += d.malformed;
  stats_.unknown += d.unknown;
  std::vector<ParsedAt> accepted;
  for (ParsedAt& p : d.commands) {
    if (p.sequence == 1 || p.sequence > last_sequence_) {
      last_sequence_ = p.sequence;
      ++stats_.commands;
      accepted.push_back(std::move(p));
    } else {
      ++stats_.stale;
    }
  }
  return accepted;
}

}  // namespace skytrack::ardrone
