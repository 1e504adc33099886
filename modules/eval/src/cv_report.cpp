// The cross-validation report of `skytrack bench --cv`: cv.md, cv.json, cv.csv, cv_scores.csv, cv.png.
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "skytrack/eval/cross_validation.hpp"
#include "skytrack/io/atomic_file.hpp"
#include "skytrack/io/script.hpp"

namespace fs = std::filesystem;

namespace skytrack::eval {
namespace {

std::string f3(const std::optional<double>& v) { return v ? fmt::format("{:.3f}", *v) : std::string("-"); }
std::string f3(double v) { return fmt::format("{:.3f}", v); }

nlohmann::json opt_json(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string join(const std::vector<std::string>& v, const char* sep) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : sep) + s;
  return out;
}

const Config& config_of(const CvRun& run, int c) { return run.table.configs[static_cast<std::size_t>(c)]; }

std::string tracker_title(const CvRun& run, const TrackerCv& t) {
  if (t.grid < 0) return "`" + t.tracker + "` (defaults, untuned here)";
  return "`" + t.tracker + "` tuned on " + std::to_string(t.configs.size()) + " points (" +
         fs::path(run.options.grids[static_cast<std::size_t>(t.grid)].file).filename().string() + ")";
}

constexpr const char* kCriterion =
    "For each fold, every grid point is scored on the training groups (all CV sequences outside the held-out "
    "group) and the point with the highest mean success AUC over those sequences is chosen (each sequence weighs "
    "the same); ties within 1e-9 go to the point that comes first in the grid (the cartesian product in the file's "
    "key order, first key slowest, values in the file's order). Only the chosen point is then scored on the "
    "held-out group. *Cross-validated* AUC: every CV sequence scored by the point chosen without its group, mean "
    "over sequences (comparable with `skytrack bench`'s mean over sequences); the mean over folds weighs each group "
    "the same. *Tuned on everything*: the point chosen on all CV sequences, scored on those same sequences "
    "(in-sample, what a table tuned on its own test data reports).";

constexpr const char* kUntunedNote =
    "Trackers without a grid run at their defaults in every fold: their per-fold AUC is held-out only if their "
    "defaults were not chosen on that data. The project's KCF defaults (`kcf`, `kcf-*`, `tinydrone-kcf`) were "
    "tuned on all 15 sequences of `../shared/datasets` (docs/TUNING.md), so on those sequences their figures, and "
    "a grid tracker's parameters outside its grid, are in-sample; OpenCV's trackers and `tinydrone` (seed 004's "
    "published parameters) were not tuned here.";

std::string markdown(const CvRun& run, const CvReportContext& ctx, bool plotted, const std::vector<std::string>& plot_warnings) {
  const auto& cv = run.cv;
  std::string md = "# skytrack bench: cross-validation\n\n";
  md += "- Command: `" + ctx.command + "`\n";
  md += "- Generated: " + ctx.generated_utc + "\n";
  md += "- Machine: " + ctx.machine + "\n";
  md += "- Dataset: `" + run.dataset + "`, " + std::to_string(run.table.sequences.size()) + " sequences";
  if (run.options.max_frames > 0) md += fmt::format(", first {} frames each", run.options.max_frames);
  md += "\n";
  md += "- Groups: " + (run.options.groups ? "`" + run.options.groups_file + "`" : std::string("the dataset folder (leave-one-dataset-out)")) +
        "; " + std::to_string(cv.folds.size()) + " folds over " + std::to_string(cv.cv_sequences.size()) + " sequences\n";
  if (!cv.holdout.empty()) {
    std::vector<std::string> names;
    for (int s : cv.holdout) names.push_back(run.table.sequences[static_cast<std::size_t>(s)]);
    md += "- Held-out split (never in a fold or a selection): `" + run.options.holdout_file + "`: " + join(names, ", ") + "\n";
  }
  md += fmt::format("- Runs: {} (sequence, configuration) pairs evaluated now, {} taken from the cache\n", run.evaluated, run.cached);
  md += "\n## Selection\n\n" + std::string(kCriterion) + "\n\n" + kUntunedNote + "\n\n";

  md += "## Overall\n\n";
  md += "| tracker | tuned on everything: AUC (in-sample) | its parameters | cross-validated AUC (mean over sequences) | "
        "cross-validated AUC (mean over folds) | in-sample - cross-validated |";
  if (!cv.holdout.empty()) md += " held-out split AUC |";
  md += "\n| --- | ---: | --- | ---: | ---: | ---: |";
  if (!cv.holdout.empty()) md += " ---: |";
  md += "\n";
  for (const auto& t : cv.trackers) {
    const std::string params = t.all_chosen < 0 ? "-" : config_of(run, t.all_chosen).label;
    md += "| " + tracker_title(run, t) + " | " + f3(t.all_auc) + " | " + params + " | " + f3(t.cv_auc_sequences) + " | " +
          f3(t.cv_auc_folds) + " | " + (t.cv_auc_sequences ? fmt::format("{:+.3f}", std::abs(t.all_auc - *t.cv_auc_sequences) < 5e-4 ? 0.0 : t.all_auc - *t.cv_auc_sequences) : "-") + " |";
    if (!cv.holdout.empty()) md += " " + f3(t.holdout_auc) + " |";
    md += "\n";
  }

  md += "\n## Per fold\n\nTraining AUC: the chosen point's mean AUC on the training groups (tuned); held-out AUC: "
        "the same point on the held-out group.\n";
  for (const auto& t : cv.trackers) {
    md += "\n### " + tracker_title(run, t) + "\n\n";
    md += t.grid >= 0 ? "| held-out group | sequences | chosen parameters | training AUC (tuned) | held-out AUC |\n"
                      : "| held-out group | sequences | parameters | AUC on the other groups | AUC on this group |\n";
    md += "| --- | --- | --- | ---: | ---: |\n";
    for (const auto& f : t.folds)
      md += "| " + f.group + " | " + join(f.held_out, ", ") + " | " + (f.chosen < 0 ? "-" : config_of(run, f.chosen).label) + " | " +
            f3(f.training_auc) + " | " + f3(f.held_out_auc) + " |\n";
  }

  // Every grid point's mean over all CV sequences: how flat the surface is.
  for (const auto& t : cv.trackers) {
    if (t.grid < 0) continue;
    md += "\n### Grid of `" + t.tracker + "`: every point's mean AUC on all CV sequences (in-sample)\n\n";
    md += "| point | mean AUC | chosen in folds |\n| --- | ---: | ---: |\n";
    for (int c : t.configs) {
      int chosen = 0;
      for (const auto& f : t.folds) chosen += f.chosen == c ? 1 : 0;
      md += "| " + config_of(run, c).label + (c == t.all_chosen ? " (best)" : "") + " | " + f3(mean_auc(run.table, c, cv.cv_sequences)) +
            " | " + std::to_string(chosen) + " |\n";
    }
  }

  md += "\nPer-sequence scores of every configuration: `cv_scores.csv`; per fold: `cv.csv`; all of it: `cv.json`.\n";
  if (plotted) md += "\n![training and held-out AUC per fold](cv.png)\n";
  for (const auto& w : plot_warnings) md += "\nPlot not drawn: " + w + "\n";
  bool failed = false;
  for (std::size_t s = 0; s < run.sequence_errors.size(); ++s)
    if (run.sequence_errors[s]) {
      if (!failed) md += "\n## Failures\n\n";
      failed = true;
      md += "- " + run.table.sequences[s] + ": " + *run.sequence_errors[s] + "\n";
    }
  if (!run.warnings.empty()) {
    md += "\n## Warnings\n\n";
    for (const auto& w : run.warnings) md += "- " + w + "\n";
  }
  return md;
}

nlohmann::json config_json(const Config& c) {
  nlohmann::json j;
  j["tracker"] = c.tracker;
  j["label"] = c.label;
  j["grid"] = c.grid;
  j["point"] = c.point;
  j["params"] = c.params && c.params.size() ? YAML::Dump(c.params) : std::string();
  return j;
}

nlohmann::json build_json(const CvRun& run, const CvReportContext& ctx) {
  const auto& cv = run.cv;
  nlohmann::json j;
  j["command"] = ctx.command;
  j["generated_utc"] = ctx.generated_utc;
  j["machine"] = ctx.machine;
  j["dataset"] = run.dataset;
  j["criterion"] = kCriterion;
  j["untuned_note"] = kUntunedNote;
  j["groups_file"] = run.options.groups ? nlohmann::json(run.options.groups_file) : nlohmann::json(nullptr);
  j["holdout_file"] = run.options.holdout_file.empty() ? nlohmann::json(nullptr) : nlohmann::json(run.options.holdout_file);
  j["max_frames"] = run.options.max_frames;
  j["fps"] = run.options.fps;
  j["evaluated"] = run.evaluated;
  j["cached"] = run.cached;
  auto& seqs = j["sequences"] = nlohmann::json::array();
  for (std::size_t s = 0; s < run.table.sequences.size(); ++s) {
    nlohmann::json o;
    o["name"] = run.table.sequences[s];
    o["group"] = run.groups_of[s].empty() ? nlohmann::json(nullptr) : nlohmann::json(run.groups_of[s]);
    o["held_out_split"] = run.groups_of[s].empty();
    o["error"] = run.sequence_errors[s] ? nlohmann::json(*run.sequence_errors[s]) : nlohmann::json(nullptr);
    seqs.push_back(o);
  }
  auto& configs = j["configs"] = nlohmann::json::array();
  for (const auto& c : run.table.configs) configs.push_back(config_json(c));
  auto& trackers = j["trackers"] = nlohmann::json::array();
  for (const auto& t : cv.trackers) {
    nlohmann::json o;
    o["tracker"] = t.tracker;
    o["tuned"] = t.grid >= 0;
    o["grid_file"] = t.grid >= 0 ? nlohmann::json(run.options.grids[static_cast<std::size_t>(t.grid)].file) : nlohmann::json(nullptr);
    o["candidates"] = t.configs;
    o["all_chosen"] = t.all_chosen >= 0 ? nlohmann::json(config_of(run, t.all_chosen).label) : nlohmann::json(nullptr);
    o["all_auc"] = t.all_auc;
    o["cv_auc_sequences"] = opt_json(t.cv_auc_sequences);
    o["cv_auc_folds"] = opt_json(t.cv_auc_folds);
    o["holdout_auc"] = opt_json(t.holdout_auc);
    auto& folds = o["folds"] = nlohmann::json::array();
    for (const auto& f : t.folds) {
      nlohmann::json fo;
      fo["held_out_group"] = f.group;
      fo["held_out_sequences"] = f.held_out;
      fo["chosen"] = f.chosen >= 0 ? nlohmann::json(config_of(run, f.chosen).label) : nlohmann::json(nullptr);
      fo["training_auc"] = f.training_auc;
      fo["held_out_auc"] = opt_json(f.held_out_auc);
      folds.push_back(fo);
    }
    trackers.push_back(o);
  }
  auto& scores = j["scores"] = nlohmann::json::array();
  for (std::size_t c = 0; c < run.table.configs.size(); ++c) {
    nlohmann::json row = nlohmann::json::array();
    for (const auto& sc : run.table.scores[c]) row.push_back(sc ? nlohmann::json(sc->auc) : nlohmann::json(nullptr));
    scores.push_back(row);
  }
  return j;
}

std::string folds_csv(const CvRun& run) {
  std::string out = "tracker,tuned,held_out_group,held_out_sequences,chosen,training_auc,held_out_auc\n";
  for (const auto& t : run.cv.trackers)
    for (const auto& f : t.folds)
      out += csv_field(t.tracker) + "," + (t.grid >= 0 ? "1" : "0") + "," + csv_field(f.group) + "," + csv_field(join(f.held_out, ";")) + "," +
             csv_field(f.chosen < 0 ? "" : config_of(run, f.chosen).label) + "," + fmt::format("{:.6f}", f.training_auc) + "," +
             (f.held_out_auc ? fmt::format("{:.6f}", *f.held_out_auc) : "") + "\n";
  return out;
}

std::string scores_csv(const CvRun& run) {
  std::string out = "tracker,config,sequence,group,auc,precision_20px,state_accuracy,confident_wrong_fraction,frames,tracker_error\n";
  for (std::size_t c = 0; c < run.table.configs.size(); ++c) {
    const auto& cfg = run.table.configs[c];
    for (std::size_t s = 0; s < run.table.sequences.size(); ++s) {
      const auto& sc = run.table.scores[c][s];
      if (!sc) continue;
      out += csv_field(cfg.tracker) + "," + csv_field(cfg.label) + "," + csv_field(run.table.sequences[s]) + "," +
             csv_field(run.groups_of[s].empty() ? "(held-out split)" : run.groups_of[s]) + "," + fmt::format("{:.6f}", sc->auc) + "," +
             fmt::format("{:.6f}", sc->precision_20px) + "," + fmt::format("{:.6f}", sc->state_accuracy) + "," +
             (sc->confident_wrong_fraction ? fmt::format("{:.6f}", *sc->confident_wrong_fraction) : "") + "," + std::to_string(sc->frames) +
             "," + (sc->tracker_error ? "1" : "0") + "\n";
    }
  }
  return out;
}

nlohmann::json plot_json(const CvRun& run) {
  nlohmann::json j;
  j["title"] = "skytrack bench --cv: " + run.dataset;
  auto& folds = j["folds"] = nlohmann::json::array();
  for (const auto& f : run.cv.folds) folds.push_back(f.group);
  auto& trackers = j["trackers"] = nlohmann::json::array();
  for (const auto& t : run.cv.trackers) {
    nlohmann::json o;
    o["name"] = t.tracker + (t.grid >= 0 ? " (tuned)" : " (defaults)");
    o["tuned"] = t.grid >= 0;
    auto& tr = o["training_auc"] = nlohmann::json::array();
    auto& ho = o["held_out_auc"] = nlohmann::json::array();
    for (const auto& f : t.folds) {
      tr.push_back(f.chosen >= 0 ? nlohmann::json(f.training_auc) : nlohmann::json(nullptr));
      ho.push_back(opt_json(f.held_out_auc));
    }
    o["cv_auc"] = opt_json(t.cv_auc_sequences);
    o["all_auc"] = t.all_auc;
    trackers.push_back(o);
  }
  return j;
}

}  // namespace

Result<std::vector<std::string>> write_cv_report(const CvRun& run, const CvReportContext& ctx, const std::string& output_dir,
                                                 std::vector<std::string>& warnings) {
  std::vector<std::string> files;
  const fs::path dir(output_dir);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir, ec)) return make_error(ErrorCode::kIoError, output_dir + ": cannot create the output folder");
  const auto write = [&](const fs::path& p, const std::string& text) -> Status {
    if (auto s = io::write_file_atomic(p.string(), text); !s) return s;
    files.push_back(p.string());
    return {};
  };
  if (auto s = write(dir / "cv.json", build_json(run, ctx).dump(2) + "\n"); !s) return s.error();
  if (auto s = write(dir / "cv.csv", folds_csv(run)); !s) return s.error();
  if (auto s = write(dir / "cv_scores.csv", scores_csv(run)); !s) return s.error();
  const fs::path plot_in = dir / "cv_plot.json";
  if (auto s = write(plot_in, plot_json(run).dump(2) + "\n"); !s) return s.error();
  std::vector<std::string> plot_warnings;
  bool plotted = false;
  if (ctx.plot_script.empty()) {
    plot_warnings.push_back("no plot script (scripts/plot_cv.py) found");
  } else {
    fs::remove(dir / "cv.png", ec);
    const Status s = io::run_script(ctx.python, ctx.plot_script, {plot_in.string(), (dir / "cv.png").string()}, (dir / "plot.log").string());
    if (!s) plot_warnings.push_back(s.error().message);
    else if (!fs::is_regular_file(dir / "cv.png", ec)) plot_warnings.push_back("cv.png was not written by " + ctx.plot_script);
    else {
      plotted = true;
      files.push_back((dir / "cv.png").string());
    }
  }
  for (const auto& w : plot_warnings) warnings.push_back("plot: " + w);
  if (auto s = write(dir / "cv.md", markdown(run, ctx, plotted, plot_warnings)); !s) return s.error();
  return files;
}

}  // namespace skytrack::eval
