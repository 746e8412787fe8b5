// Rows, verdicts and the markdown table of the regression suite (test_regression_corpus.cpp).
#pragma once

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <unistd.h>
#include <string>

#include "curvemesh/core/file_name.h"
#include "curvemesh/pipeline/pipeline.h"

namespace curvemesh::testing {

/// Boundary nodes closer to the CAD than this (relative to the diagonal) count as on it.
inline constexpr double kOnCad = 1e-9;

/// One file's outcome.
struct RegressionRow {
  std::string file;
  std::string verdict = "crash";  // certified | held_back | partial | off_cad | invalid | error:<exit code>
  std::string message;
  long tets = 0;
  int iterations = 0;
  double min_sj = 0;
  long invalid = 0;
  long undecided = 0;
  double gap_rel = 0;
  double seconds = 0;
};

/// Better verdicts have smaller ranks: every certified verdict, then an uncertified mesh, then the
/// errors (a clean rejection of bad input first).
inline int verdict_rank(const std::string& verdict) {
  if (verdict == "certified") return 0;
  if (verdict == "held_back") return 1;  // certified; the only nodes off the CAD are held back at folded face corners
  if (verdict == "partial") return 2;    // certified but the boundary did not fully reach the CAD
  if (verdict == "off_cad") return 3;    // certified, but other boundary nodes are not on the CAD
  if (verdict == "invalid") return 4;    // some element not certified valid
  if (verdict == "error:3") return 5;    // a clean rejection of bad input
  if (verdict.rfind("error:", 0) == 0) return 6;
  return 7;
}

/// Whether a run's verdict is as good as the recorded one. An expected error (bad input) is met only
/// by that same error: meshing a file that must be rejected is no improvement.
inline bool verdict_meets(const std::string& verdict, const std::string& expected) {
  if (expected.rfind("error:", 0) == 0) return verdict == expected;
  return verdict_rank(verdict) <= verdict_rank(expected);
}

/// What tests/regression_expected.tsv records for a file: "<file>\t<verdict>[\t<options>]" lines,
/// options being space-separated key=value pairs (sew_tolerance_rel, size_fraction).
/// A file not listed is expected to be certified (bad_* files: error:3), with default options.
struct ExpectedOutcome {
  std::string verdict;
  std::map<std::string, double> options;
  /// The recorded min S_J (key min_sj, not a pipeline option); 0 when none. A run whose min S_J
  /// drops below kMinSjKept of it fails.
  double min_sj = 0;
  /// The largest curved face deviation allowed, as a share of the straight one (key
  /// deviation_share, not a pipeline option): the 1/4 unless the file's row says otherwise.
  double deviation_share = 0.25;
};
inline constexpr double kMinSjKept = 0.9;

inline ExpectedOutcome expected_outcome(const std::string& file) {
  ExpectedOutcome expected;
  expected.verdict = file.rfind("bad_", 0) == 0 ? "error:3" : "certified";
  std::ifstream in(std::string(CURVEMESH_SOURCE_DIR) + "/tests/regression_expected.tsv");
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::string name, verdict, options;
    if (!std::getline(fields, name, '\t') || name != file) continue;
    if (std::getline(fields, verdict, '\t')) expected.verdict = verdict;
    if (std::getline(fields, options, '\t')) {
      std::istringstream pairs(options);
      std::string pair;
      while (pairs >> pair) {
        const auto eq = pair.find('=');
        if (eq == std::string::npos) continue;
        const std::string key = pair.substr(0, eq);
        const double value = std::stod(pair.substr(eq + 1));
        if (key == "min_sj") expected.min_sj = value;
        else if (key == "deviation_share") expected.deviation_share = value;
        else expected.options[key] = value;
      }
    }
  }
  return expected;
}

/// Applies an expected outcome's options to the pipeline options.
inline void apply_options(const ExpectedOutcome& expected, PipelineOptions& options) {
  for (const auto& [key, value] : expected.options) {
    if (key == "sew_tolerance_rel") options.cad.sew_tolerance_rel = value;
    else if (key == "size_fraction") options.default_size_fraction = value;
    else throw std::invalid_argument("regression_expected.tsv: unknown option " + key);
  }
}

inline RegressionRow regression_row(const std::string& file, const PipelineResult& result) {
  RegressionRow row;
  row.file = file;
  row.tets = result.volume.tets.rows();
  if (result.curving) {
    row.iterations = result.curving->report.iterations;
    row.gap_rel = result.curving->report.boundary_gap_rel;
  }
  if (result.quality) {
    row.min_sj = result.quality->min_scaled_jacobian;
    row.invalid = result.quality->certified_invalid;
    row.undecided = result.quality->undecided;
  }
  const bool valid = row.invalid == 0 && row.undecided == 0;
  const bool converged = result.curving && result.curving->report.converged;
  const bool on_cad = result.fidelity && result.fidelity->max_node_distance_rel < kOnCad;
  // held_back: every node off the CAD is one the curving pulled back at a folded face corner.
  bool only_held_back = false;
  if (!on_cad && result.fidelity && result.curving) {
    const std::vector<int>& held = result.curving->report.relaxed_nodes;
    const Eigen::VectorXd& distance = result.fidelity->node_distance;
    const double limit = kOnCad * result.cad.info.bbox_diagonal;
    only_held_back = true;
    for (Eigen::Index n = 0; n < distance.size() && only_held_back; ++n)
      only_held_back = distance(n) < limit || std::binary_search(held.begin(), held.end(), static_cast<int>(n));
  }
  row.verdict = !valid ? "invalid" : !converged ? "partial" : on_cad ? "certified" : only_held_back ? "held_back" : "off_cad";
  std::ostringstream why;
  if (!on_cad && result.fidelity) {
    why << "boundary nodes up to " << result.fidelity->max_node_distance_rel << " x diagonal off the CAD";
    if (result.curving) {
      const CurvingReport& c = result.curving->report;
      double widest = 0;  // of the CAD corner angles at the folded corners
      for (const auto& [vertex, face] : c.relaxed_cad_corners)
        widest = std::max(widest, face_corner_angle_deg(result.cad, face, vertex));
      why << " (" << c.relaxed_edges << " edges held back at " << c.relaxed_corner_vertices.size() << " folded face corners; "
          << c.relaxed_cad_corners.size() << " (CAD vertex, face) corners among them";
      if (!c.relaxed_cad_corners.empty()) why << ", CAD corner angles <= " << widest << " deg";
      why << (only_held_back ? "; no other node is off the CAD)" : "; other nodes are off the CAD too)");
    }
  }
  if (result.attempts > 1)
    why << (why.tellp() > 0 ? "; " : "") << "surface meshed " << result.attempts << " times, kept attempt "
        << result.kept_attempt;
  row.message = why.str();
  return row;
}

inline std::string regression_dir() { return std::string(CURVEMESH_BINARY_DIR) + "/regression"; }

/// Writes the row to build/regression/<file>.tsv, then rebuilds build/regression.md from all rows.
inline void write_regression_row(const RegressionRow& row) {
  namespace fs = std::filesystem;
  fs::create_directories(regression_dir());
  std::string message = row.message;
  std::replace(message.begin(), message.end(), '\t', ' ');
  std::replace(message.begin(), message.end(), '\n', ' ');
  std::replace(message.begin(), message.end(), '|', '/');
  {
    std::ofstream out(regression_dir() + "/" + row.file + ".tsv");
    out << row.file << '\t' << row.tets << '\t' << row.iterations << '\t' << row.min_sj << '\t' << row.invalid << '\t'
        << row.undecided << '\t' << row.gap_rel << '\t' << row.seconds << '\t' << row.verdict << '\t' << message
        << '\n';
  }
  std::map<std::string, std::string> rows;  // sorted by file name
  for (const auto& entry : fs::directory_iterator(regression_dir())) {
    if (entry.path().extension() != ".tsv") continue;
    std::ifstream in(entry.path());
    std::string line;
    if (!std::getline(in, line)) continue;
    std::istringstream fields(line);
    std::string cell, md = "|";
    while (std::getline(fields, cell, '\t')) md += " " + cell + " |";
    rows[entry.path().stem().string()] = md;
  }
  const std::string table = std::string(CURVEMESH_BINARY_DIR) + "/regression.md";
  const std::string temp = table + ".tmp" + std::to_string(::getpid());
  {
    std::ofstream out(temp);
    out << "| file | tets | iterations | min S_J | invalid | undecided | boundary gap / diag | time [s] | verdict | "
           "message |\n|---|---:|---:|---:|---:|---:|---:|---:|---|---|\n";
    for (const auto& [file, md] : rows) out << md << '\n';
  }
  fs::rename(temp, table);
}

}  // namespace curvemesh::testing
