#include "curvemesh/optimize/optimize.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

#include "curvemesh/core/parallel.h"
#include "curvemesh/curving/local_step.h"
#include "curvemesh/bezier/bezier.h"
#include "optimize/node_ascent.h"
#include "optimize/node_motion.h"

namespace curvemesh {
namespace {

using detail::AffineCoefficients;
using detail::NodeMotion;

// A boundary node counts as on the CAD within this share of the model's diagonal (the regression
// checks 1e-9); a node farther away was held back by curving and does not move.
constexpr double kOnCadTolerance = 1e-9;
// A boundary mid-node stays within the middle of its edge: its projection on the chord at a fraction
// in [kMidRange, 1 - kMidRange]. Sliding farther bends the curved face away from the CAD between the
// nodes (the face deviation grows) for little quality.
constexpr double kMidRange = 0.3;
// Coefficient ratios within this relative gap of the smallest are ascended together.
constexpr double kActiveGap = 0.02;
// Nodes per parallel chunk: a node's visit costs tens of microseconds (CAD evaluations included).
constexpr long long kNodeGrain = 16;

int local_row(const Tets10& tets, int t, int node) {
  for (int k = 0; k < 10; ++k)
    if (tets(t, k) == node) return k;
  return -1;
}

// The node's two edge corners (for a mid-node), from any element using it.
std::pair<int, int> edge_corners(const Tets10& tets, int t, int local) {
  return {tets(t, kTetEdge[local - 4][0]), tets(t, kTetEdge[local - 4][1])};
}

struct NodeWork {
  const CadModel& model;
  const Tets10& tets;
  const NodeElements& around;
  const OptimizeOptions& options;
  double goal = 1;  // the ascent stops once the smallest quality around the node reaches it
};

// Runs the ascent of one node; moves mesh->nodes.row(node) and returns whether it moved.
bool optimise_node(const NodeWork& w, int node, NodeMotion* motion, Points* nodes) {
  const int* first = w.around.elements.data() + w.around.start[node];
  const int* last = w.around.elements.data() + w.around.start[node + 1];
  std::vector<AffineCoefficients> forms;
  forms.reserve(last - first);
  for (const int* e = first; e != last; ++e) forms.push_back(detail::affine_coefficients(*nodes, w.tets, *e, local_row(w.tets, *e, node)));
  const Eigen::Vector3d origin = nodes->row(node).transpose();
  double worst = detail::worst_quality(forms, origin, origin);
  if (!(worst > 0)) return false;
  const int local = local_row(w.tets, *first, node);
  const auto [a, b] = edge_corners(w.tets, *first, local);
  const Eigen::Vector3d xa = nodes->row(a).transpose(), chord = nodes->row(b).transpose() - xa;
  const double reach = 0.25 * shortest_corner_edge(w.tets, *nodes, first, last);
  Eigen::Vector3d x = origin;
  bool moved = false;
  for (int step = 0; step < w.options.node_steps && worst < w.goal; ++step) {
    const detail::MotionFrame frame = detail::motion_frame(w.model, *motion);
    const Eigen::MatrixXd& tangent = frame.tangent;
    if (tangent.cols() == 0) break;
    double predicted = 0;
    const Eigen::Vector3d d =
        detail::ascent_direction(forms, origin, x, tangent, kActiveGap, &predicted);
    const double norm = d.norm();
    if (!(norm > 0)) break;
    double s = std::min(predicted, reach / norm);
    bool accepted = false;
    for (int halving = 0; halving < 12 && !accepted; ++halving, s *= 0.5) {
      NodeMotion trial = *motion;
      const std::optional<Eigen::Vector3d> p = detail::moved_position(w.model, frame, &trial, x, s * d);
      if (!p) continue;
      if (motion->dim != 3) {
        const double along = (*p - xa).dot(chord) / chord.squaredNorm();
        if (along < kMidRange || along > 1 - kMidRange) continue;
      }
      const double value = detail::worst_quality(forms, origin, *p);
      if (value > worst * (1 + 1e-9) && detail::inside_trimmed_face(w.model, trial)) {
        worst = value;
        x = *p;
        *motion = trial;
        accepted = moved = true;
      }
    }
    if (!accepted) break;
  }
  if (moved) nodes->row(node) = x.transpose();
  return moved;
}

// Greedy colouring in increasing node order: two nodes sharing an element get different colours.
std::vector<std::vector<int>> colour_nodes(const std::vector<int>& nodes, const Tets10& tets, const NodeElements& around,
                                           int num_nodes) {
  std::vector<int> colour(num_nodes, -1);
  std::vector<std::vector<int>> groups;
  std::vector<char> taken;
  for (int node : nodes) {
    taken.assign(groups.size() + 1, 0);
    for (int i = around.start[node]; i < around.start[node + 1]; ++i)
      for (int k = 0; k < 10; ++k) {
        const int c = colour[tets(around.elements[i], k)];
        if (c >= 0) taken[c] = 1;
      }
    const int c = static_cast<int>(std::find(taken.begin(), taken.end(), 0) - taken.begin());
    if (c == static_cast<int>(groups.size())) groups.emplace_back();
    groups[c].push_back(node);
    colour[node] = c;
  }
  return groups;
}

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

double coefficient_quality_of(const QuadraticTetMesh& mesh, int t) {
  const TetJacobianCoefficients n = tet_jacobian_bezier(tet_lagrange_to_bezier(gather_tet(mesh.nodes, mesh.tets, t)));
  return detail::coefficient_quality(Eigen::Map<const Eigen::Matrix<double, 20, 1>>(n.data()));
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
  std::vector<double> q(mesh.tets.rows());
  parallel_for(mesh.tets.rows(), threads, [&](long long begin, long long end) {
    for (long long t = begin; t < end; ++t) q[t] = coefficient_quality_of(mesh, static_cast<int>(t));
  });
  return q;
}

OptimizeReport optimize_quality(const CadModel& model, const std::vector<int>& fixed_nodes,
                                const OptimizeOptions& options, QuadraticTetMesh* mesh, const Log& log) {
  Stopwatch watch;
  OptimizeReport report;
  const Tets10& tets = mesh->tets;
  const int num_nodes = static_cast<int>(mesh->nodes.rows());
  const NodeElements around = node_elements(tets, num_nodes);
  std::vector<double> quality = element_coefficient_quality(*mesh, options.threads);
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

  const double tolerance = kOnCadTolerance * model.info.bbox_diagonal;
  const bool has_params = mesh->node_param.rows() == num_nodes;
  std::vector<std::optional<NodeMotion>> motion(num_nodes);
  std::vector<char> motion_known(num_nodes, 0), moved(num_nodes, 0);
  // Nodes whose elements are all above this are not visited, and a node's ascent stops there.
  NodeWork work{model, tets, around, options};
  // The elements below the target, and always the worst ones (within 10% of the smallest q, up
  // to kWorstCap): users compare meshes on the worst element.
  const double threshold = pass_threshold(options.target, report.min_quality_before);
  report.threshold = threshold;
  // Nodes whose elements are all above the goal are not visited, and a node's ascent stops there.
  const double goal = std::min(1.0, 2 * threshold);
  work.goal = goal;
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
    Stopwatch motion_watch;
    parallel_for(static_cast<long long>(nodes.size()), options.threads, [&](long long begin, long long end) {
      for (long long i = begin; i < end; ++i) {
        const int node = nodes[i];
        if (motion_known[node]) continue;
        const int dim = mesh->node_dim.size() == num_nodes ? mesh->node_dim(node) : 3;
        const Eigen::Vector2d guess = has_params ? Eigen::Vector2d(mesh->node_param.row(node).transpose()) : Eigen::Vector2d::Zero();
        motion[node] = detail::node_motion_at(model, dim, mesh->node_entity(node), mesh->nodes.row(node).transpose(),
                                              tolerance, has_params ? &guess : nullptr);
        motion_known[node] = 1;
      }
    }, kNodeGrain);
    nodes.erase(std::remove_if(nodes.begin(), nodes.end(), [&](int node) { return !motion[node]; }), nodes.end());
    const double motion_seconds = motion_watch.seconds();
    const std::vector<std::vector<int>> colours = colour_nodes(nodes, tets, around, num_nodes);
    // The elements whose quality the moves can change.
    std::vector<char> touched(tets.rows(), 0);
    for (int node : nodes)
      for (int i = around.start[node]; i < around.start[node + 1]; ++i) touched[around.elements[i]] = 1;
    std::vector<int> region;
    for (Eigen::Index t = 0; t < tets.rows(); ++t)
      if (touched[t]) region.push_back(static_cast<int>(t));
    auto region_min = [&] {
      double m = std::numeric_limits<double>::infinity();
      for (int e : region) m = std::min(m, quality[e]);
      return m;
    };
    const double before = region_min();
    int visits = 0;
    // A node is visited again only when one of its elements changed since its last visit (stamps
    // count colour groups).
    std::vector<long> element_stamp(tets.rows(), 0), node_stamp(num_nodes, -1);
    long stamp = 0;
    for (int sweep = 0; sweep < options.sweeps; ++sweep) {
      check_deadline(options.deadline, Stage::optimize, "pass " + std::to_string(pass + 1));
      const double sweep_start = region_min();
      std::vector<char> node_moved(num_nodes, 0);
      for (const std::vector<int>& group : colours) {
        ++stamp;
        parallel_for(static_cast<long long>(group.size()), options.threads, [&](long long begin, long long end) {
          // The nodes of one colour share no element: each updates only its own elements.
          for (long long i = begin; i < end; ++i) {
            const int node = group[i];
            const int* first = around.elements.data() + around.start[node];
            const int* last = around.elements.data() + around.start[node + 1];
            double worst = std::numeric_limits<double>::infinity();
            long changed = 0;
            for (const int* e = first; e != last; ++e) {
              worst = std::min(worst, quality[*e]);
              changed = std::max(changed, element_stamp[*e]);
            }
            if (worst >= goal) continue;  // nothing around it to raise
            if (node_stamp[node] >= 0 && changed < node_stamp[node]) continue;  // nothing changed around it
            node_stamp[node] = stamp;
            if (!optimise_node(work, node, &*motion[node], &mesh->nodes)) continue;
            node_moved[node] = 1;
            for (const int* e = first; e != last; ++e) {
              quality[*e] = coefficient_quality_of(*mesh, *e);
              element_stamp[*e] = stamp;
            }
          }
        }, kNodeGrain);
      }
      for (int node : nodes)
        if (node_moved[node]) {
          moved[node] = 1;
          ++visits;
        }
      if (region_min() <= sweep_start * (1 + 1e-3)) break;
    }
    report.iterations += visits;
    report.passes = pass + 1;
    std::ostringstream os;
    os << "optimize: pass " << pass + 1 << ": " << bad.size() << " element(s) below " << threshold << ", "
       << nodes.size() << " node(s) in " << colours.size() << " colour(s), " << visits << " move(s); worst "
       << before << " -> " << region_min() << " (CAD parameters " << motion_seconds << " s)";
    log.verbose(os.str());
    if (visits == 0) break;
  }
  if (has_params)
    for (int node = 0; node < num_nodes; ++node)
      if (moved[node] && motion[node] && motion[node]->dim < 3) mesh->node_param.row(node) = motion[node]->param.transpose();
  report.min_quality_after = min_of(quality);
  report.bad_after = static_cast<int>(std::count_if(quality.begin(), quality.end(), [&](double q) { return q < threshold; }));
  report.moved_nodes = static_cast<int>(std::count(moved.begin(), moved.end(), 1));
  report.seconds = watch.seconds();
  return report;
}

}  // namespace curvemesh
