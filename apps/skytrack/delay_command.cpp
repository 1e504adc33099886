// `skytrack delay`: seed 003 sec. 4.3.1's delay between two logged signals (e.g. the inverse of the
// target's image area and the altitude), read from two columns of a CSV file with a header row, by
// servo::estimate_lag. The file reading is here; the estimate is the library's.
#include <algorithm>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "skytrack/servo/delay_estimation.hpp"

namespace skytrack::app {
namespace {

struct DelayOptions {
  std::string csv;
  std::string column_a;
  std::string column_b;
  bool invert_b = false;
  double sample_period_s = 0.065;  // seed 003 sec. 3.2.2's Ts
  int max_lag = 100;
};

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  return out;
}

int run_delay(const DelayOptions& o) {
  std::ifstream in(o.csv);
  if (!in) {
    std::cerr << "skytrack delay: cannot open " << o.csv << "\n";
    return 1;
  }
  std::string line;
  if (!std::getline(in, line)) {
    std::cerr << "skytrack delay: " << o.csv << " is empty\n";
    return 1;
  }
  const auto header = split_csv_line(line);
  int ia = -1, ib = -1;
  for (int i = 0; i < static_cast<int>(header.size()); ++i) {
    if (header[i] == o.column_a) ia = i;
    if (header[i] == o.column_b) ib = i;
  }
  if (ia < 0 || ib < 0) {
    std::cerr << "skytrack delay: " << o.csv << " has no column '" << (ia < 0 ? o.column_a : o.column_b) << "' (header: " << line << ")\n";
    return 1;
  }
  std::vector<double> a, b;
  for (int row = 2; std::getline(in, line); ++row) {
    if (line.empty()) continue;
    const auto cells = split_csv_line(line);
    try {
      if (static_cast<int>(cells.size()) <= std::max(ia, ib)) throw std::invalid_argument("short row");
      const double va = std::stod(cells[ia]), vb = std::stod(cells[ib]);
      if (o.invert_b && vb == 0.0) throw std::invalid_argument("zero in the inverted column");
      a.push_back(va);
      b.push_back(o.invert_b ? 1.0 / vb : vb);
    } catch (const std::exception& e) {
      std::cerr << "skytrack delay: " << o.csv << " line " << row << ": " << e.what() << "\n";
      return 1;
    }
  }
  auto lag = servo::estimate_lag(a, b, o.max_lag, o.sample_period_s);
  if (!lag) {
    std::cerr << "skytrack delay: " << lag.error().message << "\n";
    return 1;
  }
  std::cout << "lag_samples " << lag->lag_samples << "\nlag_refined_samples " << lag->lag_refined_samples << "\nlag_s " << lag->lag_s
            << "\ncoefficient " << lag->coefficient << "\n";
  return 0;
}

}  // namespace

void add_delay_command(CLI::App& app, CommandRun& run) {
  auto opt = std::make_shared<DelayOptions>();
  auto* cmd = app.add_subcommand("delay",
                                 "Lag of one logged signal behind another by cross-correlation (seed 003 sec. 4.3.1: "
                                 "the inverse of the target's image area against the altitude)");
  cmd->add_option("--csv", opt->csv, "CSV file with a header row, one sample a row")->required();
  cmd->add_option("-a,--signal-a", opt->column_a, "column of the reference signal (e.g. altitude_m)")->required();
  cmd->add_option("-b,--signal-b", opt->column_b, "column of the signal that may lag (e.g. target_area_px)")->required();
  cmd->add_flag("--invert-b", opt->invert_b, "use 1 / the b column (the thesis's inverse of the area)");
  cmd->add_option("--sample-period", opt->sample_period_s, "sample period of both signals, s")->capture_default_str();
  cmd->add_option("--max-lag", opt->max_lag, "largest lag searched either way, samples")->capture_default_str();
  cmd->callback([opt, &run] { run = [opt] { return run_delay(*opt); }; });
}

}  // namespace skytrack::app
