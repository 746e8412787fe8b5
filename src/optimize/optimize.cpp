#include "curvemesh/optimize/optimize.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

#include "curvemesh/core/error.h"
#include "curvemesh/curving/local_step.h"
#include "optimize/node_sweeps.h"

namespace curvemesh {
namespace {

// Connected groups of `elements` (sharing a node).
template <typename Elements>
int count_patches(const std::vector<int>& elements, const Elements& tets, const NodeElements& around) {
  std::vector<int> parent(tets.rows());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  std::vector<char> in(tets.rows(), 0);
  for (int e : elements) in[e] = 1;
  for (int e : elements)
    for (Eigen::Index k = 0; k < tets.cols(); ++k) {
      const int node = tets(e, k);
      for (int i = around.start[node]; i < around.start[node + 1]; ++i)
        if (in[around.elements[i]]) parent[find(around.elements[i])] = find(e);
    }
  int patches = 0;
  for (int e : elements) patches += find(e) == e;
  return patches;
}

// The quality below which a pass improves elements: the target, or 10% above the worst element
// (at most kWorstCap), whichever is higher.
constexpr double kWorstCap = 0.95;
double pass_threshold(double target, double worst) { return std::max(target, std::min(kWorstCap, 1.1 * worst)); }

double min_of(const std::vector<double>& values) {
  return values.empty() ? 1.0 : *std::min_element(values.begin(), values.end());
}

// The certified elements with q below threshold.
std::vector<int> elements_below(const std::vector<double>& quality, double threshold) {
  std::vector<int> out;
  for (size_t t = 0; t < quality.size(); ++t)
    if (quality[t] > 0 && quality[t] < threshold) out.push_back(static_cast<int>(t));
  return out;
}

// What may move: nothing, a mid-node, a corner inside the volume (with its edges' mid-nodes), or a
// corner on the boundary (sliding on the CAD, corner_slide.h). A schedule's stage lets every node
// up to its level move.
constexpr char kFixed = 0, kMid = 1, kCorner = 2, kBoundaryCorner = 3;

// Passes of one schedule: per stage (the highest movable level), up to `passes` passes, each
// sweeping the movable nodes of the elements below threshold and of their neighbours.
template <typename Mesh>
void run_schedule(const CadModel& model, const NodeElements& around, const std::vector<char>& movable,
                  const std::vector<char>& stages, int passes, double threshold, const detail::SweepSettings& settings,
                  double tolerance, const Log& log, Mesh* mesh, detail::SweepState* state, int* pass_count,
                  int* iterations) {
  const auto& tets = mesh->tets;
  const Eigen::Index per = tets.cols();
  const std::vector<double>& quality = state->quality;
  for (const char level : stages) {
    for (int pass = 0; pass < passes; ++pass) {
      const int number = ++*pass_count;
      const std::vector<int> bad = elements_below(quality, threshold);
      if (bad.empty()) break;
      // The movable nodes of the bad elements and of the elements sharing a node with them: those
      // neighbours' nodes make room for the bad elements' ones.
      std::vector<char> in_region(tets.rows(), 0);
      for (int e : bad)
        for (Eigen::Index k = 0; k < per; ++k) {
          const int node = tets(e, k);
          for (int i = around.start[node]; i < around.start[node + 1]; ++i) in_region[around.elements[i]] = 1;
        }
      std::vector<int> nodes;
      for (Eigen::Index t = 0; t < tets.rows(); ++t)
        if (in_region[t])
          for (Eigen::Index k = 0; k < per; ++k)
            if (movable[tets(t, k)] != kFixed && movable[tets(t, k)] <= level) nodes.push_back(tets(t, k));
      std::sort(nodes.begin(), nodes.end());
      nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
      const double before = min_of(quality);
      const detail::SweepStats sweep = detail::sweep_nodes(model, around, nodes, settings, tolerance, mesh, state);
      *iterations += sweep.visits;
      std::ostringstream os;
      os << "optimize: pass " << number << (level == kCorner ? " (with corners)" : level == kBoundaryCorner ? " (with boundary corners)" : "")
         << ": " << bad.size()
         << " element(s) below " << threshold << ", " << sweep.nodes << " node(s) in " << sweep.colours
         << " colour(s), " << sweep.visits << " move(s); worst " << before << " -> " << min_of(quality);
      log.verbose(os.str());
      if (sweep.visits == 0) break;
    }
  }
}

template <typename Mesh>
OptimizeReport optimize_mesh(const CadModel& model, const std::vector<int>& fixed_nodes,
                             const OptimizeOptions& options, Mesh* mesh, const Log& log) {
  Stopwatch watch;
  OptimizeReport report;
  const auto& tets = mesh->tets;
  const Eigen::Index per = tets.cols();
  const int num_nodes = static_cast<int>(mesh->nodes.rows());
  const NodeElements around = node_elements(tets, num_nodes);
  detail::SweepState state = detail::initial_sweep_state(*mesh, options.threads, options.keep_shape, options.stretch_band);
  state.faces = detail::make_face_guard(model, *mesh, options.face_deviation_growth, state.motion, options.threads);
  report.min_quality_before = report.min_quality_after = min_of(state.quality);

  // Which nodes may move at all: mid-nodes (kMid) and corners (kCorner; on the boundary they slide
  // on their CAD face or edge, corner_slide.h), not held back, whose elements are all certified;
  // CAD vertices stay.
  const bool classified = mesh->node_dim.size() == num_nodes;
  std::vector<char> movable(num_nodes, kMid);
  for (Eigen::Index t = 0; t < tets.rows(); ++t)
    for (int k = 0; k < 4; ++k)
      if (classified && mesh->node_dim(tets(t, k)) > 0) movable[tets(t, k)] = mesh->node_dim(tets(t, k)) == 3 ? kCorner : kBoundaryCorner;
  for (Eigen::Index t = 0; t < tets.rows(); ++t)
    for (Eigen::Index k = 0; k < per; ++k)
      if ((k < 4 && movable[tets(t, k)] < kCorner) || !(state.quality[t] > 0)) movable[tets(t, k)] = kFixed;
  for (int node : fixed_nodes)
    if (node >= 0 && node < num_nodes) movable[node] = kFixed;
  for (int node = 0; node < num_nodes; ++node)
    if (classified && (mesh->node_dim(node) == 0 ||
                      (mesh->node_dim(node) < 3 && mesh->node_entity(node) <= 0)))
      movable[node] = kFixed;
  // A corner carries nodes of its elements (move_node): one that would carry a fixed node stays.
  for (Eigen::Index t = 0; t < tets.rows(); ++t)
    for (int k = 0; k < 4; ++k)
      for (Eigen::Index j = 4; j < per && movable[tets(t, k)] >= kCorner; ++j)
        if (state.order.carry[j][k] > 0 && movable[tets(t, j)] == kFixed) movable[tets(t, k)] = kFixed;

  // The elements below the target, and always the worst ones (within 10% of the smallest q, up
  // to kWorstCap): users compare meshes on the worst element.
  const double threshold = pass_threshold(options.target, report.min_quality_before);
  report.threshold = threshold;
  const std::vector<int> bad = elements_below(state.quality, threshold);
  report.bad_elements = static_cast<int>(bad.size());
  report.patches = count_patches(bad, tets, around);
  detail::SweepSettings settings;
  settings.sweeps = options.sweeps;
  settings.node_steps = options.node_steps;
  // Nodes whose elements are all above the goal are not visited, and a node's ascent stops there.
  settings.goal = std::min(1.0, 2 * threshold);
  settings.threads = options.threads;
  settings.deadline = options.deadline;
  const double tolerance = detail::kOnCadTolerance * model.info.bbox_diagonal;
  // The node-by-node ascent is local, and where it settles depends on the order the nodes join:
  // three schedules run on copies, each letting more nodes join stage by stage (mid-nodes, then
  // interior corners, then boundary corners), from a different start, and the one with the best
  // worst element is kept (the first on a tie). Each wins somewhere (measured worst q, the
  // schedule starting from mid-nodes / interior corners / every node): as1 0.36 / 0.30 / -,
  // rocket 0.25 / 0.31 / 0.12, m6 0.19 (first two) / 0.51.
  const std::vector<std::vector<char>> schedules = {
      {kMid, kCorner, kBoundaryCorner}, {kCorner, kBoundaryCorner}, {kBoundaryCorner}};
  Mesh best_mesh;
  detail::SweepState best_state;
  int best_passes = 0, best_iterations = 0;
  for (size_t i = 0; i < schedules.size(); ++i) {
    Mesh trial_mesh = *mesh;
    detail::SweepState trial_state = state;
    int passes = 0, iterations = 0;
    run_schedule(model, around, movable, schedules[i], options.passes, threshold, settings, tolerance, log,
                 &trial_mesh, &trial_state, &passes, &iterations);
    if (i == 0 || min_of(trial_state.quality) > min_of(best_state.quality)) {
      best_mesh = std::move(trial_mesh);
      best_state = std::move(trial_state);
      best_passes = passes, best_iterations = iterations;
    }
  }
  *mesh = std::move(best_mesh);
  state = std::move(best_state);
  report.passes = best_passes;
  report.iterations = best_iterations;
  report.min_quality_after = min_of(state.quality);
  report.bad_after = static_cast<int>(elements_below(state.quality, threshold).size());
  report.moved_nodes = static_cast<int>(std::count(state.moved.begin(), state.moved.end(), 1));
  report.seconds = watch.seconds();
  return report;
}

}  // namespace

std::vector<double> element_coefficient_quality(const QuadraticTetMesh& mesh, int threads) {
  return detail::initial_sweep_state(mesh, threads).quality;
}

std::vector<double> element_coefficient_quality(const HighOrderTetMesh& mesh, int threads) {
  return detail::initial_sweep_state(mesh, threads).quality;
}

OptimizeReport optimize_quality(const CadModel& model, const std::vector<int>& fixed_nodes,
                                const OptimizeOptions& options, QuadraticTetMesh* mesh, const Log& log) {
  return optimize_mesh(model, fixed_nodes, options, mesh, log);
}

OptimizeReport optimize_quality(const CadModel& model, const std::vector<int>& fixed_nodes,
                                const OptimizeOptions& options, HighOrderTetMesh* mesh, const Log& log) {
  CURVEMESH_VERIFY(options.keep_shape.empty(), Stage::optimize, ExitCode::usage,
                   "optimize: shape targets (keep_shape) are for order 2 only");
  return optimize_mesh(model, fixed_nodes, options, mesh, log);
}

}  // namespace curvemesh
