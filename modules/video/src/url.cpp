#include "skytrack/video/url.hpp"

#include <algorithm>
#include <cctype>

namespace skytrack::video {
namespace {

bool starts_with(std::string_view s, std::string_view p) { return s.substr(0, p.size()) == p; }

}  // namespace

bool is_rtp_stream_url(std::string_view spec) { return starts_with(spec, "udp://") || starts_with(spec, "rtp://"); }

Result<StreamUrl> parse_stream_url(std::string_view url) {
  const std::string quoted = "'" + std::string(url) + "'";
  StreamUrl out;
  const auto sep = url.find("://");
  if (sep == std::string_view::npos) {
    return make_error(ErrorCode::kInvalidArgument, quoted + ": not a URL (expected udp://HOST:PORT or udp://:PORT)");
  }
  out.scheme = std::string(url.substr(0, sep));
  if (out.scheme != "udp" && out.scheme != "rtp") {
    return make_error(ErrorCode::kInvalidArgument,
                      quoted + ": scheme '" + out.scheme + "' is not supported (expected udp:// or rtp://)");
  }
  const std::string_view rest = url.substr(sep + 3);
  if (rest.find_first_of("/?#@") != std::string_view::npos) {
    return make_error(ErrorCode::kInvalidArgument, quoted + ": only HOST:PORT may follow '" + out.scheme + "://' (no path, query or user)");
  }
  const auto colon = rest.rfind(':');
  if (colon == std::string_view::npos) {
    return make_error(ErrorCode::kInvalidArgument, quoted + ": no port (expected " + out.scheme + "://HOST:PORT)");
  }
  out.host = std::string(rest.substr(0, colon));
  if (out.host.find(':') != std::string::npos) {
    return make_error(ErrorCode::kInvalidArgument, quoted + ": IPv6 hosts are not supported");
  }
  if (!std::all_of(out.host.begin(), out.host.end(),
                   [](unsigned char c) { return std::isalnum(c) || c == '.' || c == '-' || c == '_'; })) {
    return make_error(ErrorCode::kInvalidArgument, quoted + ": host '" + out.host + "' is not a host name or IPv4 address");
  }
  const std::string_view port = rest.substr(colon + 1);
  if (port.empty() || port.size() > 5 || !std::all_of(port.begin(), port.end(), [](unsigned char c) { return std::isdigit(c); })) {
    return make_error(ErrorCode::kInvalidArgument, quoted + ": port '" + std::string(port) + "' is not a number in 1..65535");
  }
  const int p = std::stoi(std::string(port));
  if (p < 1 || p > 65535) {
    return make_error(ErrorCode::kInvalidArgument, quoted + ": port " + std::to_string(p) + " is outside 1..65535");
  }
  out.port = static_cast<uint16_t>(p);
  return out;
}

}  // namespace skytrack::video
