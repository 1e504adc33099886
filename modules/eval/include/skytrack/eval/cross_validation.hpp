#pragma once
// Cross-validation of tracker parameters over sequence groups ("tune on one set, report on another";
// issue 18 item 1), for `skytrack bench --cv`.
//
// Sequences are put into groups (by default the dataset folder: the first component of the sequence
// name, so the 15 shared sequences give leave-one-dataset-out over 5 datasets; or a grouping file).
// Each group in turn is held out: every point of a tracker's parameter grid is scored on the other
// groups (the training groups), the best point there is chosen, and that point alone is scored on the
// held-out group.
//
// Selection criterion: the highest mean success AUC over the training sequences (each sequence weighs
// the same, as the bench's primary figure). Ties (within 1e-9) go to the point that comes first in
// the grid's order: the cartesian product in the file's key order, the first key varying slowest, each
// key's values in the file's order (list the current default first and a tie keeps it). A point with
// no score on some training sequence (the sequence failed to load) is scored on the sequences it has:
// every point of a tracker has the same ones.
//
// A held-out split (`--exclude-split`, e.g. data/splits/holdout.txt) takes its sequences out of every
// fold and of the "tuned on everything" selection; each grid's point chosen on all the CV sequences
// is then scored on the split, and so is every untuned tracker. No number of the split reaches any
// selection.
//
// Every (sequence, tracker, parameter point) is run once: the scores land in a ScoreTable that every
// fold reads, and can be kept across runs in a cache file (`--cv-cache`).
//
// The pure part (groups, folds, grid expansion, selection: cross_validate) takes plain tables and is
// tested on fake scores; run_cross_validation does the tracking.

#include <yaml-cpp/yaml.h>

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "skytrack/core/result.hpp"
#include "skytrack/eval/runner.hpp"
#include "skytrack/vision/tracker.hpp"

namespace skytrack::eval {

// ---- Sequence groups and splits ---------------------------------------------------------------

// The default group of a sequence: the first component of its name (the dataset folder under
// --dataset), or the name itself when it has none.
std::string default_group_of(const std::string& sequence_name);

// Sequence name -> group name.
using SequenceGroups = std::map<std::string, std::string>;

// A grouping file: one `<group> <sequence>` pair per line (whitespace-separated; `#` starts a
// comment; blank lines skipped). Errors name the file and line: a line without exactly two fields, a
// sequence given twice.
Result<SequenceGroups> load_groups_file(const std::string& path);

// A split file: one sequence name per line (`#` comments, blank lines skipped). Errors name the file
// and line: a line with more than one field, a name given twice, an empty list.
Result<std::vector<std::string>> load_split_file(const std::string& path);

// Checks that every name of a split or grouping file is one of the discovered sequences (`what`
// names the file in the message). Error listing the unknown names.
Status check_names_known(const std::vector<std::string>& names, const std::vector<std::string>& known, const std::string& what);

struct Fold {
  std::string group;                    // the held-out group
  std::vector<int> held_out;            // sequence indices (into the table's sequences)
  std::vector<int> training;            // all the other CV sequences
};

// Leave-one-group-out folds over the sequences with indices `cv_sequences`, groups in name order.
// Errors: a sequence without a group, fewer than two groups.
Result<std::vector<Fold>> make_folds(const std::vector<std::string>& sequence_names, const std::vector<int>& cv_sequences,
                                     const SequenceGroups& groups);

// ---- Parameter grids --------------------------------------------------------------------------

struct GridAxis {
  std::string key;                      // a tracker parameter; `a.b` is key b of section a
  std::vector<YAML::Node> values;       // scalars, in the file's order
  std::vector<std::string> labels;      // the values as written
};

struct GridPoint {
  YAML::Node params;                    // the tracker's YAML map for this point
  std::string label;                    // `key=value,key=value` in axis order
};

struct ParameterGrid {
  std::string file;                     // where it was read from
  std::string tracker;
  std::vector<GridAxis> axes;
  std::vector<GridPoint> points;        // the cartesian product, first axis slowest
};

// Expands the axes into points (first axis slowest). Nested keys (`motion.max_features`) become
// nested maps.
std::vector<GridPoint> expand_grid(const std::vector<GridAxis>& axes);

// Reads a grid file:
//   tracker: kcf                      # a registered tracker
//   description: ...                  # optional
//   params:                           # per parameter, a non-empty list of distinct values
//     padding: [1.5, 1.0, 2.0]
//     motion.max_features: [400, 200]
// Every point is checked by creating the tracker with it, so a misspelt key or an out-of-range
// value fails here, before any tracking. Errors name the file and the key (and the point).
Result<ParameterGrid> load_grid_file(const std::string& path, const vision::TrackerRegistry& registry);

// ---- The score table and the selection (pure) -------------------------------------------------

// One tracker configuration that is scored on every sequence: a tracker at its defaults (grid < 0)
// or one point of a grid.
struct Config {
  std::string tracker;
  int grid = -1;                        // index into the grids, -1: untuned (defaults)
  int point = -1;                       // index into that grid's points
  std::string label;                    // the point's label; "defaults" when untuned
  YAML::Node params;                    // empty when untuned
  [[nodiscard]] std::string key() const;  // tracker + canonical params: what the cache is keyed by
};

struct SequenceScore {
  double auc = 0.0;
  double precision_20px = 0.0;
  double state_accuracy = 0.0;
  std::optional<double> confident_wrong_fraction;
  int frames = 0;
  bool tracker_error = false;           // the tracker failed on the sequence (its later frames count as no prediction)
};

struct ScoreTable {
  std::vector<std::string> sequences;                        // names, in order
  std::vector<Config> configs;
  // scores[c][s]: config c on sequence s; none when the sequence could not be read.
  std::vector<std::vector<std::optional<SequenceScore>>> scores;
};

// Mean AUC of config c over the sequences given that have a score; none when none has.
std::optional<double> mean_auc(const ScoreTable& table, int config, const std::vector<int>& sequences);

struct Selection {
  int config = -1;                      // the chosen config (index into the table)
  double training_auc = 0.0;            // its mean AUC on the sequences it was chosen on
};

// The config among `candidates` with the highest mean AUC over `training` (ties: the first in
// `candidates`). Error when no candidate has a score there.
Result<Selection> select_best(const ScoreTable& table, const std::vector<int>& candidates, const std::vector<int>& training);

struct FoldOutcome {
  std::string group;                    // held-out group
  std::vector<std::string> held_out;    // its sequence names
  int chosen = -1;                      // config chosen on the training groups
  double training_auc = 0.0;            // that config's mean AUC on the training groups
  std::optional<double> held_out_auc;   // its mean AUC on the held-out group
};

struct TrackerCv {
  std::string tracker;
  int grid = -1;                        // -1: untuned (one config, the defaults)
  std::vector<int> configs;             // the candidates, in grid order
  std::vector<FoldOutcome> folds;
  // Cross-validated: each CV sequence scored by the point chosen without its group, then the mean
  // over the sequences (comparable with the bench's mean over sequences) and the mean over folds.
  std::optional<double> cv_auc_sequences;
  std::optional<double> cv_auc_folds;
  int all_chosen = -1;                  // the point chosen on every CV sequence ("tuned on everything")
  double all_auc = 0.0;                 // its mean AUC on those same sequences (in-sample)
  std::optional<double> holdout_auc;    // all_chosen on the held-out split (when there is one)
};

struct CvTables {
  std::vector<int> cv_sequences;        // indices of the sequences in the folds
  std::vector<int> holdout;             // indices of the held-out split's sequences
  std::vector<Fold> folds;
  std::vector<TrackerCv> trackers;      // untuned trackers first (in --trackers order), then the grids
};

// The cross-validation proper, on a filled table. `holdout` sequences never enter a selection.
// candidates_per_tracker: for each tracker entry, its configs in grid order (one for an untuned one).
// Errors: fewer than two groups among the CV sequences, a sequence without a group.
Result<CvTables> cross_validate(const ScoreTable& table, const SequenceGroups& groups, const std::vector<int>& holdout,
                                const std::vector<std::pair<int, std::vector<int>>>& candidates_per_tracker);

// ---- Running it -------------------------------------------------------------------------------

struct CvOptions {
  std::vector<std::string> trackers;    // untuned trackers (at their defaults); may be empty when grids are given
  std::vector<ParameterGrid> grids;     // tuned trackers
  std::vector<std::string> sequence_filters;  // substrings, as BenchOptions
  std::vector<std::string> holdout;     // the held-out split's sequence names (exact)
  std::string holdout_file;             // where it came from (for the report)
  std::optional<SequenceGroups> groups; // none: default_group_of
  std::string groups_file;
  int max_frames = 0;
  LostBoxPolicy lost_box = LostBoxPolicy::kEmpty;
  double fps = 10.0;
  int jobs = 1;                         // configs run at once on a loaded sequence (threads); results do not depend on it
  std::string cache_file;               // JSON lines of scores kept across runs; empty: none
};

struct CvProgress {
  int sequence_index = 0, sequence_count = 0;
  std::string sequence;
  int frames = 0;
  int done = 0, total = 0;              // (sequence, config) evaluations finished, overall
  const Config* config = nullptr;       // null: the sequence was loaded (or failed: message)
  std::optional<SequenceScore> score;
  bool cached = false;
  std::string message;                  // a load failure
};
using CvProgressCallback = std::function<void(const CvProgress&)>;

struct CvRun {
  std::string dataset;
  CvOptions options;
  ScoreTable table;
  std::vector<std::string> groups_of;   // per sequence: its group ("" for held-out sequences)
  std::vector<std::optional<std::string>> sequence_errors;  // per sequence: why it could not be read
  CvTables cv;
  int evaluated = 0, cached = 0;        // (sequence, config) runs done now and taken from the cache
  std::vector<std::string> warnings;
};

// Discovers and filters the sequences, checks the split and groups against them, runs every config
// on every sequence (each sequence decoded once, configs on `jobs` threads), keeps the cache, and
// cross-validates. Errors before any tracking: unknown trackers, no sequences, a split or grouping
// naming unknown sequences, fewer than two groups; a cache file that cannot be read or written.
Result<CvRun> run_cross_validation(const vision::TrackerRegistry& registry, const std::string& dataset_dir, const CvOptions& options,
                                   const CvProgressCallback& progress = {});

struct CvReportContext {
  std::string command;
  std::string generated_utc;
  std::string machine;
  std::string plot_script;              // plot_cv.py; empty: no plot
  std::vector<std::string> python;
};

// Writes cv.md, cv.json, cv.csv (one row per tracker and fold), cv_scores.csv (the whole score
// table), cv_plot.json and cv.png (training against held-out AUC per fold, scripts/plot_cv.py).
// A plot that cannot be drawn is a warning.
Result<std::vector<std::string>> write_cv_report(const CvRun& run, const CvReportContext& context, const std::string& output_dir,
                                                 std::vector<std::string>& warnings);

}  // namespace skytrack::eval
