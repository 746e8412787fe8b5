#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "curvemesh/core/parallel.h"
#include "curvemesh/optimize/optimize.h"
#include "optimize/node_ascent.h"
#include "optimize/node_sweeps.h"

namespace curvemesh {
namespace {

using detail::AffineCoefficients;

// The largest s in [0, 1] such that every element of `forms` keeps q >= floor at origin + s d:
// for each pair (k, j) of coefficients, N_k(s) - floor N_j(s) >= 0 is affine in s.
double largest_pull(const std::vector<AffineCoefficients>& forms, const Eigen::Vector3d& d, double floor) {
  double s = 1;
  for (const AffineCoefficients& e : forms) {
    const Eigen::VectorXd n0 = e.base, n1 = e.slope * d;
    const Eigen::Index n = n0.size();
    for (Eigen::Index k = 0; k < n; ++k)
      for (Eigen::Index j = 0; j < n; ++j) {
        const double c0 = n0(k) - floor * n0(j), c1 = n1(k) - floor * n1(j);
        if (c1 >= 0) continue;
        s = std::min(s, std::max(0.0, c0) / -c1);
      }
  }
  return s;
}

// Where a target may slide to: the node's CAD entity, and its straight edge or face (the middle of
// which a boundary node stays in, as in the quality optimisation).
struct TargetFreedom {
  detail::NodeMotion motion;  // at the target
  detail::NodeSpan span;
  double length = 0;          // the span's first side
};
// Trial steps of a target along the CAD, as fractions of the chord, largest first.
constexpr double kTargetSteps[] = {0.2, 0.1, 0.05, 0.025, 0.0125};

// Slides `target` along its CAD entity (pattern search over the directions of its tangent plane or
// line) to where the node's elements would be best with the node there, the other nodes as they
// are: a parametric target can fold them whatever the other nodes do (two CAD curves meeting at a
// small angle, a curve bulging across a thin face), until q there reaches `level`. q at the target
// is continuous (negative: the smallest coefficient), unlike the share of the way the node can go,
// which is 0 over a whole region. Once q there is >= `level`, the node can go all the way (q is
// quasi-concave along the straight path: each coefficient is affine in it). Returns the largest
// pull keeping `level` to the target kept.
double slide_target(const CadModel& model, const std::vector<AffineCoefficients>& forms, const Eigen::Vector3d& origin,
                    double level, TargetFreedom* freedom, RepairTarget* target) {
  double at_target = detail::worst_quality(forms, origin, target->position);
  const double length = freedom->length;
  for (const double fraction : kTargetSteps) {
    for (bool improved = true; improved && at_target < level;) {
      improved = false;
      const detail::MotionFrame frame = detail::motion_frame(model, freedom->motion);
      const Eigen::MatrixXd& t = frame.tangent;
      std::vector<Eigen::Vector3d> directions;
      for (int k = 0; k < t.cols(); ++k) directions.push_back(t.col(k));
      if (t.cols() == 2) {
        directions.push_back((t.col(0) + t.col(1)).normalized());
        directions.push_back((t.col(0) - t.col(1)).normalized());
      }
      for (const Eigen::Vector3d& direction : directions)
        for (const double sign : {1.0, -1.0}) {
          detail::NodeMotion trial = freedom->motion;
          const std::optional<Eigen::Vector3d> p =
              detail::moved_position(model, frame, &trial, target->position, sign * fraction * length * direction);
          if (!p || !detail::within_span(freedom->span, *p)) continue;
          const double value = detail::worst_quality(forms, origin, *p);
          if (value <= at_target + 1e-12 * std::abs(at_target) || !detail::inside_trimmed_face(model, trial)) continue;
          at_target = value;
          target->position = *p;
          target->param = trial.param;
          freedom->motion = trial;
          improved = true;
        }
    }
  }
  return largest_pull(forms, target->position - origin, level);
}

// Moves `target.node` toward its target as far as largest_pull allows, after sliding the target
// (when `freedom` is given). Returns the share of the distance to the (slid) target covered; 1:
// it is there.
template <typename Elements>
double pull_node(const CadModel& model, const detail::ElementOrder& order, const Elements& tets,
                 const NodeElements& around, double floor, TargetFreedom* freedom, RepairTarget* target, Points* nodes,
                 std::vector<double>* quality) {
  const int* first = around.elements.data() + around.start[target->node];
  const int* last = around.elements.data() + around.start[target->node + 1];
  std::vector<AffineCoefficients> forms;
  double worst = std::numeric_limits<double>::infinity();
  for (const int* e = first; e != last; ++e) {
    forms.push_back(detail::affine_coefficients(order, detail::gather_rows(*nodes, tets, *e),
                                                detail::local_row(tets, *e, target->node)));
    worst = std::min(worst, (*quality)[*e]);
  }
  if (!(worst > 0)) return 0;
  const Eigen::Vector3d origin = nodes->row(target->node).transpose();
  const double level = std::min(worst, floor);
  // A target slides until the node's elements would keep the level there (measured: sliding on
  // until they reach the floor whatever they have now moved hammer's targets farther, min S_J
  // 0.47 -> 0.22).
  const double s = freedom ? slide_target(model, forms, origin, level, freedom, target)
                           : largest_pull(forms, target->position - origin, level);
  if (!(s > 0)) return 0;
  nodes->row(target->node) = (s >= 1 ? target->position : Eigen::Vector3d(origin + s * (target->position - origin))).transpose();
  return s;
}

// The freedom of each target's node: on a CAD edge or face with known parameters, not a corner.
template <typename Mesh>
std::vector<std::optional<TargetFreedom>> target_freedoms(const CadModel& model, const detail::ElementOrder& order,
                                                         const Mesh& mesh, const NodeElements& around,
                                                         const std::vector<RepairTarget>& targets) {
  std::vector<std::optional<TargetFreedom>> result(targets.size());
  if (mesh.node_dim.size() != mesh.nodes.rows()) return result;
  for (size_t i = 0; i < targets.size(); ++i) {
    const int node = targets[i].node;
    const int dim = mesh.node_dim(node), entity = mesh.node_entity(node);
    if ((dim != 1 && dim != 2) || entity <= 0 || around.start[node] == around.start[node + 1]) continue;
    const int t = around.elements[around.start[node]];
    const int local = detail::local_row(mesh.tets, t, node);
    if (local < 4) continue;
    TargetFreedom f;
    f.motion.dim = dim;
    f.motion.entity = entity;
    f.motion.param = targets[i].param;
    try {
      if (dim == 1) f.motion.range = edge_range(model, entity);
    } catch (const Error&) {
      continue;
    }
    f.span = detail::node_span(order, detail::gather_rows(mesh.nodes, mesh.tets, t), local);
    f.length = (f.span.x[1] - f.span.x[0]).norm();
    if (f.span.corners > 0 && f.length > 0) result[i] = f;
  }
  return result;
}

template <typename Mesh>
RepairReport repair_mesh(const CadModel& model, std::vector<RepairTarget> targets, const RepairOptions& options,
                         Mesh* mesh, const Log& log) {
  Stopwatch watch;
  RepairReport report;
  report.targets = static_cast<int>(targets.size());
  const auto& tets = mesh->tets;
  const int num_nodes = static_cast<int>(mesh->nodes.rows());
  const NodeElements around = node_elements(tets, num_nodes);
  detail::SweepState state = detail::initial_sweep_state(*mesh, options.threads);
  std::vector<std::optional<TargetFreedom>> freedom;
  if (options.slide_targets && mesh->node_param.rows() == num_nodes) freedom = target_freedoms(model, state.order, *mesh, around, targets);
  freedom.resize(targets.size());
  auto gap_of = [&](const RepairTarget& t) { return (mesh->nodes.row(t.node).transpose() - t.position).norm(); };
  std::vector<char> pending(num_nodes, 0);
  std::vector<int> left;  // indices into targets, in the targets' order
  for (size_t i = 0; i < targets.size(); ++i) {
    report.gap_before = std::max(report.gap_before, gap_of(targets[i]));
    pending[targets[i].node] = 1;
    left.push_back(static_cast<int>(i));
  }
  detail::SweepSettings settings;
  settings.sweeps = options.sweeps;
  settings.node_steps = options.node_steps;
  settings.goal = 1;
  settings.threads = options.threads;
  settings.deadline = options.deadline;
  settings.stage = Stage::curving;
  const double on_cad = detail::kOnCadTolerance * model.info.bbox_diagonal;
  const bool has_params = mesh->node_param.rows() == num_nodes;
  const bool classified = mesh->node_dim.size() == num_nodes;
  const double floor = options.floor;
  for (int round = 0; round < options.rounds && !left.empty(); ++round) {
    check_deadline(options.deadline, Stage::curving, "repair round " + std::to_string(round + 1));
    report.rounds = round + 1;
    // Pull: the nodes of one colour share no element.
    std::vector<int> nodes;
    for (int i : left) nodes.push_back(targets[i].node);
    std::vector<int> target_of(num_nodes, -1);
    for (int i : left) target_of[targets[i].node] = i;
    std::vector<double> covered(targets.size(), 0), distance(targets.size(), 0);
    for (const std::vector<int>& group : detail::colour_nodes(nodes, tets, around, num_nodes))
      parallel_for(static_cast<long long>(group.size()), options.threads, [&](long long begin, long long end) {
        for (long long g = begin; g < end; ++g) {
          const int i = target_of[group[g]];
          covered[i] = pull_node(model, state.order, tets, around, floor, freedom[i] ? &*freedom[i] : nullptr, &targets[i],
                                 &mesh->nodes, &state.quality);
          distance[i] = gap_of(targets[i]) / std::max(1e-300, 1 - covered[i]);  // before the pull
          for (int a = around.start[group[g]]; a < around.start[group[g] + 1]; ++a)
            state.quality[around.elements[a]] = detail::element_quality(state.order, *mesh, around.elements[a]);
        }
      }, 16);
    std::vector<int> still;
    double before = 0, after = 0;  // the distance to the (slid) targets, before and after the pull
    for (int i : left) {
      before += covered[i] >= 1 ? 0 : distance[i];
      after += covered[i] >= 1 ? 0 : gap_of(targets[i]);
      if (covered[i] < 1) {
        still.push_back(i);
        continue;
      }
      pending[targets[i].node] = 0;
      state.motion_known[targets[i].node] = 0;  // on the CAD now: it may slide
      if (has_params) mesh->node_param.row(targets[i].node) = targets[i].param.transpose();
      ++report.reached;
    }
    const bool progress = still.size() < left.size() || after < 0.95 * before;
    left.swap(still);
    std::ostringstream os;
    os << "repair: round " << round + 1 << ": " << report.reached << " of " << report.targets
       << " node(s) on their target, remaining gap " << after;
    if (left.empty() || !progress) {
      for (int i : left)
        os << "; node " << targets[i].node << " (dim " << (classified ? mesh->node_dim(targets[i].node) : 3) << ") "
           << covered[i] << " of the way";
      log.verbose(os.str());
      break;
    }
    // Make room: the nodes of the elements around those left and of their neighbours ascend.
    std::vector<char> near(tets.rows(), 0);
    for (int i : left)
      for (int a = around.start[targets[i].node]; a < around.start[targets[i].node + 1]; ++a) {
        const int e = around.elements[a];
        for (Eigen::Index k = 0; k < tets.cols(); ++k)
          for (int b = around.start[tets(e, k)]; b < around.start[tets(e, k) + 1]; ++b) near[around.elements[b]] = 1;
      }
    std::vector<int> candidates;
    for (Eigen::Index t = 0; t < tets.rows(); ++t)
      if (near[t])
        for (Eigen::Index k = 0; k < tets.cols(); ++k) {
          const int node = tets(t, k);
          const int dim = classified ? mesh->node_dim(node) : 3;
          // Corners move only inside the volume: boundary corners sliding on the CAD here
          // (corner_slide.h) spared solid56 its second surface attempt, but left block_533f with
          // nodes off the CAD after three, and rocket's worst element at 0.27 instead of 0.31.
          if (pending[node] || (k < 4 && dim != 3) || dim == 0 || (dim < 3 && mesh->node_entity(node) <= 0)) continue;
          candidates.push_back(node);
        }
    std::sort(candidates.begin(), candidates.end());
    candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
    const detail::SweepStats sweep = detail::sweep_nodes(model, around, candidates, settings, on_cad, mesh, &state);
    os << "; " << sweep.visits << " move(s) of " << sweep.nodes << " node(s) around them";
    log.verbose(os.str());
  }
  // The nodes that reached their targets are on the CAD (and may have slid along it since).
  for (int i : left) {
    report.gap_after = std::max(report.gap_after, gap_of(targets[i]));
    report.unreached.push_back(targets[i].node);
  }
  report.moved_nodes = static_cast<int>(std::count(state.moved.begin(), state.moved.end(), 1));
  report.min_quality_after = state.quality.empty() ? 1.0 : *std::min_element(state.quality.begin(), state.quality.end());
  report.seconds = watch.seconds();
  return report;
}

}  // namespace

RepairReport repair_boundary(const CadModel& model, std::vector<RepairTarget> targets, const RepairOptions& options,
                             QuadraticTetMesh* mesh, const Log& log) {
  return repair_mesh(model, std::move(targets), options, mesh, log);
}

RepairReport repair_boundary(const CadModel& model, std::vector<RepairTarget> targets, const RepairOptions& options,
                             HighOrderTetMesh* mesh, const Log& log) {
  return repair_mesh(model, std::move(targets), options, mesh, log);
}

}  // namespace curvemesh
