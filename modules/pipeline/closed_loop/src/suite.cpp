#include "skytrack/closed_loop/suite.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <regex>
#include <set>
#include <sstream>

#include "skytrack/closed_loop/report.hpp"
#include "skytrack/core/params.hpp"

namespace fs = std::filesystem;

namespace skytrack::closed_loop {

const char* to_string(SuiteRole role) { return role == SuiteRole::kTune ? "tune" : "report"; }
const char* to_string(SeedSet set) {
  switch (set) {
    case SeedSet::kTune: return "tune";
    case SeedSet::kHeldOut: return "held-out";
    case SeedSet::kReport: return "report";
  }
  return "?";
}

namespace {

Error manifest_error(const std::string& source, const std::string& key, const std::string& what) {
  return make_error(ErrorCode::kInvalidArgument, source + ": " + key + ": " + what);
}

// A seed set: {first: N, count: M} or a list of seeds.
Result<std::vector<uint64_t>> parse_seeds(const YAML::Node& n, const std::string& source, const std::string& key) {
  std::vector<uint64_t> seeds;
  try {
    if (n.IsMap()) {
      for (auto it = n.begin(); it != n.end(); ++it) {
        const std::string k = it->first.as<std::string>();
        if (k != "first" && k != "count")
          return manifest_error(source, key + "." + k, "unknown key (a seed range has: first, count)");
      }
      if (!n["first"] || !n["count"]) return manifest_error(source, key, "a seed range needs both first and count");
      const int64_t first = n["first"].as<int64_t>(), count = n["count"].as<int64_t>();
      if (first < 0) return manifest_error(source, key + ".first", "must be >= 0, got " + std::to_string(first));
      if (count < 1 || count > 100000)
        return manifest_error(source, key + ".count", "must be in [1, 100000], got " + std::to_string(count));
      for (int64_t i = 0; i < count; ++i) seeds.push_back(static_cast<uint64_t>(first + i));
    } else if (n.IsSequence()) {
      for (std::size_t i = 0; i < n.size(); ++i) {
        const int64_t s = n[i].as<int64_t>();
        if (s < 0) return manifest_error(source, key + "[" + std::to_string(i) + "]", "a seed must be >= 0");
        seeds.push_back(static_cast<uint64_t>(s));
      }
    } else {
      return manifest_error(source, key, "expected {first: N, count: M} or a list of seeds");
    }
  } catch (const YAML::Exception& e) {
    return manifest_error(source, key, std::string("expected whole numbers (") + e.what() + ")");
  }
  if (seeds.empty()) return manifest_error(source, key, "no seeds");
  if (std::set<uint64_t>(seeds.begin(), seeds.end()).size() != seeds.size())
    return manifest_error(source, key, "a seed is listed twice");
  return seeds;
}

std::string seed_list(const std::vector<uint64_t>& seeds) {
  std::string out;
  for (std::size_t i = 0; i < seeds.size();) {
    std::size_t j = i;
    while (j + 1 < seeds.size() && seeds[j + 1] == seeds[j] + 1) ++j;
    if (!out.empty()) out += ",";
    out += std::to_string(seeds[i]);
    if (j > i) out += "-" + std::to_string(seeds[j]);
    i = j + 1;
  }
  return out;
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

}  // namespace

Result<SuiteManifest> parse_suite_manifest(const YAML::Node& root, const std::string& source, const fs::path& base_dir) {
  if (!root || !root.IsMap()) return make_error(ErrorCode::kParseError, source + ": expected a map with a 'scenarios' list");
  SuiteManifest m;
  m.source = source;
  for (auto it = root.begin(); it != root.end(); ++it) {
    const std::string k = it->first.as<std::string>();
    if (k != "name" && k != "scenarios") return manifest_error(source, k, "unknown key (known: name, scenarios)");
  }
  try {
    if (root["name"]) m.name = root["name"].as<std::string>();
  } catch (const YAML::Exception&) {
    return manifest_error(source, "name", "expected a string");
  }
  const YAML::Node list = root["scenarios"];
  if (!list) return manifest_error(source, "scenarios", "missing (a list of scenario entries)");
  if (!list.IsSequence() || list.size() == 0) return manifest_error(source, "scenarios", "expected a non-empty list");
  std::set<std::string> names;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string at = "scenarios[" + std::to_string(i) + "]";
    const YAML::Node n = list[i];
    if (!n.IsMap()) return manifest_error(source, at, "expected a map");
    static const std::set<std::string> known = {"name", "scenario", "role", "tune_seeds", "heldout_seeds", "seeds"};
    for (auto it = n.begin(); it != n.end(); ++it) {
      const std::string k = it->first.as<std::string>();
      if (!known.contains(k))
        return manifest_error(source, at + "." + k, "unknown key (known: name, scenario, role, tune_seeds, heldout_seeds, seeds)");
    }
    SuiteEntry e;
    auto str = [&](const char* key, std::string& out) -> Status {
      if (!n[key]) return manifest_error(source, at + "." + key, "missing");
      try {
        out = n[key].as<std::string>();
      } catch (const YAML::Exception&) {
        return manifest_error(source, at + "." + key, "expected a string");
      }
      if (out.empty()) return manifest_error(source, at + "." + key, "empty");
      return ok_status();
    };
    std::string file, role;
    if (auto st = str("name", e.name); !st) return st.error();
    if (auto st = str("scenario", file); !st) return st.error();
    if (auto st = str("role", role); !st) return st.error();
    if (!names.insert(e.name).second) return manifest_error(source, at + ".name", "'" + e.name + "' is used twice");
    const fs::path p = fs::path(file).is_absolute() ? fs::path(file) : base_dir / file;
    std::error_code ec;
    if (!fs::is_regular_file(p, ec))
      return manifest_error(source, at + ".scenario", "no scenario file '" + p.string() + "'");
    e.scenario_file = p.string();
    auto seeds_of = [&](const char* key, std::vector<uint64_t>& out) -> Status {
      if (!n[key]) return manifest_error(source, at + "." + key, std::string("missing (role ") + role + " needs it)");
      auto s = parse_seeds(n[key], source, at + "." + key);
      if (!s) return s.error();
      out = std::move(*s);
      return ok_status();
    };
    auto forbid = [&](const char* key) -> Status {
      if (n[key]) return manifest_error(source, at + "." + key, "not allowed with role " + role);
      return ok_status();
    };
    if (role == "tune") {
      e.role = SuiteRole::kTune;
      if (auto st = forbid("seeds"); !st) return st.error();
      if (auto st = seeds_of("tune_seeds", e.tune_seeds); !st) return st.error();
      if (auto st = seeds_of("heldout_seeds", e.measure_seeds); !st) return st.error();
    } else if (role == "report") {
      e.role = SuiteRole::kReport;
      if (auto st = forbid("tune_seeds"); !st) return st.error();
      if (auto st = forbid("heldout_seeds"); !st) return st.error();
      if (auto st = seeds_of("seeds", e.measure_seeds); !st) return st.error();
    } else {
      return manifest_error(source, at + ".role", "'" + role + "' is not one of: tune, report");
    }
    m.entries.push_back(std::move(e));
  }
  // No seed of a scenario file both tuned on and measured as never tuned on.
  std::map<std::string, std::set<uint64_t>> tuned;
  for (const auto& e : m.entries) {
    std::error_code ec;
    const std::string key = fs::weakly_canonical(e.scenario_file, ec).string();
    tuned[key].insert(e.tune_seeds.begin(), e.tune_seeds.end());
  }
  for (std::size_t i = 0; i < m.entries.size(); ++i) {
    const auto& e = m.entries[i];
    std::error_code ec;
    const auto& t = tuned[fs::weakly_canonical(e.scenario_file, ec).string()];
    for (uint64_t s : e.measure_seeds)
      if (t.contains(s))
        return manifest_error(source, "scenarios[" + std::to_string(i) + "]." + (e.role == SuiteRole::kTune ? "heldout_seeds" : "seeds"),
                              "seed " + std::to_string(s) + " of " + e.scenario_file +
                                  " is also a tuning seed: tuning and held-out seeds must be distinct");
  }
  return m;
}

Result<SuiteManifest> load_suite_manifest(const std::string& path) {
  auto root = load_yaml_file(path);
  if (!root) return root.error();
  return parse_suite_manifest(*root, path, fs::path(path).parent_path());
}

Result<std::vector<SuiteRunSpec>> plan_suite(const SuiteManifest& m, const SuiteSelection& sel) {
  std::optional<std::regex> re;
  if (!sel.filter.empty()) {
    try {
      re.emplace(sel.filter, std::regex::ECMAScript);
    } catch (const std::regex_error& e) {
      return make_error(ErrorCode::kInvalidArgument, "--suite-filter: '" + sel.filter + "' is not a regular expression (" + e.what() + ")");
    }
  }
  std::vector<SuiteRunSpec> plan;
  for (std::size_t i = 0; i < m.entries.size(); ++i) {
    const SuiteEntry& e = m.entries[i];
    if (re && !std::regex_search(e.name, *re)) continue;
    const std::vector<SeedSet> sets =
        e.role == SuiteRole::kTune ? std::vector<SeedSet>{SeedSet::kTune, SeedSet::kHeldOut} : std::vector<SeedSet>{SeedSet::kReport};
    for (SeedSet set : sets) {
      const auto& seeds = e.seeds(set);
      const std::size_t n = sel.seeds_per_set > 0 ? std::min(seeds.size(), static_cast<std::size_t>(sel.seeds_per_set)) : seeds.size();
      for (std::size_t k = 0; k < n; ++k) plan.push_back({i, set, seeds[k]});
    }
  }
  if (plan.empty())
    return make_error(ErrorCode::kInvalidArgument, "--suite-filter: '" + sel.filter + "' selects no scenario of " + m.source);
  return plan;
}

Result<sim::Scenario> load_suite_scenario(const SuiteEntry& entry, const SuiteRunConfig& config) {
  auto sc = sim::load_scenario(entry.scenario_file);
  if (!sc) return sc.error();
  if (config.duration_s > 0) sc->duration_s = config.duration_s;
  if (config.no_render) sc->camera.render = false;
  return sc;
}

std::vector<SuiteRunOutcome> run_suite(const SuiteManifest& m, const std::vector<SuiteRunSpec>& plan,
                                       const SuiteRunConfig& config, const SuiteHooks& hooks) {
  std::vector<SuiteRunOutcome> outcomes;
  outcomes.reserve(plan.size());
  std::map<std::size_t, Result<sim::Scenario>> scenarios;  // each file loaded once
  for (std::size_t k = 0; k < plan.size(); ++k) {
    const SuiteRunSpec& spec = plan[k];
    if (hooks.on_start) hooks.on_start(spec, k, plan.size());
    SuiteRunOutcome out;
    out.spec = spec;
    auto it = scenarios.find(spec.entry);
    if (it == scenarios.end()) it = scenarios.emplace(spec.entry, load_suite_scenario(m.entries[spec.entry], config)).first;
    const auto fail = [&](const std::string& msg) {
      out.ok = false;
      out.error = msg;
    };
    if (!it->second) {
      fail(it->second.error().message);
    } else if (!config.make_tracker) {
      fail("no tracker");
    } else {
      const sim::Scenario& sc = *it->second;
      auto tracker = config.make_tracker();
      if (!tracker) {
        fail("tracker: " + tracker.error().message);
      } else {
        RunHooks rh;
        rh.on_progress = hooks.on_progress;
        auto result = run_closed_loop(sc, spec.seed, config.params, *tracker, rh);
        if (!result) {
          fail(result.error().message);
        } else {
          Status st = hooks.on_result ? hooks.on_result(spec, *result, sc) : ok_status();
          if (!st) {
            fail(st.error().message);
          } else {
            out.ok = true;
            out.run = run_json(*result, sc, config.controller, config.tracker);
          }
        }
      }
    }
    outcomes.push_back(std::move(out));
    if (hooks.on_done) hooks.on_done(outcomes);
  }
  return outcomes;
}

namespace {

// Accumulates runs into a row.
struct RowAcc {
  SuiteRow row;
  std::vector<double> in_view, following, position, lost, hold;
  int64_t n_t = 0, n_td = 0;
  std::vector<uint64_t> seeds;
  void add(const SuiteRunOutcome& o) {
    ++row.runs;
    seeds.push_back(o.spec.seed);
    if (!o.ok) {
      ++row.failed_runs;
      row.errors.push_back("seed " + std::to_string(o.spec.seed) + ": " + o.error);
      return;
    }
    const auto& r = o.run;
    const double iv = r["target_in_view_fraction"].get<double>();
    const int occ = r["occlusions"].get<int>(), re = r["reacquired_occlusions"].get<int>();
    in_view.push_back(iv);
    following.push_back(r["following_distance_rmse_m"].get<double>());
    position.push_back(r["target_position_rmse_m"].get<double>());
    lost.push_back(r["lost_fraction"].get<double>());
    hold.push_back(r["hold_fraction"].get<double>());
    row.occlusions += occ;
    row.reacquired += re;
    if (iv >= 0.98 && re == occ) ++row.runs_meeting_goal;
    n_t += r["table_i"]["n_t"].get<int64_t>();
    n_td += r["table_i"]["n_td"].get<int64_t>();
    row.false_tracked_frames += r["table_i"]["false_tracked"].get<int64_t>();
  }
  SuiteRow finish(bool list_seeds) {
    if (!in_view.empty()) {
      const Spread s = spread(in_view);
      row.in_view_mean = s.mean;
      row.in_view_min = s.min;
      row.following_rmse_mean_m = spread(following).mean;
      row.target_position_rmse_mean_m = spread(position).mean;
      row.lost_fraction_mean = spread(lost).mean;
      row.hold_fraction_mean = spread(hold).mean;
    }
    row.tracked_accuracy = n_t > 0 ? static_cast<double>(n_td) / static_cast<double>(n_t) : 0.0;
    if (list_seeds) {
      std::sort(seeds.begin(), seeds.end());
      row.seed_list = seed_list(seeds);
    }
    return row;
  }
};

}  // namespace

SuiteTable suite_table(const SuiteManifest& m, const std::vector<SuiteRunSpec>& plan,
                       const std::vector<SuiteRunOutcome>& outcomes) {
  // Rows in plan order; planned runs without an outcome yet are not counted.
  std::vector<std::pair<std::size_t, SeedSet>> keys;
  std::map<std::pair<std::size_t, SeedSet>, RowAcc> rows;
  for (const auto& s : plan) {
    const auto key = std::make_pair(s.entry, s.set);
    if (!rows.contains(key)) {
      keys.push_back(key);
      RowAcc& a = rows[key];
      a.row.scenario = m.entries[s.entry].name;
      a.row.role = to_string(m.entries[s.entry].role);
      a.row.seeds = to_string(s.set);
    }
  }
  std::map<SeedSet, RowAcc> sets;
  RowAcc never;
  for (const auto& o : outcomes) {
    rows[{o.spec.entry, o.spec.set}].add(o);
    sets[o.spec.set].add(o);
    if (o.spec.set != SeedSet::kTune) never.add(o);
  }
  SuiteTable t;
  for (const auto& k : keys) t.rows.push_back(rows[k].finish(true));
  for (SeedSet s : {SeedSet::kTune, SeedSet::kHeldOut, SeedSet::kReport}) {
    auto it = sets.find(s);
    if (it == sets.end()) continue;
    it->second.row.scenario = std::string("all ") + to_string(s);
    it->second.row.role = s == SeedSet::kTune ? "tune" : s == SeedSet::kHeldOut ? "tune" : "report";
    it->second.row.seeds = to_string(s);
    t.rollups.push_back(it->second.finish(false));
  }
  if (never.row.runs > 0) {
    never.row.scenario = "all never tuned";
    never.row.role = "tune+report";
    never.row.seeds = "held-out+report";
    t.rollups.push_back(never.finish(false));
  }
  return t;
}

std::string suite_markdown(const SuiteTable& t, const std::string& header) {
  std::ostringstream os;
  if (!header.empty()) os << header << (header.back() == '\n' ? "" : "\n") << "\n";
  auto line = [&](const SuiteRow& r, bool bold) {
    const std::string b = bold ? "**" : "";
    const int done = r.runs - r.failed_runs;
    os << "| " << b << r.scenario << b << " | " << r.role << " | " << r.seeds << " | " << (r.seed_list.empty() ? "" : r.seed_list)
       << " | " << r.runs << " | " << r.failed_runs << " | "
       << (done > 0 ? fmt("%.1f", 100 * r.in_view_mean) + " | " + fmt("%.1f", 100 * r.in_view_min) : std::string("- | -")) << " | "
       << r.runs_meeting_goal << "/" << r.runs << " | " << r.reacquired << "/" << r.occlusions << " | "
       << (done > 0 ? fmt("%.1f", 100 * r.tracked_accuracy) : std::string("-")) << " | " << r.false_tracked_frames << " | "
       << (done > 0 ? fmt("%.2f", r.following_rmse_mean_m) + " | " + fmt("%.2f", r.target_position_rmse_mean_m) + " | " +
                          fmt("%.1f", 100 * r.lost_fraction_mean) + " | " + fmt("%.1f", 100 * r.hold_fraction_mean)
                    : std::string("- | - | - | -"))
       << " |\n";
  };
  const char* head =
      "| Scenario | Role | Seeds | Seed list | Runs | Failed runs | In view mean % | In view min % | Runs meeting goal | "
      "Occlusions re-acquired | Tracked (Table I) % | False-tracked frames | Following RMSE m | Target position RMSE m | "
      "Lost % | Hover % |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  os << head;
  for (const auto& r : t.rows) line(r, false);
  if (!t.rollups.empty()) {
    os << "\nRoll-up per seed set (tune: the tuning seeds of tune scenarios; held-out: their held-out seeds; "
          "report: scenarios no parameter is tuned on):\n\n"
       << head;
    for (const auto& r : t.rollups) line(r, true);
  }
  bool any_error = false;
  for (const auto& r : t.rows)
    for (const auto& e : r.errors) {
      if (!any_error) os << "\nFailed runs:\n\n";
      any_error = true;
      os << "- " << r.scenario << " (" << r.seeds << ") " << e << "\n";
    }
  os << "\nIn view: share of captures after the selection with the target's centre in the image (mean and minimum "
        "over the completed runs). Runs meeting goal: in view >= 98 % and every occlusion re-acquired (issue 18). "
        "Tracked: seed 000 Table I accuracy N_td / N_t, pooled. False-tracked frames: reported as tracked with the box "
        "off the target. Following RMSE: excursion of the true distance from the eq. 7 band. Lost: processed frames in "
        "the lost phase; Hover: control steps in hold mode (means over runs).\n";
  return os.str();
}

std::string suite_csv(const SuiteTable& t) {
  std::ostringstream os;
  os << "kind,scenario,role,seeds,seed_list,runs,failed_runs,in_view_mean,in_view_min,runs_meeting_goal,occlusions,"
        "reacquired_occlusions,tracked_accuracy,false_tracked_frames,following_rmse_mean_m,target_position_rmse_mean_m,"
        "lost_fraction_mean,hold_fraction_mean\n";
  auto line = [&](const SuiteRow& r, const char* kind) {
    os << kind << ',' << r.scenario << ',' << r.role << ',' << r.seeds << ",\"" << r.seed_list << "\"," << r.runs << ','
       << r.failed_runs << ',' << fmt("%.6f", r.in_view_mean) << ',' << fmt("%.6f", r.in_view_min) << ',' << r.runs_meeting_goal
       << ',' << r.occlusions << ',' << r.reacquired << ',' << fmt("%.6f", r.tracked_accuracy) << ',' << r.false_tracked_frames
       << ',' << fmt("%.6f", r.following_rmse_mean_m) << ',' << fmt("%.6f", r.target_position_rmse_mean_m) << ','
       << fmt("%.6f", r.lost_fraction_mean) << ',' << fmt("%.6f", r.hold_fraction_mean) << '\n';
  };
  for (const auto& r : t.rows) line(r, "scenario");
  for (const auto& r : t.rollups) line(r, "rollup");
  return os.str();
}

namespace {
nlohmann::json row_json(const SuiteRow& r) {
  return {{"scenario", r.scenario},
          {"role", r.role},
          {"seeds", r.seeds},
          {"seed_list", r.seed_list},
          {"runs", r.runs},
          {"failed_runs", r.failed_runs},
          {"in_view_mean", r.in_view_mean},
          {"in_view_min", r.in_view_min},
          {"runs_meeting_goal", r.runs_meeting_goal},
          {"occlusions", r.occlusions},
          {"reacquired_occlusions", r.reacquired},
          {"tracked_accuracy", r.tracked_accuracy},
          {"false_tracked_frames", r.false_tracked_frames},
          {"following_rmse_mean_m", r.following_rmse_mean_m},
          {"target_position_rmse_mean_m", r.target_position_rmse_mean_m},
          {"lost_fraction_mean", r.lost_fraction_mean},
          {"hold_fraction_mean", r.hold_fraction_mean},
          {"errors", r.errors}};
}
}  // namespace

nlohmann::json suite_json(const SuiteTable& t, const std::vector<SuiteRunOutcome>& outcomes, const SuiteManifest& m,
                          const nlohmann::json& meta) {
  nlohmann::json j = meta;
  j["manifest"] = m.source;
  j["suite"] = m.name;
  j["rows"] = nlohmann::json::array();
  for (const auto& r : t.rows) j["rows"].push_back(row_json(r));
  j["rollups"] = nlohmann::json::array();
  for (const auto& r : t.rollups) j["rollups"].push_back(row_json(r));
  j["runs"] = nlohmann::json::array();
  for (const auto& o : outcomes) {
    nlohmann::json r = {{"scenario", m.entries[o.spec.entry].name}, {"seeds", to_string(o.spec.set)},
                        {"seed", o.spec.seed},                       {"ok", o.ok}};
    if (!o.ok) r["error"] = o.error;
    else r["metrics"] = o.run;
    j["runs"].push_back(std::move(r));
  }
  return j;
}

Result<std::string> suite_plot_png(const SuiteTable& t, const std::string& title) {
  std::vector<const SuiteRow*> rows;
  for (const auto& r : t.rows) rows.push_back(&r);
  for (const auto& r : t.rollups) rows.push_back(&r);
  const int label_w = 330, bar_w = 420, row_h = 30, top = 64, gap = 40;
  const int width = label_w + 2 * bar_w + gap + 30;
  const int height = top + static_cast<int>(rows.size()) * row_h + 54 + (t.rollups.empty() ? 0 : 10);
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  const cv::Scalar black(0, 0, 0), grey(170, 170, 170);
  auto colour = [](const std::string& seeds) {
    if (seeds == "tune") return cv::Scalar(60, 160, 240);          // orange
    if (seeds == "held-out") return cv::Scalar(200, 140, 40);     // blue
    if (seeds == "report") return cv::Scalar(90, 170, 60);        // green
    return cv::Scalar(120, 120, 120);
  };
  cv::putText(img, title, {10, 24}, font, 0.6, black, 1, cv::LINE_AA);
  const int x0 = label_w, x1 = label_w + bar_w + gap;
  cv::putText(img, "target in view, % (bar: mean, tick: min)", {x0, 50}, font, 0.45, black, 1, cv::LINE_AA);
  cv::putText(img, "occlusions re-acquired, %", {x1, 50}, font, 0.45, black, 1, cv::LINE_AA);
  const int y_end = top + static_cast<int>(rows.size()) * row_h + (t.rollups.empty() ? 0 : 10);
  for (int p = 0; p <= 100; p += 25)
    for (int x : {x0, x1}) {
      const int xp = x + bar_w * p / 100;
      cv::line(img, {xp, top - 4}, {xp, y_end}, grey, 1);
      cv::putText(img, std::to_string(p), {xp - 8, y_end + 16}, font, 0.4, black, 1, cv::LINE_AA);
    }
  for (int x : {x0, x1}) {
    const int xp = x + bar_w * 98 / 100;
    cv::line(img, {xp, top - 4}, {xp, y_end}, cv::Scalar(0, 0, 200), 1);  // the 98 % goal
  }
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const SuiteRow& r = *rows[i];
    const bool rollup = i >= t.rows.size();
    const int y = top + static_cast<int>(i) * row_h + (rollup ? 10 : 0);
    if (rollup && i == t.rows.size()) cv::line(img, {5, y - 5}, {width - 5, y - 5}, black, 1);
    std::string label = r.scenario + (rollup ? "" : " (" + r.seeds + ")");
    if (label.size() > 44) label = label.substr(0, 43) + "~";
    cv::putText(img, rollup ? "= " + label : label, {8, y + 19}, font, 0.42, black, 1, cv::LINE_AA);
    const int done = r.runs - r.failed_runs;
    if (done > 0) {
      const int w = static_cast<int>(std::lround(bar_w * std::clamp(r.in_view_mean, 0.0, 1.0)));
      cv::rectangle(img, cv::Rect(x0, y + 5, std::max(1, w), row_h - 10), colour(r.seeds), cv::FILLED);
      const int xm = x0 + static_cast<int>(std::lround(bar_w * std::clamp(r.in_view_min, 0.0, 1.0)));
      cv::line(img, {xm, y + 2}, {xm, y + row_h - 2}, black, 2);
      if (r.occlusions > 0) {
        const int w2 = static_cast<int>(std::lround(bar_w * static_cast<double>(r.reacquired) / r.occlusions));
        cv::rectangle(img, cv::Rect(x1, y + 5, std::max(1, w2), row_h - 10), colour(r.seeds), cv::FILLED);
      }
      cv::putText(img, r.occlusions > 0 ? std::to_string(r.reacquired) + "/" + std::to_string(r.occlusions) : std::string("no occlusions"),
                  {x1 + 4, y + 19}, font, 0.4, black, 1, cv::LINE_AA);
    }
    if (r.failed_runs > 0)
      cv::putText(img, std::to_string(r.failed_runs) + " failed", {x0 + 4, y + 19}, font, 0.4, cv::Scalar(0, 0, 200), 1,
                  cv::LINE_AA);
  }
  std::vector<uchar> buf;
  if (!cv::imencode(".png", img, buf)) return make_error(ErrorCode::kIoError, "suite plot: PNG encoding failed");
  return std::string(buf.begin(), buf.end());
}

}  // namespace skytrack::closed_loop
