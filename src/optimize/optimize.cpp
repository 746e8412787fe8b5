#include "curvemesh/optimize/optimize.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

#include "curvemesh/curving/local_step.h"
#include "optimize/node_sweeps.h"

namespace curvemesh {
namespace {

// Connected groups of `elements` (sharing a node).
int count_patches(const std::vector<int>& elements, const Tets10& tets, const NodeElements& around) {
  std::vector<int> parent(tets.rows());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  std::vector<char> in(tets.rows(), 0);
  for (int e : elements) in[e] = 1;
  for (int e : elements)
    for (int k = 0; k < 10; ++k) {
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

}  // namespace

std::vector<double> element_coefficient_quality(const QuadraticTetMesh& mesh, int threads) {
  return detail::initial_sweep_state(mesh, threads).quality;
}

OptimizeReport optimize_quality(const CadModel& model, const std::vector<int>& fixed_nodes,
                                const OptimizeOptions& options, QuadraticTetMesh* mesh, const Log& log) {
  Stopwatch watch;
  OptimizeReport report;
  const Tets10& tets = mesh->tets;
  const int num_nodes = static_cast<int>(mesh->nodes.rows());
  const NodeElements around = node_elements(tets, num_nodes);
  detail::SweepState state = detail::initial_sweep_state(*mesh, options.threads);
  const std::vector<double>& quality = state.quality;
  report.min_quality_before = report.min_quality_after = min_of(quality);

  // Which nodes may move at all: mid-nodes, not held back, whose elements are all certified.
  std::vector<char> movable(num_nodes, 1);
  for (Eigen::Index t = 0; t < tets.rows(); ++t)
    for (int k = 0; k < 10; ++k)
      if (k < 4 || !(quality[t] > 0)) movable[tets(t, k)] = 0;
  for (int node : fixed_nodes)
    if (node >= 0 && node < num_nodes) movable[node] = 0;
  for (int node = 0; node < num_nodes; ++node)
    if (mesh->node_dim.size() == num_nodes && (mesh->node_dim(node) == 0 ||
                                               (mesh->node_dim(node) < 3 && mesh->node_entity(node) <= 0)))
      movable[node] = 0;

  // The elements below the target, and always the worst ones (within 10% of the smallest q, up
  // to kWorstCap): users compare meshes on the worst element.
  const double threshold = pass_threshold(options.target, report.min_quality_before);
  report.threshold = threshold;
  detail::SweepSettings settings;
  settings.sweeps = options.sweeps;
  settings.node_steps = options.node_steps;
  // Nodes whose elements are all above the goal are not visited, and a node's ascent stops there.
  settings.goal = std::min(1.0, 2 * threshold);
  settings.threads = options.threads;
  settings.deadline = options.deadline;
  const double tolerance = detail::kOnCadTolerance * model.info.bbox_diagonal;
  for (int pass = 0; pass < options.passes; ++pass) {
    std::vector<int> bad;
    for (Eigen::Index t = 0; t < tets.rows(); ++t)
      if (quality[t] > 0 && quality[t] < threshold) bad.push_back(static_cast<int>(t));
    if (pass == 0) {
      report.bad_elements = static_cast<int>(bad.size());
      report.patches = count_patches(bad, tets, around);
    }
    if (bad.empty()) break;
    // The movable nodes of the bad elements and of the elements sharing a node with them: those
    // neighbours' nodes make room for the bad elements' ones.
    std::vector<char> in_region(tets.rows(), 0);
    for (int e : bad)
      for (int k = 0; k < 10; ++k) {
        const int node = tets(e, k);
        for (int i = around.start[node]; i < around.start[node + 1]; ++i) in_region[around.elements[i]] = 1;
      }
    std::vector<int> nodes;
    for (Eigen::Index t = 0; t < tets.rows(); ++t)
      if (in_region[t])
        for (int k = 4; k < 10; ++k)
          if (movable[tets(t, k)]) nodes.push_back(tets(t, k));
    std::sort(nodes.begin(), nodes.end());
    nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
    const double before = min_of(quality);
    const detail::SweepStats sweep = detail::sweep_nodes(model, around, nodes, settings, tolerance, mesh, &state);
    report.iterations += sweep.visits;
    report.passes = pass + 1;
    std::ostringstream os;
    os << "optimize: pass " << pass + 1 << ": " << bad.size() << " element(s) below " << threshold << ", "
       << sweep.nodes << " node(s) in " << sweep.colours << " colour(s), " << sweep.visits << " move(s); worst "
       << before << " -> " << min_of(quality);
    log.verbose(os.str());
    if (sweep.visits == 0) break;
  }
  report.min_quality_after = min_of(quality);
  report.bad_after = static_cast<int>(std::count_if(quality.begin(), quality.end(), [&](double q) { return q < threshold; }));
  report.moved_nodes = static_cast<int>(std::count(state.moved.begin(), state.moved.end(), 1));
  report.seconds = watch.seconds();
  return report;
}

}  // namespace curvemesh
