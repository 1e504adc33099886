#include "skytrack/eval/runner.hpp"

#include <algorithm>
#include <chrono>
#include <exception>
#include <numeric>

namespace skytrack::eval {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  const double hi = v[mid];
  if (v.size() % 2 == 1) return hi;
  const double lo = *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid));
  return 0.5 * (lo + hi);
}

FrameState state_of(vision::TrackStatus s) {
  switch (s) {
    case vision::TrackStatus::kTracking: return FrameState::kTracking;
    case vision::TrackStatus::kUncertain: return FrameState::kUncertain;
    case vision::TrackStatus::kLost: return FrameState::kLost;
  }
  return FrameState::kLost;
}

Timing make_timing(const std::vector<double>& update_ms, double init_ms, double decode_ms, int frames) {
  Timing t;
  t.updates = static_cast<int>(update_ms.size());
  t.init_ms = init_ms;
  t.total_update_ms = std::accumulate(update_ms.begin(), update_ms.end(), 0.0);
  t.median_update_ms = median(update_ms);
  t.mean_update_ms = t.updates > 0 ? t.total_update_ms / t.updates : 0.0;
  t.tracker_fps = t.total_update_ms > 0 ? 1000.0 * t.updates / t.total_update_ms : 0.0;
  const double total_ms = decode_ms + init_ms + t.total_update_ms;
  t.end_to_end_fps = total_ms > 0 ? 1000.0 * frames / total_ms : 0.0;
  return t;
}

std::vector<double> update_times(const TrackerRun& run) {
  std::vector<double> out;
  for (const auto& f : run.frames)
    if (f.state == FrameState::kTracking || f.state == FrameState::kUncertain || f.state == FrameState::kLost) out.push_back(f.update_ms);
  return out;
}

}  // namespace

const char* to_string(FrameState state) {
  switch (state) {
    case FrameState::kNotStarted: return "not_started";
    case FrameState::kInit: return "init";
    case FrameState::kTracking: return "tracking";
    case FrameState::kUncertain: return "uncertain";
    case FrameState::kLost: return "lost";
    case FrameState::kError: return "error";
  }
  return "error";
}

int BenchResult::failed_sequences() const {
  return static_cast<int>(std::count_if(sequences.begin(), sequences.end(), [](const SequenceRun& s) { return s.error.has_value(); }));
}

Result<std::vector<std::string>> resolve_trackers(const vision::TrackerRegistry& registry, const std::vector<std::string>& names) {
  if (names.empty()) {
    auto all = registry.names();
    if (all.empty()) return make_error(ErrorCode::kFailedPrecondition, "no trackers are registered");
    return all;
  }
  std::vector<std::string> out;
  std::vector<std::string> unknown;
  for (const auto& n : names) {
    if (!registry.contains(n)) unknown.push_back(n);
    else if (std::find(out.begin(), out.end(), n) == out.end()) out.push_back(n);
  }
  if (!unknown.empty()) {
    std::string u, known;
    for (const auto& n : unknown) u += (u.empty() ? "'" : ", '") + n + "'";
    for (const auto& n : registry.names()) known += (known.empty() ? "" : ", ") + n;
    return make_error(ErrorCode::kNotFound, "unknown tracker " + u + " (known trackers: " + known + ")");
  }
  return out;
}

std::vector<MaybeBox> predictions_of(const std::vector<FrameRecord>& frames, LostBoxPolicy policy) {
  std::vector<MaybeBox> out(frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const auto& f = frames[i];
    const bool use = f.state == FrameState::kInit || f.state == FrameState::kTracking || f.state == FrameState::kUncertain ||
                     (f.state == FrameState::kLost && policy == LostBoxPolicy::kKeep);
    if (use && is_valid_box(f.box_px)) out[i] = f.box_px;
  }
  return out;
}

TrackerRun run_tracker(const vision::TrackerRegistry& registry, const std::string& tracker, const LoadedSequence& sequence,
                       int init_frame, LostBoxPolicy policy, double fps, const std::function<void(int, double)>& progress) {
  return run_tracker(registry, tracker, YAML::Node(), sequence, init_frame, policy, fps, progress);
}

TrackerRun run_tracker(const vision::TrackerRegistry& registry, const std::string& tracker, const YAML::Node& params,
                       const LoadedSequence& sequence, int init_frame, LostBoxPolicy policy, double fps,
                       const std::function<void(int, double)>& progress) {
  TrackerRun run;
  run.tracker = tracker;
  const int n = static_cast<int>(sequence.frames.size());
  run.frames.assign(static_cast<std::size_t>(n), FrameRecord{});
  const auto fail_from = [&](int frame, std::string message) {
    run.error = std::move(message);
    for (int i = frame; i < n; ++i) run.frames[static_cast<std::size_t>(i)] = FrameRecord{cv::Rect2d(), 0.0, FrameState::kError, 0.0};
  };
  const auto t_capture = [fps](int i) { return Timestamp::from_seconds(static_cast<double>(i) / fps); };
  const auto frame_name = [&](int i) {
    return "frame " + std::to_string(i) + " (" + sequence.frame_names[static_cast<std::size_t>(i)] + ")";
  };

  double init_ms = 0.0;
  std::vector<double> update_ms;
  if (init_frame < 0 || init_frame >= n || !sequence.gt.boxes[static_cast<std::size_t>(init_frame)]) {
    fail_from(0, "no ground-truth box to initialise on");
  } else {
    auto created = registry.create(tracker, params);
    if (!created) {
      fail_from(init_frame, "cannot create tracker: " + created.error().message);
    } else {
      auto trk = std::move(*created);
      const cv::Rect2d init_box = *sequence.gt.boxes[static_cast<std::size_t>(init_frame)];
      Status init_status;
      const auto t0 = Clock::now();
      try {
        init_status = trk->init(sequence.frames[static_cast<std::size_t>(init_frame)], t_capture(init_frame), init_box);
      } catch (const std::exception& e) {
        init_status = make_error(ErrorCode::kInternal, std::string("exception: ") + e.what());
      }
      init_ms = ms_since(t0);
      if (!init_status) {
        fail_from(init_frame, "init on " + frame_name(init_frame) + " failed: " + init_status.error().message);
      } else {
        run.frames[static_cast<std::size_t>(init_frame)] = FrameRecord{init_box, 1.0, FrameState::kInit, 0.0};
        double elapsed_ms = 0.0;
        for (int i = init_frame + 1; i < n; ++i) {
          Result<vision::TrackOutput> out = make_error(ErrorCode::kInternal, "not run");
          const auto t1 = Clock::now();
          try {
            out = trk->update(sequence.frames[static_cast<std::size_t>(i)], t_capture(i));
          } catch (const std::exception& e) {
            out = make_error(ErrorCode::kInternal, std::string("exception: ") + e.what());
          }
          const double dt = ms_since(t1);
          if (!out) {
            fail_from(i, "update on " + frame_name(i) + " failed: " + out.error().message);
            break;
          }
          elapsed_ms += dt;
          update_ms.push_back(dt);
          auto& rec = run.frames[static_cast<std::size_t>(i)];
          rec.box_px = out->box_px;
          rec.confidence = out->confidence;
          rec.state = state_of(out->status);
          rec.update_ms = dt;
          run.lost_frames += rec.state == FrameState::kLost ? 1 : 0;
          run.uncertain_frames += rec.state == FrameState::kUncertain ? 1 : 0;
          const int done = i + 1 - init_frame;
          if (progress && (done % 25 == 0 || i == n - 1)) progress(i + 1, elapsed_ms > 0 ? 1000.0 * (done - 1) / elapsed_ms : 0.0);
        }
      }
    }
  }
  run.predictions = predictions_of(run.frames, policy);
  const auto scores = score_frames(sequence.gt.boxes, run.predictions, output_statuses(run.frames));
  run.metrics = summarise(scores);
  run.absences = absence_episodes(scores);
  run.timing = make_timing(update_ms, init_ms, sequence.decode_ms, n);
  return run;
}

std::vector<OutputStatus> output_statuses(const std::vector<FrameRecord>& frames) {
  std::vector<OutputStatus> out;
  out.reserve(frames.size());
  for (const auto& f : frames) {
    switch (f.state) {
      case FrameState::kInit:
      case FrameState::kTracking: out.push_back(OutputStatus::kTracking); break;
      case FrameState::kUncertain: out.push_back(OutputStatus::kUncertain); break;
      case FrameState::kLost:
      case FrameState::kNotStarted:
      case FrameState::kError: out.push_back(OutputStatus::kLost); break;
    }
  }
  return out;
}

std::vector<TrackerSummary> summarise_benchmark(const std::vector<SequenceRun>& sequences, const std::vector<std::string>& trackers) {
  std::vector<TrackerSummary> out;
  for (std::size_t t = 0; t < trackers.size(); ++t) {
    TrackerSummary s;
    s.tracker = trackers[t];
    std::vector<Metrics> per_sequence;
    std::vector<FrameScore> pooled;
    std::vector<double> update_ms;
    double init_ms = 0.0, decode_ms = 0.0;
    int frames = 0;
    for (const auto& seq : sequences) {
      if (seq.error || t >= seq.runs.size()) continue;
      const TrackerRun& run = seq.runs[t];
      ++s.sequences;
      s.errors += run.error ? 1 : 0;
      per_sequence.push_back(run.metrics);
      const auto scores = score_frames(seq.gt.boxes, run.predictions, output_statuses(run.frames));
      pooled.insert(pooled.end(), scores.begin(), scores.end());
      const auto times = update_times(run);
      update_ms.insert(update_ms.end(), times.begin(), times.end());
      init_ms += run.timing.init_ms;
      decode_ms += seq.decode_ms;
      frames += seq.frames;
    }
    s.mean = mean_over_sequences(per_sequence);
    s.pooled = summarise(pooled);
    s.timing = make_timing(update_ms, init_ms, decode_ms, frames);
    out.push_back(std::move(s));
  }
  return out;
}

Result<BenchResult> run_benchmark(const vision::TrackerRegistry& registry, const std::string& dataset_dir, const BenchOptions& options,
                                  const ProgressCallback& progress) {
  if (options.max_frames < 0) return make_error(ErrorCode::kInvalidArgument, "max_frames must be >= 0");
  auto trackers = resolve_trackers(registry, options.trackers);
  if (!trackers) return trackers.error();
  auto discovery = discover_sequences(dataset_dir);
  if (!discovery) return discovery.error();

  // Sequences and unusable sequence folders, in name order, both filtered by name.
  struct Item {
    std::string name;
    const SequenceSpec* spec = nullptr;
    const SequenceProblem* problem = nullptr;
  };
  for (const auto* names : {&options.only_sequences, &options.excluded_sequences}) {
    std::string unknown;
    for (const auto& n : *names)
      if (std::none_of(discovery->sequences.begin(), discovery->sequences.end(), [&](const SequenceSpec& s) { return s.name == n; }) &&
          std::none_of(discovery->problems.begin(), discovery->problems.end(), [&](const SequenceProblem& p) { return p.name == n; }))
        unknown += (unknown.empty() ? "'" : ", '") + n + "'";
    if (!unknown.empty())
      return make_error(ErrorCode::kNotFound, std::string(names == &options.only_sequences ? "--split" : "--exclude-split") +
                                                  ": no such sequence under " + dataset_dir + ": " + unknown);
  }
  const auto keep = [&](const std::string& name) {
    const auto listed = [&](const std::vector<std::string>& v) { return std::find(v.begin(), v.end(), name) != v.end(); };
    if (!options.only_sequences.empty() && !listed(options.only_sequences)) return false;
    if (listed(options.excluded_sequences)) return false;
    return options.sequence_filters.empty() ||
           std::any_of(options.sequence_filters.begin(), options.sequence_filters.end(),
                       [&](const std::string& f) { return name.find(f) != std::string::npos; });
  };
  std::vector<Item> items;
  for (const auto& s : discovery->sequences)
    if (keep(s.name)) items.push_back({s.name, &s, nullptr});
  for (const auto& p : discovery->problems)
    if (keep(p.name)) items.push_back({p.name, nullptr, &p});
  std::stable_sort(items.begin(), items.end(), [](const Item& a, const Item& b) { return a.name < b.name; });
  if (items.empty()) {
    std::string filters;
    for (const auto& f : options.sequence_filters) filters += (filters.empty() ? "" : ",") + f;
    return make_error(ErrorCode::kNotFound, dataset_dir + ": no sequence name contains any of '" + filters + "' (" +
                                                std::to_string(discovery->sequences.size()) + " sequences found)");
  }

  BenchResult result;
  result.dataset = dataset_dir;
  result.options = options;
  result.trackers = *trackers;
  const int count = static_cast<int>(items.size());
  for (int k = 0; k < count; ++k) {
    const Item& item = items[static_cast<std::size_t>(k)];
    SequenceRun seq;
    ProgressEvent ev;
    ev.sequence_index = k;
    ev.sequence_count = count;
    ev.sequence = item.name;
    if (item.problem) {
      seq.spec.name = item.problem->name;
      seq.spec.dir = item.problem->dir;
      seq.error = item.problem->message;
    } else {
      seq.spec = *item.spec;
      auto loaded = load_sequence(*item.spec, options.max_frames);
      if (!loaded) {
        seq.error = loaded.error().message;
      } else {
        const auto& gt = loaded->gt.boxes;
        const auto first = std::find_if(gt.begin(), gt.end(), [](const MaybeBox& b) { return b.has_value(); });
        if (first == gt.end()) {
          seq.error = loaded->gt.file + ": no frame has a ground-truth box to initialise the trackers on";
        } else {
          seq.gt = loaded->gt;
          seq.frames = static_cast<int>(loaded->frames.size());
          seq.total_frames = loaded->total_frames;
          seq.init_frame = static_cast<int>(first - gt.begin());
          seq.size = loaded->size;
          seq.decode_ms = loaded->decode_ms;
          if (progress) {
            ev.kind = ProgressEvent::Kind::kSequenceLoaded;
            ev.frames = seq.frames;
            ev.decode_ms = seq.decode_ms;
            ev.run = &seq;
            progress(ev);
          }
          for (const auto& name : result.trackers) {
            ProgressEvent tev = ev;
            tev.tracker = name;
            tev.run = nullptr;
            auto cb = [&](int frame, double fps) {
              if (!progress) return;
              tev.kind = ProgressEvent::Kind::kTrackerProgress;
              tev.frame = frame;
              tev.running_fps = fps;
              progress(tev);
            };
            seq.runs.push_back(run_tracker(registry, name, *loaded, seq.init_frame, options.lost_box, options.fps, cb));
            if (progress) {
              tev.kind = ProgressEvent::Kind::kTrackerDone;
              tev.frame = seq.frames;
              tev.running_fps = seq.runs.back().timing.tracker_fps;
              tev.tracker_run = &seq.runs.back();
              progress(tev);
            }
          }
        }
      }
    }
    if (seq.error && progress) {
      ev.kind = ProgressEvent::Kind::kSequenceFailed;
      ev.message = *seq.error;
      ev.run = &seq;
      progress(ev);
    }
    result.sequences.push_back(std::move(seq));
  }
  result.overall = summarise_benchmark(result.sequences, result.trackers);
  return result;
}

}  // namespace skytrack::eval
