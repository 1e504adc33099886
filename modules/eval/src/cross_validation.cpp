#include "skytrack/eval/cross_validation.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "skytrack/core/params.hpp"

namespace skytrack::eval {
namespace {

constexpr double kTieTolerance = 1e-9;  // AUC differences below this are ties (summation order noise)

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

// The fields of a line without its `#` comment.
std::vector<std::string> fields_of(const std::string& line) {
  std::string text = line.substr(0, line.find('#'));
  std::istringstream in(text);
  std::vector<std::string> out;
  for (std::string f; in >> f;) out.push_back(f);
  return out;
}

Result<std::vector<std::vector<std::string>>> read_lines(const std::string& path, std::vector<int>& line_numbers) {
  std::ifstream in(path);
  if (!in) return make_error(ErrorCode::kNotFound, path + ": cannot open the file");
  std::vector<std::vector<std::string>> out;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    auto f = fields_of(line);
    if (f.empty()) continue;
    out.push_back(std::move(f));
    line_numbers.push_back(n);
  }
  return out;
}

std::string scalar_label(const YAML::Node& n) { return n.Scalar(); }

// Sets params[a][b]... = value for key "a.b".
void set_nested(YAML::Node& params, const std::string& key, const YAML::Node& value) {
  const auto dot = key.find('.');
  if (dot == std::string::npos) {
    params[key] = value;
    return;
  }
  YAML::Node child = params[key.substr(0, dot)];
  if (!child.IsMap()) child = YAML::Node(YAML::NodeType::Map);
  set_nested(child, key.substr(dot + 1), value);
  params[key.substr(0, dot)] = child;
}

double mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

}  // namespace

// ---- groups and splits ------------------------------------------------------------------------

std::string default_group_of(const std::string& sequence_name) {
  const auto slash = sequence_name.find('/');
  return slash == std::string::npos ? sequence_name : sequence_name.substr(0, slash);
}

Result<SequenceGroups> load_groups_file(const std::string& path) {
  std::vector<int> lines;
  auto rows = read_lines(path, lines);
  if (!rows) return rows.error();
  SequenceGroups groups;
  for (std::size_t i = 0; i < rows->size(); ++i) {
    const auto& f = (*rows)[i];
    const std::string where = path + ":" + std::to_string(lines[i]);
    if (f.size() != 2)
      return make_error(ErrorCode::kParseError,
                        where + ": expected `<group> <sequence>`, got " + std::to_string(f.size()) + " field(s)");
    if (groups.count(f[1])) return make_error(ErrorCode::kParseError, where + ": sequence '" + f[1] + "' is already in group '" + groups[f[1]] + "'");
    groups[f[1]] = f[0];
  }
  if (groups.empty()) return make_error(ErrorCode::kParseError, path + ": no `<group> <sequence>` line");
  return groups;
}

Result<std::vector<std::string>> load_split_file(const std::string& path) {
  std::vector<int> lines;
  auto rows = read_lines(path, lines);
  if (!rows) return rows.error();
  std::vector<std::string> names;
  for (std::size_t i = 0; i < rows->size(); ++i) {
    const auto& f = (*rows)[i];
    const std::string where = path + ":" + std::to_string(lines[i]);
    if (f.size() != 1) return make_error(ErrorCode::kParseError, where + ": expected one sequence name, got " + std::to_string(f.size()) + " fields");
    if (std::find(names.begin(), names.end(), f[0]) != names.end())
      return make_error(ErrorCode::kParseError, where + ": sequence '" + f[0] + "' is listed twice");
    names.push_back(f[0]);
  }
  if (names.empty()) return make_error(ErrorCode::kParseError, path + ": names no sequence");
  return names;
}

Status check_names_known(const std::vector<std::string>& names, const std::vector<std::string>& known, const std::string& what) {
  std::string unknown;
  for (const auto& n : names)
    if (std::find(known.begin(), known.end(), n) == known.end()) unknown += (unknown.empty() ? "'" : ", '") + n + "'";
  if (unknown.empty()) return {};
  return make_error(ErrorCode::kNotFound, what + ": no such sequence under the dataset: " + unknown +
                                              " (names are paths under --dataset, e.g. " +
                                              (known.empty() ? std::string("uav123_10fps/person9") : known.front()) + ")");
}

Result<std::vector<Fold>> make_folds(const std::vector<std::string>& sequence_names, const std::vector<int>& cv_sequences,
                                     const SequenceGroups& groups) {
  std::map<std::string, std::vector<int>> by_group;
  for (int s : cv_sequences) {
    const auto& name = sequence_names[static_cast<std::size_t>(s)];
    const auto it = groups.find(name);
    if (it == groups.end()) return make_error(ErrorCode::kInvalidArgument, "sequence '" + name + "' is in no group");
    by_group[it->second].push_back(s);
  }
  if (by_group.size() < 2)
    return make_error(ErrorCode::kInvalidArgument, "cross-validation needs at least two sequence groups, found " +
                                                       std::to_string(by_group.size()) +
                                                       (by_group.empty() ? std::string() : " ('" + by_group.begin()->first + "')"));
  std::vector<Fold> folds;
  for (const auto& [group, members] : by_group) {
    Fold f;
    f.group = group;
    f.held_out = members;
    for (int s : cv_sequences)
      if (std::find(members.begin(), members.end(), s) == members.end()) f.training.push_back(s);
    folds.push_back(std::move(f));
  }
  return folds;
}

// ---- grids ------------------------------------------------------------------------------------

std::vector<GridPoint> expand_grid(const std::vector<GridAxis>& axes) {
  std::vector<GridPoint> out;
  std::size_t total = 1;
  for (const auto& a : axes) total *= a.values.size();
  if (axes.empty()) total = 0;
  for (std::size_t k = 0; k < total; ++k) {
    GridPoint p;
    p.params = YAML::Node(YAML::NodeType::Map);
    // Mixed radix, the last axis fastest.
    std::vector<std::size_t> idx(axes.size());
    std::size_t rest = k;
    for (std::size_t a = axes.size(); a-- > 0;) {
      idx[a] = rest % axes[a].values.size();
      rest /= axes[a].values.size();
    }
    for (std::size_t a = 0; a < axes.size(); ++a) {
      set_nested(p.params, axes[a].key, YAML::Clone(axes[a].values[idx[a]]));
      p.label += (a ? "," : "") + axes[a].key + "=" + axes[a].labels[idx[a]];
    }
    out.push_back(std::move(p));
  }
  return out;
}

Result<ParameterGrid> load_grid_file(const std::string& path, const vision::TrackerRegistry& registry) {
  auto root = load_yaml_file(path);
  if (!root) return root.error();
  const auto fail = [&](const std::string& m) { return make_error(ErrorCode::kParseError, path + ": " + m); };
  if (!root->IsMap()) return fail("expected a map with `tracker` and `params`");
  for (const auto& kv : *root) {
    const auto k = kv.first.as<std::string>();
    if (k != "tracker" && k != "params" && k != "description")
      return fail("unknown key '" + k + "' (known keys: tracker, params, description)");
  }
  ParameterGrid grid;
  grid.file = path;
  const YAML::Node tracker = (*root)["tracker"];
  if (!tracker || !tracker.IsScalar() || tracker.Scalar().empty()) return fail("key 'tracker': expected a tracker name");
  grid.tracker = tracker.Scalar();
  if (!registry.contains(grid.tracker)) {
    std::string known;
    for (const auto& n : registry.names()) known += (known.empty() ? "" : ", ") + n;
    return fail("key 'tracker': unknown tracker '" + grid.tracker + "' (known trackers: " + known + ")");
  }
  const YAML::Node params = (*root)["params"];
  if (!params || !params.IsMap() || params.size() == 0)
    return fail("key 'params': expected a map of parameter -> list of values");
  for (const auto& kv : params) {
    GridAxis axis;
    axis.key = kv.first.as<std::string>();
    const std::string where = "key 'params." + axis.key + "'";
    if (axis.key.empty() || axis.key.front() == '.' || axis.key.back() == '.' || axis.key.find("..") != std::string::npos)
      return fail(where + ": not a parameter name");
    if (!kv.second.IsSequence() || kv.second.size() == 0) return fail(where + ": expected a non-empty list of values, e.g. [1.0, 1.5]");
    for (const auto& v : kv.second) {
      if (!v.IsScalar()) return fail(where + ": every value must be a scalar (number, true/false)");
      if (std::find(axis.labels.begin(), axis.labels.end(), v.Scalar()) != axis.labels.end())
        return fail(where + ": value " + v.Scalar() + " is listed twice");
      axis.values.push_back(v);
      axis.labels.push_back(scalar_label(v));
    }
    for (const auto& other : grid.axes)
      if (other.key == axis.key) return fail(where + ": given twice");
    grid.axes.push_back(std::move(axis));
  }
  grid.points = expand_grid(grid.axes);
  constexpr std::size_t kMaxPoints = 10000;
  if (grid.points.size() > kMaxPoints)
    return fail("the grid has " + std::to_string(grid.points.size()) + " points (at most " + std::to_string(kMaxPoints) + ")");
  for (const auto& p : grid.points) {
    auto created = registry.create(grid.tracker, p.params);
    if (!created) return fail("point {" + p.label + "}: " + grid.tracker + " rejects it: " + created.error().message);
  }
  return grid;
}

// ---- table and selection ----------------------------------------------------------------------

std::string Config::key() const {
  if (!params || params.IsNull() || (params.IsMap() && params.size() == 0)) return tracker + "|";
  // Canonical: keys sorted at every level (YAML maps keep insertion order).
  std::function<std::string(const YAML::Node&)> canon = [&](const YAML::Node& n) -> std::string {
    if (n.IsMap()) {
      std::map<std::string, YAML::Node> sorted;
      for (const auto& kv : n) sorted[kv.first.as<std::string>()] = kv.second;
      std::string s = "{";
      for (const auto& [k, v] : sorted) s += k + ":" + canon(v) + ";";
      return s + "}";
    }
    if (n.IsScalar()) return n.Scalar();
    std::string s = "[";
    for (const auto& v : n) s += canon(v) + ",";
    return s + "]";
  };
  return tracker + "|" + canon(params);
}

std::optional<double> mean_auc(const ScoreTable& table, int config, const std::vector<int>& sequences) {
  std::vector<double> v;
  for (int s : sequences) {
    const auto& sc = table.scores[static_cast<std::size_t>(config)][static_cast<std::size_t>(s)];
    if (sc) v.push_back(sc->auc);
  }
  if (v.empty()) return std::nullopt;
  return mean(v);
}

Result<Selection> select_best(const ScoreTable& table, const std::vector<int>& candidates, const std::vector<int>& training) {
  Selection best;
  for (int c : candidates) {
    const auto m = mean_auc(table, c, training);
    if (!m) continue;
    if (best.config < 0 || *m > best.training_auc + kTieTolerance) best = Selection{c, *m};
  }
  if (best.config < 0) return make_error(ErrorCode::kFailedPrecondition, "no candidate has a score on the training sequences");
  return best;
}

Result<CvTables> cross_validate(const ScoreTable& table, const SequenceGroups& groups, const std::vector<int>& holdout,
                                const std::vector<std::pair<int, std::vector<int>>>& candidates_per_tracker) {
  CvTables out;
  out.holdout = holdout;
  for (int s = 0; s < static_cast<int>(table.sequences.size()); ++s)
    if (std::find(holdout.begin(), holdout.end(), s) == holdout.end()) out.cv_sequences.push_back(s);
  auto folds = make_folds(table.sequences, out.cv_sequences, groups);
  if (!folds) return folds.error();
  out.folds = *folds;
  for (const auto& [grid, candidates] : candidates_per_tracker) {
    TrackerCv t;
    t.tracker = table.configs[static_cast<std::size_t>(candidates.front())].tracker;
    t.grid = grid;
    t.configs = candidates;
    std::vector<double> per_sequence, per_fold;
    for (const auto& fold : out.folds) {
      FoldOutcome fo;
      fo.group = fold.group;
      for (int s : fold.held_out) fo.held_out.push_back(table.sequences[static_cast<std::size_t>(s)]);
      // Chosen on the training groups only: the held-out group's scores are never read here.
      auto sel = select_best(table, candidates, fold.training);
      if (sel) {
        fo.chosen = sel->config;
        fo.training_auc = sel->training_auc;
        fo.held_out_auc = mean_auc(table, fo.chosen, fold.held_out);
        if (fo.held_out_auc) per_fold.push_back(*fo.held_out_auc);
        for (int s : fold.held_out)
          if (const auto& sc = table.scores[static_cast<std::size_t>(fo.chosen)][static_cast<std::size_t>(s)]) per_sequence.push_back(sc->auc);
      }
      t.folds.push_back(std::move(fo));
    }
    if (!per_sequence.empty()) t.cv_auc_sequences = mean(per_sequence);
    if (!per_fold.empty()) t.cv_auc_folds = mean(per_fold);
    if (auto all = select_best(table, candidates, out.cv_sequences)) {
      t.all_chosen = all->config;
      t.all_auc = all->training_auc;
      if (!holdout.empty()) t.holdout_auc = mean_auc(table, t.all_chosen, holdout);
    }
    out.trackers.push_back(std::move(t));
  }
  return out;
}

// ---- running ----------------------------------------------------------------------------------

namespace {

std::string cache_key(const Config& c, const std::string& sequence, const CvOptions& o) {
  return c.key() + "|" + sequence + "|max_frames=" + std::to_string(o.max_frames) + "|fps=" + std::to_string(o.fps) +
         "|lost_box=" + (o.lost_box == LostBoxPolicy::kKeep ? "keep" : "empty");
}

nlohmann::json score_json(const SequenceScore& s) {
  nlohmann::json j;
  j["auc"] = s.auc;
  j["precision_20px"] = s.precision_20px;
  j["state_accuracy"] = s.state_accuracy;
  j["confident_wrong_fraction"] = s.confident_wrong_fraction ? nlohmann::json(*s.confident_wrong_fraction) : nlohmann::json(nullptr);
  j["frames"] = s.frames;
  j["tracker_error"] = s.tracker_error;
  return j;
}

SequenceScore score_from_json(const nlohmann::json& j) {
  SequenceScore s;
  s.auc = j.at("auc").get<double>();
  s.precision_20px = j.at("precision_20px").get<double>();
  s.state_accuracy = j.at("state_accuracy").get<double>();
  if (!j.at("confident_wrong_fraction").is_null()) s.confident_wrong_fraction = j.at("confident_wrong_fraction").get<double>();
  s.frames = j.at("frames").get<int>();
  s.tracker_error = j.at("tracker_error").get<bool>();
  return s;
}

Result<std::map<std::string, SequenceScore>> read_cache(const std::string& path) {
  std::map<std::string, SequenceScore> out;
  std::ifstream in(path);
  if (!in) return out;  // no cache yet
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (trim(line).empty()) continue;
    try {
      const auto j = nlohmann::json::parse(line);
      out[j.at("key").get<std::string>()] = score_from_json(j.at("score"));
    } catch (const std::exception& e) {
      // A run killed mid-line leaves a partial last line: ignore it, it is evaluated again.
      if (in.peek() == EOF) break;
      return make_error(ErrorCode::kParseError, path + ":" + std::to_string(n) + ": not a cache line (" + e.what() + ")");
    }
  }
  return out;
}

}  // namespace

Result<CvRun> run_cross_validation(const vision::TrackerRegistry& registry, const std::string& dataset_dir, const CvOptions& options,
                                   const CvProgressCallback& progress) {
  if (options.max_frames < 0) return make_error(ErrorCode::kInvalidArgument, "max_frames must be >= 0");
  if (options.trackers.empty() && options.grids.empty())
    return make_error(ErrorCode::kInvalidArgument, "cross-validation needs a grid or at least one tracker");
  std::vector<std::string> untuned;
  if (!options.trackers.empty()) {
    auto t = resolve_trackers(registry, options.trackers);
    if (!t) return t.error();
    untuned = *t;
  }
  auto discovery = discover_sequences(dataset_dir);
  if (!discovery) return discovery.error();
  std::vector<std::string> all_names;
  for (const auto& s : discovery->sequences) all_names.push_back(s.name);
  if (auto st = check_names_known(options.holdout, all_names, "--exclude-split " + options.holdout_file); !st) return st.error();

  CvRun run;
  run.dataset = dataset_dir;
  run.options = options;
  const auto keep = [&](const std::string& name) {
    return options.sequence_filters.empty() ||
           std::any_of(options.sequence_filters.begin(), options.sequence_filters.end(),
                       [&](const std::string& f) { return name.find(f) != std::string::npos; });
  };
  std::vector<const SequenceSpec*> specs;
  for (const auto& s : discovery->sequences)
    if (keep(s.name)) specs.push_back(&s);
  for (const auto& p : discovery->problems)
    if (keep(p.name)) run.warnings.push_back("sequence " + p.name + " skipped: " + p.message);
  if (specs.empty()) return make_error(ErrorCode::kNotFound, dataset_dir + ": no sequence left after --sequences");
  for (const auto* s : specs) run.table.sequences.push_back(s->name);

  // Groups: from the file (checked against the discovered names) or the dataset folder.
  SequenceGroups groups;
  if (options.groups) {
    std::vector<std::string> named;
    for (const auto& [seq, g] : *options.groups) named.push_back(seq);
    if (auto st = check_names_known(named, all_names, "--cv-groups " + options.groups_file); !st) return st.error();
    groups = *options.groups;
  } else {
    for (const auto& n : run.table.sequences) groups[n] = default_group_of(n);
  }
  std::vector<int> holdout;
  for (int s = 0; s < static_cast<int>(run.table.sequences.size()); ++s) {
    const auto& n = run.table.sequences[static_cast<std::size_t>(s)];
    const bool held = std::find(options.holdout.begin(), options.holdout.end(), n) != options.holdout.end();
    if (held) holdout.push_back(s);
    else if (!groups.count(n))
      return make_error(ErrorCode::kInvalidArgument, "--cv-groups " + options.groups_file + ": sequence '" + n +
                                                         "' is in no group (add a `<group> " + n + "` line, or leave it out with --sequences)");
    run.groups_of.push_back(held ? "" : groups[n]);
  }
  {
    std::vector<int> cv;
    for (int s = 0; s < static_cast<int>(run.table.sequences.size()); ++s)
      if (std::find(holdout.begin(), holdout.end(), s) == holdout.end()) cv.push_back(s);
    if (auto f = make_folds(run.table.sequences, cv, groups); !f) return f.error();
  }

  // Configs: untuned trackers, then each grid's points; identical keys are run once.
  std::vector<std::pair<int, std::vector<int>>> candidates;
  std::map<std::string, int> by_key;
  const auto add_config = [&](Config c) {
    const auto k = c.key();
    if (auto it = by_key.find(k); it != by_key.end()) return it->second;
    const int idx = static_cast<int>(run.table.configs.size());
    by_key[k] = idx;
    run.table.configs.push_back(std::move(c));
    return idx;
  };
  for (const auto& t : untuned) candidates.push_back({-1, {add_config(Config{t, -1, -1, "defaults", YAML::Node()})}});
  for (int g = 0; g < static_cast<int>(options.grids.size()); ++g) {
    const auto& grid = options.grids[static_cast<std::size_t>(g)];
    std::vector<int> c;
    for (int p = 0; p < static_cast<int>(grid.points.size()); ++p)
      c.push_back(add_config(Config{grid.tracker, g, p, grid.points[static_cast<std::size_t>(p)].label,
                                    grid.points[static_cast<std::size_t>(p)].params}));
    if (c.empty()) return make_error(ErrorCode::kInvalidArgument, grid.file + ": the grid has no point");
    candidates.push_back({g, c});
  }
  const int n_configs = static_cast<int>(run.table.configs.size());
  const int n_seq = static_cast<int>(run.table.sequences.size());
  run.table.scores.assign(static_cast<std::size_t>(n_configs), std::vector<std::optional<SequenceScore>>(static_cast<std::size_t>(n_seq)));
  run.sequence_errors.assign(static_cast<std::size_t>(n_seq), std::nullopt);

  std::map<std::string, SequenceScore> cache;
  std::ofstream cache_out;
  if (!options.cache_file.empty()) {
    auto c = read_cache(options.cache_file);
    if (!c) return c.error();
    cache = std::move(*c);
    cache_out.open(options.cache_file, std::ios::app);
    if (!cache_out) return make_error(ErrorCode::kIoError, options.cache_file + ": cannot open the cache file for writing");
  }

  int done = 0;
  const int total = n_configs * n_seq;
  std::mutex mu;  // progress, cache file, counters
  for (int s = 0; s < n_seq; ++s) {
    const SequenceSpec& spec = *specs[static_cast<std::size_t>(s)];
    CvProgress base;
    base.sequence_index = s;
    base.sequence_count = n_seq;
    base.sequence = spec.name;
    base.total = total;
    // What still needs running on this sequence.
    std::vector<int> uncached;
    for (int c = 0; c < n_configs; ++c) {
      const auto it = cache.find(cache_key(run.table.configs[static_cast<std::size_t>(c)], spec.name, options));
      if (it != cache.end()) {
        run.table.scores[static_cast<std::size_t>(c)][static_cast<std::size_t>(s)] = it->second;
        ++run.cached;
        ++done;
        if (progress) {
          CvProgress p = base;
          p.done = done;
          p.config = &run.table.configs[static_cast<std::size_t>(c)];
          p.score = it->second;
          p.cached = true;
          progress(p);
        }
      } else {
        uncached.push_back(c);
      }
    }
    if (uncached.empty()) continue;
    auto loaded = load_sequence(spec, options.max_frames);
    std::optional<std::string> error;
    int init_frame = -1;
    if (!loaded) {
      error = loaded.error().message;
    } else {
      const auto& gt = loaded->gt.boxes;
      const auto first = std::find_if(gt.begin(), gt.end(), [](const MaybeBox& b) { return b.has_value(); });
      if (first == gt.end()) error = loaded->gt.file + ": no frame has a ground-truth box to initialise the trackers on";
      else init_frame = static_cast<int>(first - gt.begin());
    }
    if (error) {
      run.sequence_errors[static_cast<std::size_t>(s)] = error;
      done += static_cast<int>(uncached.size());
      if (progress) {
        CvProgress p = base;
        p.done = done;
        p.message = *error;
        progress(p);
      }
      continue;
    }
    if (progress) {
      CvProgress p = base;
      p.done = done;
      p.frames = static_cast<int>(loaded->frames.size());
      progress(p);
    }
    std::atomic<std::size_t> next{0};
    const auto worker = [&] {
      for (std::size_t k = next++; k < uncached.size(); k = next++) {
        const int c = uncached[k];
        const Config& cfg = run.table.configs[static_cast<std::size_t>(c)];
        const TrackerRun tr = run_tracker(registry, cfg.tracker, cfg.params, *loaded, init_frame, options.lost_box, options.fps);
        SequenceScore sc;
        sc.auc = tr.metrics.auc;
        sc.precision_20px = tr.metrics.precision_20px;
        sc.state_accuracy = tr.metrics.state_accuracy;
        sc.confident_wrong_fraction = tr.metrics.confident_wrong_fraction;
        sc.frames = tr.metrics.frames;
        sc.tracker_error = tr.error.has_value();
        std::lock_guard<std::mutex> lock(mu);
        run.table.scores[static_cast<std::size_t>(c)][static_cast<std::size_t>(s)] = sc;
        ++run.evaluated;
        ++done;
        if (tr.error) run.warnings.push_back(cfg.tracker + " {" + cfg.label + "} on " + spec.name + ": " + *tr.error);
        if (cache_out.is_open()) {
          nlohmann::json j;
          j["key"] = cache_key(cfg, spec.name, options);
          j["score"] = score_json(sc);
          cache_out << j.dump() << "\n" << std::flush;
        }
        if (progress) {
          CvProgress p = base;
          p.done = done;
          p.frames = static_cast<int>(loaded->frames.size());
          p.config = &cfg;
          p.score = sc;
          progress(p);
        }
      }
    };
    const int jobs = std::clamp(options.jobs, 1, static_cast<int>(uncached.size()));
    std::vector<std::thread> pool;
    for (int j = 1; j < jobs; ++j) pool.emplace_back(worker);
    worker();
    for (auto& t : pool) t.join();
  }
  if (cache_out.is_open() && !cache_out) return make_error(ErrorCode::kIoError, options.cache_file + ": cannot write the cache file");

  auto cv = cross_validate(run.table, groups, holdout, candidates);
  if (!cv) return cv.error();
  run.cv = std::move(*cv);
  return run;
}

}  // namespace skytrack::eval
