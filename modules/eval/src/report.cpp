#include "skytrack/eval/report.hpp"

#include "skytrack/io/atomic_file.hpp"
#include "skytrack/io/script.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <opencv2/core/version.hpp>

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <thread>


namespace fs = std::filesystem;
using nlohmann::json;

namespace skytrack::eval {
namespace {

// ---------- formatting ----------

std::string f3(double v) { return std::isfinite(v) ? fmt::format("{:.3f}", v) : std::string("-"); }
std::string f1(double v) { return std::isfinite(v) ? fmt::format("{:.1f}", v) : std::string("-"); }
std::string f2(double v) { return std::isfinite(v) ? fmt::format("{:.2f}", v) : std::string("-"); }
std::string pct(double v) { return fmt::format("{:.1f}%", 100.0 * v); }
std::string opt1(const std::optional<double>& v) { return v ? f1(*v) : std::string("-"); }
std::string opt2(const std::optional<double>& v) { return v ? f2(*v) : std::string("-"); }
json opt_json(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

// "12 (3.4%)" or "-" without statuses.
std::string confident_wrong_cell(const Metrics& m) {
  if (!m.confident_wrong_frames) return "-";
  return fmt::format("{} ({})", *m.confident_wrong_frames, pct(m.confident_wrong_fraction.value_or(0.0)));
}

// "3 (1 never), median 4 fr = 0.40 s"
std::string recovery_cell(const Metrics& m, double frame_rate_hz) {
  std::string out = fmt::format("{}", m.failures);
  if (m.unrecovered_failures > 0) out += fmt::format(" ({} never)", m.unrecovered_failures);
  if (m.median_recovery_frames)
    out += fmt::format(", median {} fr = {} s", f1(*m.median_recovery_frames),
                       opt2(frames_to_s(m.median_recovery_frames, frame_rate_hz)));
  return out;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += "\"\"";
    else if (c == '\n' || c == '\r') out += ' ';
    else out += c;
  }
  return out + "\"";
}

std::string csv_num(double v, int decimals = 6) {
  if (!std::isfinite(v)) return "";
  return fmt::format("{:.{}f}", v, decimals);
}

// Markdown table cell: no pipes or newlines.
std::string md(std::string s) {
  for (auto& c : s)
    if (c == '|' || c == '\n' || c == '\r') c = ' ';
  return s;
}

const char* policy_name(LostBoxPolicy p) { return p == LostBoxPolicy::kKeep ? "keep" : "empty"; }

// ---------- JSON ----------

json curves_json(const Metrics& m) {
  return json{{"success", m.success}, {"precision", m.precision}, {"norm_precision", m.norm_precision}};
}

json metrics_json(const Metrics& m, bool with_curves, double frame_rate_hz) {
  json j{{"frames", m.frames},
         {"gt_present_frames", m.gt_present_frames},
         {"predicted_frames", m.predicted_frames},
         {"success_auc", m.auc},
         {"precision_20px", m.precision_20px},
         {"norm_precision_0_2", m.norm_precision_0_2},
         {"mean_centre_error_px", m.mean_centre_error_px ? json(*m.mean_centre_error_px) : json(nullptr)},
         {"centre_error_frames", m.centre_error_frames},
         {"succeeded_frames", m.succeeded_frames},
         {"succeeded_fraction", m.succeeded_fraction},
         {"state_accuracy", m.state_accuracy},
         {"absent_frames_silent", m.absent_frames_silent},
         {"mean_iou", m.mean_iou},
         {"confident_wrong_frames", m.confident_wrong_frames ? json(*m.confident_wrong_frames) : json(nullptr)},
         {"confident_wrong_fraction", opt_json(m.confident_wrong_fraction)},
         {"failures", m.failures},
         {"recovered_failures", m.recovered_failures},
         {"unrecovered_failures", m.unrecovered_failures},
         {"mean_recovery_frames", opt_json(m.mean_recovery_frames)},
         {"median_recovery_frames", opt_json(m.median_recovery_frames)},
         {"mean_recovery_s", opt_json(frames_to_s(m.mean_recovery_frames, frame_rate_hz))},
         {"median_recovery_s", opt_json(frames_to_s(m.median_recovery_frames, frame_rate_hz))},
         {"recovery_frames", m.recovery_frames}};
  if (with_curves) j["curves"] = curves_json(m);
  return j;
}

json timing_json(const Timing& t) {
  return json{{"updates", t.updates},
              {"init_ms", t.init_ms},
              {"total_update_ms", t.total_update_ms},
              {"median_update_ms", t.median_update_ms},
              {"mean_update_ms", t.mean_update_ms},
              {"tracker_fps", t.tracker_fps},
              {"end_to_end_fps", t.end_to_end_fps}};
}

json absences_json(const std::vector<AbsenceEpisode>& episodes) {
  json out = json::array();
  for (const auto& e : episodes)
    out.push_back(json{{"first_frame", e.first_frame},
                       {"frames", e.frames},
                       {"silent_frames", e.silent_frames},
                       {"target_returns", e.target_returns},
                       {"reacquired_after", e.reacquired_after ? json(*e.reacquired_after) : json(nullptr)}});
  return out;
}

json thresholds_json() {
  json s = json::array(), p = json::array(), n = json::array();
  for (int i = 0; i < kSuccessThresholds; ++i) s.push_back(success_threshold(i));
  for (int i = 0; i < kPrecisionThresholds; ++i) p.push_back(precision_threshold_px(i));
  for (int i = 0; i < kNormPrecisionThresholds; ++i) n.push_back(norm_precision_threshold(i));
  return json{{"success_iou", s}, {"precision_px", p}, {"norm_precision", n}};
}

const char* kConventions =
    "One-pass evaluation (OPE): each tracker is initialised on the first frame with a ground-truth box and runs to the end; "
    "the initialisation frame counts with the ground-truth box (OTB/pysot). Success = share of frames with IoU > t at "
    "t = 0, 0.05, ..., 1, AUC = mean over the 21 thresholds; precision = share of frames with centre error <= 20 px; "
    "normalised precision = share with centre error / ground-truth size <= 0.2 (LaSOT/pysot). Frames with absent "
    "ground truth, and frames without a prediction, count as failures and stay in the denominator (UAV123 rule). "
    "Mean centre error is over frames with both a ground-truth box and a prediction (seed 004). Succeeded frames: "
    "IoU > 0.5 (seed 004). State accuracy (Anti-UAV, T-MM 2021): IoU on present frames (0 without prediction), 1 on "
    "absent frames when the tracker gives no prediction (the 2021 challenge's formula, no penalty term). Confident-wrong "
    "frames: target present, tracker status tracking, IoU < 0.1; fraction of the target-present frames. Failure: the "
    "target present and no box or IoU < 0.1, after the tracker had been on target (IoU >= 0.1); it ends at the first "
    "frame back on target (time to recover, frames and seconds at the report's frame rate) or never (open at the "
    "sequence end). Mean = equal weight per sequence (primary); pooled = all "
    "frames together. Tracker-only time = update() wall time (init excluded); end-to-end fps = frames / (decode + "
    "init + update time).";

json build_summary_json(const BenchResult& r, const ReportContext& ctx) {
  json j;
  j["tool"] = "skytrack bench";
  j["command"] = ctx.command;
  j["generated_utc"] = ctx.generated_utc;
  j["machine"] = ctx.machine;
  j["threads"] = ctx.threads;
  j["dataset"] = r.dataset;
  j["options"] = json{{"trackers", r.trackers},
                      {"sequence_filters", r.options.sequence_filters},
                      {"max_frames", r.options.max_frames},
                      {"lost_box", policy_name(r.options.lost_box)}};
  j["conventions"] = kConventions;
  j["frame_rate_hz"] = ctx.frame_rate_hz;
  j["thresholds"] = thresholds_json();
  j["sequences_evaluated"] = static_cast<int>(r.sequences.size()) - r.failed_sequences();
  j["sequences_failed"] = r.failed_sequences();
  json overall = json::array();
  for (const auto& s : r.overall)
    overall.push_back(json{{"tracker", s.tracker},
                           {"sequences", s.sequences},
                           {"errors", s.errors},
                           {"mean", metrics_json(s.mean, true, ctx.frame_rate_hz)},
                           {"pooled", metrics_json(s.pooled, true, ctx.frame_rate_hz)},
                           {"timing", timing_json(s.timing)}});
  j["overall"] = overall;
  json seqs = json::array();
  for (const auto& seq : r.sequences) {
    json js{{"name", seq.spec.name}, {"dir", seq.spec.dir}};
    if (seq.error) {
      js["error"] = *seq.error;
      seqs.push_back(js);
      continue;
    }
    js["frames"] = seq.frames;
    js["total_frames"] = seq.total_frames;
    js["width"] = seq.size.width;
    js["height"] = seq.size.height;
    js["frames_source"] = seq.spec.frames;
    js["gt_file"] = seq.gt.file;
    js["gt_format"] = seq.gt.format;
    js["gt_kind"] = to_string(seq.spec.format);
    js["absent_frames"] = seq.gt.absent_frames();
    js["init_frame"] = seq.init_frame;
    js["decode_ms"] = seq.decode_ms;
    js["notes"] = seq.gt.notes;
    json runs = json::array();
    for (const auto& run : seq.runs) {
      json jr{{"tracker", run.tracker},
              {"metrics", metrics_json(run.metrics, true, ctx.frame_rate_hz)},
              {"timing", timing_json(run.timing)},
              {"lost_frames", run.lost_frames},
              {"uncertain_frames", run.uncertain_frames},
              {"absences", absences_json(run.absences)},
              {"error", run.error ? json(*run.error) : json(nullptr)}};
      runs.push_back(jr);
    }
    js["runs"] = runs;
    seqs.push_back(js);
  }
  j["sequences"] = seqs;
  return j;
}

json build_curves_json(const BenchResult& r, double frame_rate_hz) {
  const int evaluated = static_cast<int>(r.sequences.size()) - r.failed_sequences();
  json j;
  j["title"] = fmt::format("{} ({} sequences)", fs::path(r.dataset).filename().string().empty() ? r.dataset
                                                                                                  : fs::path(r.dataset).filename().string(),
                           evaluated);
  j["thresholds"] = thresholds_json();
  json trackers = json::array();
  for (const auto& s : r.overall) {
    trackers.push_back(json{{"name", s.tracker},
                            {"success_auc", s.mean.auc},
                            {"precision_20px", s.mean.precision_20px},
                            {"norm_precision_0_2", s.mean.norm_precision_0_2},
                            {"confident_wrong_fraction", opt_json(s.mean.confident_wrong_fraction)},
                            {"failures", s.mean.failures},
                            {"recovered_failures", s.mean.recovered_failures},
                            {"unrecovered_failures", s.mean.unrecovered_failures},
                            {"median_recovery_s", opt_json(frames_to_s(s.mean.median_recovery_frames, frame_rate_hz))},
                            {"mean_recovery_s", opt_json(frames_to_s(s.mean.mean_recovery_frames, frame_rate_hz))},
                            {"success", s.mean.success},
                            {"precision", s.mean.precision},
                            {"norm_precision", s.mean.norm_precision}});
  }
  j["trackers"] = trackers;
  j["frame_rate_hz"] = frame_rate_hz;
  return j;
}

// ---------- CSV ----------

const char* kMetricHeader =
    "frames,gt_present_frames,predicted_frames,success_auc,precision_20px,norm_precision_0_2,mean_centre_error_px,"
    "centre_error_frames,succeeded_frames,succeeded_fraction,state_accuracy,absent_frames_silent,mean_iou,"
    "confident_wrong_frames,confident_wrong_fraction,failures,recovered_failures,unrecovered_failures,mean_recovery_frames,"
    "median_recovery_frames,mean_recovery_s,median_recovery_s";
constexpr std::size_t kMetricColumns = 22;  // fields in kMetricHeader
const char* kTimingHeader = "init_ms,median_update_ms,mean_update_ms,tracker_fps,end_to_end_fps";

std::string opt_csv(const std::optional<double>& v, int decimals = 6) { return v ? csv_num(*v, decimals) : std::string(); }

std::string metric_cells(const Metrics& m, double frame_rate_hz) {
  return fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}", m.frames, m.gt_present_frames, m.predicted_frames, csv_num(m.auc),
                     csv_num(m.precision_20px), csv_num(m.norm_precision_0_2),
                     m.mean_centre_error_px ? csv_num(*m.mean_centre_error_px, 3) : std::string(), m.centre_error_frames,
                     m.succeeded_frames, csv_num(m.succeeded_fraction), csv_num(m.state_accuracy), m.absent_frames_silent,
                     csv_num(m.mean_iou), m.confident_wrong_frames ? std::to_string(*m.confident_wrong_frames) : std::string(),
                     opt_csv(m.confident_wrong_fraction), m.failures, m.recovered_failures, m.unrecovered_failures,
                     opt_csv(m.mean_recovery_frames, 3), opt_csv(m.median_recovery_frames, 3),
                     opt_csv(frames_to_s(m.mean_recovery_frames, frame_rate_hz), 4),
                     opt_csv(frames_to_s(m.median_recovery_frames, frame_rate_hz), 4));
}

std::string timing_cells(const Timing& t) {
  return fmt::format("{},{},{},{},{}", csv_num(t.init_ms, 4), csv_num(t.median_update_ms, 4), csv_num(t.mean_update_ms, 4),
                     csv_num(t.tracker_fps, 2), csv_num(t.end_to_end_fps, 2));
}

std::string overall_csv(const BenchResult& r, double frame_rate_hz) {
  std::string out = std::string("tracker,aggregation,sequences,errors,") + kMetricHeader + "," + kTimingHeader + "\n";
  for (const auto& s : r.overall) {
    for (const auto& [agg, m] : {std::pair<const char*, const Metrics*>{"mean", &s.mean}, {"pooled", &s.pooled}}) {
      out += fmt::format("{},{},{},{},{},{}\n", csv_field(s.tracker), agg, s.sequences, s.errors, metric_cells(*m, frame_rate_hz), timing_cells(s.timing));
    }
  }
  return out;
}

std::string per_sequence_csv(const BenchResult& r, double frame_rate_hz) {
  std::string out = std::string("sequence,tracker,") + kMetricHeader +
                    ",lost_frames,uncertain_frames,decode_ms," + kTimingHeader + ",error\n";
  const std::size_t metric_cols = kMetricColumns, timing_cols = 5;
  for (const auto& seq : r.sequences) {
    for (std::size_t t = 0; t < r.trackers.size(); ++t) {
      if (seq.error) {
        out += csv_field(seq.spec.name) + "," + csv_field(r.trackers[t]) +
               std::string(metric_cols + 3 + timing_cols + 1, ',') +  // the cells before `error`, each closed by a comma
               csv_field("sequence failed: " + *seq.error) + "\n";
        continue;
      }
      const TrackerRun& run = seq.runs[t];
      out += fmt::format("{},{},{},{},{},{},{},{}\n", csv_field(seq.spec.name), csv_field(run.tracker), metric_cells(run.metrics, frame_rate_hz),
                         run.lost_frames, run.uncertain_frames, csv_num(seq.decode_ms, 3), timing_cells(run.timing),
                         run.error ? csv_field(*run.error) : std::string());
    }
  }
  return out;
}

std::string predictions_csv(const TrackerRun& run) {
  std::string out = "frame,x,y,w,h,confidence,status\n";
  for (std::size_t i = 0; i < run.frames.size(); ++i) {
    const auto& f = run.frames[i];
    const bool has_box = f.state != FrameState::kNotStarted && f.state != FrameState::kError;
    if (has_box)
      out += fmt::format("{},{:.3f},{:.3f},{:.3f},{:.3f},{:.4f},{}\n", i, f.box_px.x, f.box_px.y, f.box_px.width, f.box_px.height,
                         f.confidence, to_string(f.state));
    else
      out += fmt::format("{},,,,,{:.4f},{}\n", i, f.confidence, to_string(f.state));
  }
  return out;
}

// ---------- Markdown ----------

struct Column {
  std::string header;
  std::function<std::string(const TrackerRun&)> cell;
  std::function<double(const TrackerRun&)> value;  // for marking the best; empty = no marking
  bool higher_is_better = true;
};

std::string overall_table(const BenchResult& r, bool pooled, double frame_rate_hz) {
  std::vector<const TrackerSummary*> order;
  for (const auto& s : r.overall) order.push_back(&s);
  std::stable_sort(order.begin(), order.end(), [&](const TrackerSummary* a, const TrackerSummary* b) {
    return (pooled ? a->pooled.auc : a->mean.auc) > (pooled ? b->pooled.auc : b->mean.auc);
  });
  std::string out =
      "| Tracker | Success AUC | P@20px | Norm. P@0.2 | Mean CLE (px) | Succeeded frames (IoU>0.5) | State acc. | "
      "Confident-wrong frames | Failures, time to recover | Median ms | Mean ms | Tracker fps | End-to-end fps | Errors |\n"
      "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n";
  for (const auto* s : order) {
    const Metrics& m = pooled ? s->pooled : s->mean;
    out += fmt::format("| {} | {} | {} | {} | {} | {} ({}) | {} | {} | {} | {} | {} | {} | {} | {} |\n", md(s->tracker), f3(m.auc),
                       f3(m.precision_20px), f3(m.norm_precision_0_2), opt1(m.mean_centre_error_px), pct(m.succeeded_fraction),
                       m.succeeded_frames, f3(m.state_accuracy), confident_wrong_cell(m), recovery_cell(m, frame_rate_hz),
                       f2(s->timing.median_update_ms), f2(s->timing.mean_update_ms),
                       f1(s->timing.tracker_fps), f1(s->timing.end_to_end_fps), s->errors);
  }
  return out;
}

std::string per_sequence_table(const BenchResult& r, const std::string& title, const Column& col) {
  std::string out = "### ";  // built piecewise: GCC 12 warns falsely (-Wrestrict) on "a" + s + "b"
  out += title;
  out += "\n\n| Sequence |";
  for (const auto& t : r.trackers) {
    out += ' ';
    out += md(t);
    out += " |";
  }
  out += "\n| --- |";
  for (std::size_t i = 0; i < r.trackers.size(); ++i) out += " ---: |";
  out += "\n";
  for (const auto& seq : r.sequences) {
    if (seq.error) continue;
    out += "| " + md(seq.spec.name) + " |";
    double best = col.higher_is_better ? -INFINITY : INFINITY;
    if (col.value) {
      for (const auto& run : seq.runs) {
        const double v = col.value(run);
        if (std::isfinite(v)) best = col.higher_is_better ? std::max(best, v) : std::min(best, v);
      }
    }
    for (const auto& run : seq.runs) {
      std::string c = col.cell(run);
      if (run.error) c += " (error)";
      if (col.value && r.trackers.size() > 1 && std::isfinite(best) && col.value(run) == best) c = "**" + c + "**";
      out += " " + c + " |";
    }
    out += "\n";
  }
  return out + "\n";
}

// One row per target absence (from the ground truth), one column per tracker: how many absent frames
// it stayed silent on (reported lost), and after how many frames of the target's return it had it
// again (IoU > 0.3).
std::string absences_table(const BenchResult& r) {
  std::string rows;
  for (const auto& seq : r.sequences) {
    if (seq.error || seq.runs.empty()) continue;
    const auto& episodes = seq.runs.front().absences;
    for (std::size_t k = 0; k < episodes.size(); ++k) {
      const auto& e = episodes[k];
      rows += fmt::format("| {} | {}-{} ({}) |", md(seq.spec.name), e.first_frame, e.first_frame + e.frames - 1, e.frames);
      for (const auto& run : seq.runs) {
        if (k >= run.absences.size()) {
          rows += " - |";
          continue;
        }
        const auto& a = run.absences[k];
        std::string back = !a.target_returns           ? "target does not return"
                           : a.reacquired_after        ? fmt::format("back after {}", *a.reacquired_after)
                                                       : std::string("never back");
        rows += fmt::format(" silent {}/{}, {} |", a.silent_frames, a.frames, back);
      }
      rows += "\n";
    }
  }
  if (rows.empty()) return {};
  std::string out = "### Target absences\n\nFrames the target is absent (frame range, length); per tracker the absent frames it "
                    "gave no box on, and the frames after the target's return until IoU > 0.3.\n\n| Sequence | Absent frames |";
  for (const auto& t : r.trackers) {
    out += ' ';
    out += md(t);
    out += " |";
  }
  out += "\n| --- | --- |";
  for (std::size_t i = 0; i < r.trackers.size(); ++i) out += " --- |";
  return out + "\n" + rows + "\n";
}

std::string summary_markdown(const BenchResult& r, const ReportContext& ctx, const std::vector<std::string>& plot_files,
                             const std::vector<std::string>& plot_warnings) {
  const int failed = r.failed_sequences();
  const int evaluated = static_cast<int>(r.sequences.size()) - failed;
  int frames = 0;
  for (const auto& s : r.sequences) frames += s.frames;
  std::string out = "# skytrack bench\n\n";
  out += "- Command: `" + ctx.command + "`\n";
  if (!ctx.generated_utc.empty()) out += "- Generated: " + ctx.generated_utc + "\n";
  out += "- Machine: " + ctx.machine + "\n";
  out += fmt::format("- OpenCV threads: {}\n", ctx.threads);
  out += "- Dataset: `" + r.dataset + "`: " + std::to_string(evaluated) + " sequences evaluated (" + std::to_string(frames) +
         " frames), " + std::to_string(failed) + " failed\n";
  out += std::string("- Frames reported lost count as: ") +
         (r.options.lost_box == LostBoxPolicy::kKeep ? "the tracker's box (--lost-box keep)" : "no prediction (--lost-box empty)") + "\n";
  if (r.options.max_frames > 0) out += fmt::format("- Only the first {} frames of each sequence (--max-frames)\n", r.options.max_frames);
  out += "\n## Overall, mean over " + std::to_string(evaluated) + " sequences\n\n" + overall_table(r, false, ctx.frame_rate_hz);
  out += "\nSucceeded frames: mean share over sequences (total count). Timing columns: all frames of all sequences "
         "(median and mean update() time; tracker fps = updates / update time; end-to-end fps = frames / (decode + init + "
         "update time)). Confident-wrong frames: count (mean share of target-present frames over sequences; pooled: of all "
         "target-present frames); \"-\" where the tracker's per-frame status is unknown. Failures: count (never recovered), "
         "median time to recover over all recovered failures in frames and in seconds at " +
         fmt::format("{} Hz", ctx.frame_rate_hz) + ".\n";
  out += "\n## Overall, all frames pooled\n\n" + overall_table(r, true, ctx.frame_rate_hz);
  out += "\n## Plots\n\n";
  for (const auto& p : plot_files) out += "![" + p + "](" + p + ")\n";
  for (const auto& w : plot_warnings) out += "Plots not drawn: " + w + "\n";
  out += "\n## Conventions\n\n" + std::string(kConventions) + "\n";

  out += "\n## Sequences\n\n| Sequence | Frames | Size | Ground truth | Absent frames | Init frame | Decode ms | Notes |\n"
         "| --- | ---: | --- | --- | ---: | ---: | ---: | --- |\n";
  for (const auto& seq : r.sequences) {
    if (seq.error) continue;
    std::string notes;
    for (const auto& n : seq.gt.notes) notes += (notes.empty() ? "" : "; ") + n;
    const std::string frames_txt =
        seq.frames == seq.total_frames ? std::to_string(seq.frames) : fmt::format("{} of {}", seq.frames, seq.total_frames);
    out += fmt::format("| {} | {} | {}x{} | {}: {} | {} | {} | {} | {} |\n", md(seq.spec.name), frames_txt, seq.size.width,
                       seq.size.height, md(fs::path(seq.gt.file).filename().string()), md(seq.gt.format), seq.gt.absent_frames(),
                       seq.init_frame, f1(seq.decode_ms), md(notes));
  }

  out += "\n## Per sequence\n\n";
  out += per_sequence_table(r, "Success AUC", Column{"", [](const TrackerRun& t) { return f3(t.metrics.auc); },
                                                      [](const TrackerRun& t) { return t.metrics.auc; }, true});
  out += per_sequence_table(r, "Precision at 20 px", Column{"", [](const TrackerRun& t) { return f3(t.metrics.precision_20px); },
                                                             [](const TrackerRun& t) { return t.metrics.precision_20px; }, true});
  out += per_sequence_table(r, "Normalised precision at 0.2",
                            Column{"", [](const TrackerRun& t) { return f3(t.metrics.norm_precision_0_2); },
                                   [](const TrackerRun& t) { return t.metrics.norm_precision_0_2; }, true});
  out += per_sequence_table(r, "Mean centre error (px, frames with a prediction)",
                            Column{"",
                                   [](const TrackerRun& t) {
                                     return t.metrics.mean_centre_error_px
                                                ? fmt::format("{} ({})", f1(*t.metrics.mean_centre_error_px), t.metrics.centre_error_frames)
                                                : std::string("-");
                                   },
                                   {}, false});
  out += per_sequence_table(r, "Succeeded frames (IoU > 0.5)",
                            Column{"",
                                   [](const TrackerRun& t) {
                                     return fmt::format("{} ({})", t.metrics.succeeded_frames, pct(t.metrics.succeeded_fraction));
                                   },
                                   [](const TrackerRun& t) { return static_cast<double>(t.metrics.succeeded_frames); }, true});
  out += per_sequence_table(r, "State accuracy (Anti-UAV)", Column{"", [](const TrackerRun& t) { return f3(t.metrics.state_accuracy); },
                                                                    [](const TrackerRun& t) { return t.metrics.state_accuracy; }, true});
  out += per_sequence_table(r, "Confident-wrong frames (target present, status tracking, IoU < 0.1; share of present frames)",
                            Column{"", [](const TrackerRun& t) { return confident_wrong_cell(t.metrics); },
                                   [](const TrackerRun& t) { return t.metrics.confident_wrong_fraction.value_or(NAN); }, false});
  const double hz = ctx.frame_rate_hz;
  out += per_sequence_table(r, fmt::format("Failures (IoU < 0.1 after being on target) and time to recover at {} Hz", hz),
                            Column{"", [hz](const TrackerRun& t) { return recovery_cell(t.metrics, hz); }, {}, false});
  out += per_sequence_table(r, "Frames reported lost", Column{"", [](const TrackerRun& t) { return std::to_string(t.lost_frames); }, {}, true});
  out += per_sequence_table(r, "Median update time (ms)", Column{"", [](const TrackerRun& t) { return f2(t.timing.median_update_ms); },
                                                                  [](const TrackerRun& t) { return t.timing.median_update_ms; }, false});
  out += per_sequence_table(r, "End-to-end fps", Column{"", [](const TrackerRun& t) { return f1(t.timing.end_to_end_fps); }, {}, true});

  out += absences_table(r);

  std::string failures;
  for (const auto& seq : r.sequences)
    if (seq.error) failures += "- sequence `" + seq.spec.name + "`: " + md(*seq.error) + "\n";
  for (const auto& seq : r.sequences)
    for (const auto& run : seq.runs)
      if (run.error) failures += "- `" + run.tracker + "` on `" + seq.spec.name + "`: " + md(*run.error) + "\n";
  out += "## Failures\n\n" + (failures.empty() ? std::string("None.\n") : failures);
  out += "\nPer-frame predictions: `results/<tracker>/<sequence>.csv` (frame,x,y,w,h,confidence,status; status is init, "
         "tracking, uncertain, lost, not_started or error).\n";
  return out;
}

Status write_file(const fs::path& path, const std::string& text, std::vector<std::string>& written) {
  std::error_code ec;
  if (path.has_parent_path()) fs::create_directories(path.parent_path(), ec);
  if (ec) return make_error(ErrorCode::kIoError, path.parent_path().string() + ": cannot create folder: " + ec.message());
  if (auto st = io::write_file_atomic(path.string(), text); !st) return st;  // a kill leaves the old file or the new
  written.push_back(path.string());
  return {};
}

std::string read_first_line(const std::string& path, const std::string& key) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key, 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) {
        std::string v = line.substr(colon + 1);
        v.erase(0, v.find_first_not_of(" \t"));
        return v;
      }
    }
  }
  return {};
}

}  // namespace

void fill_confident_wrong(BenchResult& result) {
  const auto scores_of = [](const SequenceRun& seq, const TrackerRun& run) -> std::optional<std::vector<FrameScore>> {
    if (run.frames.size() != seq.gt.boxes.size() || run.predictions.size() != seq.gt.boxes.size()) return std::nullopt;
    const auto statuses = output_statuses(run.frames);
    return score_frames(seq.gt.boxes, run.predictions, statuses);
  };
  const auto copy_confident_wrong = [](const Metrics& from, Metrics& to) {
    to.confident_wrong_frames = from.confident_wrong_frames;
    to.confident_wrong_fraction = from.confident_wrong_fraction;
  };
  for (auto& seq : result.sequences) {
    if (seq.error) continue;
    for (auto& run : seq.runs) {
      if (run.metrics.confident_wrong_frames) continue;
      if (const auto scores = scores_of(seq, run)) copy_confident_wrong(summarise(*scores), run.metrics);
    }
  }
  for (std::size_t t = 0; t < result.overall.size(); ++t) {
    TrackerSummary& s = result.overall[t];
    if (s.mean.confident_wrong_frames && s.pooled.confident_wrong_frames) continue;
    std::vector<Metrics> per_sequence;
    std::vector<FrameScore> pooled;
    bool complete = true;
    for (const auto& seq : result.sequences) {
      if (seq.error || t >= seq.runs.size()) continue;
      const auto scores = scores_of(seq, seq.runs[t]);
      if (!scores) {
        complete = false;
        break;
      }
      per_sequence.push_back(seq.runs[t].metrics);
      pooled.insert(pooled.end(), scores->begin(), scores->end());
    }
    if (!complete) continue;
    copy_confident_wrong(mean_over_sequences(per_sequence), s.mean);
    copy_confident_wrong(summarise(pooled), s.pooled);
  }
}

Status render_plots(const std::vector<std::string>& interpreters, const std::string& script, const std::string& curves_json,
                    const std::string& output_dir) {
  return io::run_script(interpreters, script, {curves_json, output_dir},
                        (std::filesystem::path(output_dir) / "plot.log").string());
}

std::string describe_machine() {
  char host[256] = {0};
  if (gethostname(host, sizeof(host) - 1) != 0) host[0] = 0;
  std::string cpu = read_first_line("/proc/cpuinfo", "model name");
  std::string os = read_first_line("/etc/os-release", "PRETTY_NAME");
  if (os.empty()) {
    std::ifstream in("/etc/os-release");
    std::string line;
    while (std::getline(in, line))
      if (line.rfind("PRETTY_NAME=", 0) == 0) os = line.substr(12);
  }
  os.erase(std::remove(os.begin(), os.end(), '"'), os.end());
  std::string out = std::string(host[0] ? host : "unknown host");
  out += ", " + (cpu.empty() ? std::string("unknown CPU") : cpu);
  out += fmt::format(", {} logical CPUs", std::thread::hardware_concurrency());
  if (!os.empty()) out += ", " + os;
  out += ", OpenCV " CV_VERSION;
#if defined(__clang__)
  out += ", clang " __clang_version__;
#elif defined(__GNUC__)
  out += ", GCC " __VERSION__;
#endif
#ifdef NDEBUG
  out += ", optimised build";
#else
  out += ", debug build (timings not representative)";
#endif
  return out;
}

std::string utc_now_iso8601() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

Result<ReportOutcome> write_report(const BenchResult& run_result, const ReportContext& context, const std::string& output_dir) {
  BenchResult result = run_result;
  fill_confident_wrong(result);
  ReportOutcome outcome;
  const fs::path dir(output_dir);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir, ec)) return make_error(ErrorCode::kIoError, output_dir + ": cannot create the output folder");

  for (const auto& seq : result.sequences)
    for (const auto& run : seq.runs)
      if (auto s = write_file(dir / "results" / run.tracker / (seq.spec.name + ".csv"), predictions_csv(run), outcome.files); !s)
        return s.error();
  const double hz = context.frame_rate_hz;
  if (auto s = write_file(dir / "per_sequence.csv", per_sequence_csv(result, hz), outcome.files); !s) return s.error();
  if (auto s = write_file(dir / "overall.csv", overall_csv(result, hz), outcome.files); !s) return s.error();
  if (auto s = write_file(dir / "summary.json", build_summary_json(result, context).dump(2) + "\n", outcome.files); !s) return s.error();
  const fs::path curves = dir / "curves.json";
  if (auto s = write_file(curves, build_curves_json(result, hz).dump(2) + "\n", outcome.files); !s) return s.error();

  std::vector<std::string> plot_files, plot_warnings;
  if (context.plot_script.empty()) {
    plot_warnings.push_back("no plot script given");
  } else if (result.failed_sequences() == static_cast<int>(result.sequences.size())) {
    plot_warnings.push_back("no sequence was evaluated");
  } else {
    fs::remove(dir / "plot.log", ec);
    for (const char* p : {"success.png", "precision.png", "norm_precision.png", "confident_wrong.png", "recovery.png"})
      fs::remove(dir / p, ec);
    const Status s = render_plots(context.python, context.plot_script, curves.string(), dir.string());
    if (!s) {
      plot_warnings.push_back(s.error().message);
    } else {
      for (const char* p : {"success.png", "precision.png", "norm_precision.png"}) {
        if (fs::is_regular_file(dir / p, ec)) {
          plot_files.push_back(p);
          outcome.files.push_back((dir / p).string());
        } else {
          plot_warnings.push_back(std::string(p) + " was not written by " + context.plot_script);
        }
      }
      for (const char* p : {"confident_wrong.png", "recovery.png"}) {  // drawn only when some tracker has a value
        if (fs::is_regular_file(dir / p, ec)) {
          plot_files.push_back(p);
          outcome.files.push_back((dir / p).string());
        }
      }
    }
  }
  for (const auto& w : plot_warnings) outcome.warnings.push_back("plots: " + w);
  if (auto s = write_file(dir / "summary.md", summary_markdown(result, context, plot_files, plot_warnings), outcome.files); !s)
    return s.error();
  return outcome;
}

}  // namespace skytrack::eval
