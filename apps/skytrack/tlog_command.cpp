// skytrack tlog FILE: a flight log (QGroundControl's telemetry-log format, as `skytrack follow` writes
// flight.tlog) read back: a summary of who sent what (messages per system, component and name, rates,
// lost packets from the sequence numbers), or with --json every message as one JSON line with its time
// and fields by name (for jq, pandas, or replaying a flight's commands against a test).
#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <tuple>

#include "commands.hpp"
#include "skytrack/mavlink/fields_json.hpp"
#include "skytrack/mavlink/tlog.hpp"

namespace skytrack::app {
namespace {

struct TlogOptions {
  std::string file;
  bool json = false;
  std::string message;  // only this message name (e.g. SET_POSITION_TARGET_LOCAL_NED)
};

int run_tlog(const TlogOptions& o) {
  auto log = mavlink::read_tlog(o.file);
  if (!log) {
    std::cerr << "skytrack tlog: " << log.error().message << "\n";
    return 1;
  }
  if (o.json) {
    for (const auto& r : log->records) {
      const auto* info = r.frame.info;
      if (!o.message.empty() && (info == nullptr || o.message != info->name)) continue;
      nlohmann::ordered_json j;
      j["t_unix_s"] = static_cast<double>(r.unix_us) * 1e-6;
      j["sysid"] = r.frame.sysid;
      j["compid"] = r.frame.compid;
      j["seq"] = r.frame.seq;
      j["msgid"] = r.frame.msgid;
      j["name"] = info != nullptr ? info->name : "?";
      j["signed"] = r.frame.signature.has_value();
      if (info != nullptr) j["fields"] = mavlink::fields_json(*info, r.frame.payload);
      std::cout << j.dump() << "\n";
    }
    return 0;
  }
  struct Count {
    uint64_t n = 0;
    uint64_t first_us = 0, last_us = 0;
  };
  std::map<std::tuple<int, int, std::string>, Count> counts;
  std::map<std::pair<int, int>, std::pair<uint64_t, uint64_t>> seq;  // frames, lost
  std::map<std::pair<int, int>, uint8_t> last_seq;
  for (const auto& r : log->records) {
    const std::string name = r.frame.info != nullptr ? r.frame.info->name : "id " + std::to_string(r.frame.msgid);
    Count& c = counts[{r.frame.sysid, r.frame.compid, name}];
    if (c.n++ == 0) c.first_us = r.unix_us;
    c.last_us = r.unix_us;
    const std::pair<int, int> who{r.frame.sysid, r.frame.compid};
    auto it = last_seq.find(who);
    if (it != last_seq.end()) seq[who].second += static_cast<uint8_t>(r.frame.seq - it->second - 1);
    last_seq[who] = r.frame.seq;
    ++seq[who].first;
  }
  const double span_s = log->records.empty() ? 0.0
                                             : static_cast<double>(log->records.back().unix_us - log->records.front().unix_us) * 1e-6;
  std::printf("%s: %zu messages over %.1f s, %llu unreadable records\n", o.file.c_str(), log->records.size(), span_s,
              static_cast<unsigned long long>(log->bad_records));
  std::printf("%-8s %-8s %-36s %8s %9s\n", "system", "comp", "message", "count", "rate_hz");
  for (const auto& [k, c] : counts) {
    const double s = static_cast<double>(c.last_us - c.first_us) * 1e-6;
    std::printf("%-8d %-8d %-36s %8llu %9.1f\n", std::get<0>(k), std::get<1>(k), std::get<2>(k).c_str(),
                static_cast<unsigned long long>(c.n), s > 0 ? static_cast<double>(c.n - 1) / s : 0.0);
  }
  for (const auto& [who, fl] : seq)
    std::printf("system %d component %d: %llu frames, %llu lost by sequence number\n", who.first, who.second,
                static_cast<unsigned long long>(fl.first), static_cast<unsigned long long>(fl.second));
  return 0;
}

}  // namespace

void add_tlog_command(CLI::App& app, CommandRun& run) {
  auto opt = std::make_shared<TlogOptions>();
  auto* cmd = app.add_subcommand("tlog", "Read a MAVLink flight log (.tlog, as skytrack follow writes): a summary, or every message as JSON");
  cmd->add_option("file", opt->file, "The .tlog file")->required()->check(CLI::ExistingFile);
  cmd->add_flag("--json", opt->json, "Every message as one JSON line (time, ids, name, fields)");
  cmd->add_option("--message", opt->message, "With --json: only this message (e.g. SET_POSITION_TARGET_LOCAL_NED)");
  cmd->callback([opt, &run] { run = [opt] { return run_tlog(*opt); }; });
}

}  // namespace skytrack::app
