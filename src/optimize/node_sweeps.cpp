#include "optimize/node_sweeps.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "curvemesh/bezier/bezier.h"
#include "curvemesh/core/parallel.h"
#include "optimize/corner_slide.h"
#include "optimize/node_ascent.h"

namespace curvemesh {
namespace detail {
namespace {

// Nodes per parallel chunk: a node's visit costs tens of microseconds (CAD evaluations included).
constexpr long long kNodeGrain = 16;

// move_node in the whole mesh: a corner (local < 4) carries the other nodes of every element around
// it (first..last) by order.carry x step, each once (a shared node has the same share in each).
template <typename Elements>
void move_in_mesh(const ElementOrder& order, const Elements& tets, const int* first, const int* last, int node,
                  int local, const Eigen::Vector3d& step, Points* nodes) {
  nodes->row(node) += step.transpose();
  if (local >= 4) return;
  std::vector<std::pair<int, double>> carried;
  for (const int* e = first; e != last; ++e) {
    const int corner = local_row(tets, *e, node);
    for (int k = 4; k < order.nodes; ++k)
      if (order.carry[k][corner] > 0) carried.emplace_back(tets(*e, k), order.carry[k][corner]);
  }
  std::sort(carried.begin(), carried.end());
  carried.erase(std::unique(carried.begin(), carried.end()), carried.end());
  for (const auto& [other, share] : carried) nodes->row(other) += share * step.transpose();
}

// Runs the ascent of one node (a corner with the nodes it carries, see move_node); moves the
// nodes and returns whether it moved.
template <typename Elements>
bool ascend_node(const CadModel& model, const Elements& tets, const SweepState& state, const GuardView& guard,
                 const int* first, const int* last, int node, const SweepSettings& settings, NodeMotion* motion,
                 Points* nodes) {
  std::vector<AffineCoefficients> forms;
  forms.reserve(last - first);
  for (const int* e = first; e != last; ++e) {
    const bool relative = !state.stretch_floor.empty() && state.stretch_floor[*e] != kNoStretchFloor;
    forms.push_back(affine_coefficients(state.order, gather_rows(*nodes, tets, *e), local_row(tets, *e, node),
                                        relative ? &state.reference[*e] : nullptr));
    if (relative) forms.back().stretch_floor = state.stretch_floor[*e];
  }
  const Eigen::Vector3d origin = nodes->row(node).transpose();
  double worst = worst_quality(forms, origin, origin);
  if (!(worst > 0)) return false;
  const int local = local_row(tets, *first, node);
  // The straight edge or face a boundary node keeps to the middle of (corners do not slide).
  const NodeSpan span = node_span(state.order, gather_rows(*nodes, tets, *first), local);
  const double reach = 0.25 * shortest_corner_edge(tets, *nodes, first, last);
  // A corner's move also changes the straight tets of its elements, which q does not see.
  const CornerVolumeFloor volume_floor =
      local < 4 ? corner_volume_floor(tets, *nodes, first, last, node) : CornerVolumeFloor{};
  Eigen::Vector3d x = origin;
  bool moved = false;
  for (int step = 0; step < settings.node_steps && worst < settings.goal; ++step) {
    const MotionFrame frame = motion_frame(model, *motion);
    if (frame.tangent.cols() == 0) break;
    double predicted = 0;
    const Eigen::Vector3d d = ascent_direction(forms, origin, x, frame.tangent, kActiveGap, &predicted);
    const double norm = d.norm();
    if (!(norm > 0)) break;
    double s = std::min(predicted, reach / norm);
    bool accepted = false;
    for (int halving = 0; halving < 12 && !accepted; ++halving, s *= 0.5) {
      NodeMotion trial = *motion;
      const std::optional<Eigen::Vector3d> p = moved_position(model, frame, &trial, x, s * d);
      if (!p) continue;
      if (motion->dim != 3 && local >= 4 && !within_span(span, *p)) continue;
      const double value = worst_quality(forms, origin, *p);
      if (value > worst * (1 + 1e-9) && volume_floor.keeps(*p) && keeps_stretch(forms, origin, *p) &&
          inside_trimmed_face(model, trial) &&
          (motion->dim == 3 || keeps_faces(model, guard, {{node, *p, &trial}}, state.faces))) {
        worst = value;
        x = *p;
        *motion = trial;
        accepted = moved = true;
      }
    }
    if (!accepted) break;
  }
  if (moved) move_in_mesh(state.order, tets, first, last, node, local, x - origin, nodes);
  return moved;
}

}  // namespace

template <typename Elements>
std::vector<std::vector<int>> colour_nodes(const std::vector<int>& nodes, const Elements& tets,
                                           const NodeElements& around, int num_nodes) {
  std::vector<int> colour(num_nodes, -1);
  std::vector<std::vector<int>> groups;
  std::vector<char> taken;
  for (int node : nodes) {
    taken.assign(groups.size() + 1, 0);
    for (int i = around.start[node]; i < around.start[node + 1]; ++i)
      for (Eigen::Index k = 0; k < tets.cols(); ++k) {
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

template <typename Mesh>
double element_quality(const ElementOrder& order, const Mesh& mesh, int t) {
  return coefficient_quality(element_coefficients(order, gather_rows(mesh.nodes, mesh.tets, t)));
}

template <typename Mesh>
SweepState initial_sweep_state(const Mesh& mesh, int threads, const std::vector<char>& keep_shape,
                               double stretch_band) {
  SweepState state;
  state.order = make_element_order(mesh_order(mesh));
  const Eigen::Index num_nodes = mesh.nodes.rows();
  state.quality.resize(mesh.tets.rows());
  const bool relative = static_cast<Eigen::Index>(keep_shape.size()) == mesh.tets.rows() && stretch_band > 0 &&
                        state.order.order == 2;
  if (relative) {
    state.reference.resize(mesh.tets.rows());
    state.stretch_floor.assign(mesh.tets.rows(), kNoStretchFloor);
  }
  parallel_for(mesh.tets.rows(), threads, [&](long long begin, long long end) {
    for (long long t = begin; t < end; ++t) {
      state.quality[t] = element_quality(state.order, mesh, static_cast<int>(t));
      if (!relative || !keep_shape[t]) continue;
      const Tet10Nodes lagrange = gather_rows(mesh.nodes, mesh.tets, t);
      state.reference[t] = straight_jacobian_inverse(lagrange);
      const double now = stretch_quality(corner_stretches(lagrange, state.reference[t]));
      state.stretch_floor[t] = now >= stretch_band ? stretch_band : std::max(0.0, now - (1 - stretch_band));
    }
  });
  state.motion.resize(num_nodes);
  state.motion_known.assign(num_nodes, 0);
  state.moved.assign(num_nodes, 0);
  return state;
}

template <typename Mesh>
SweepStats sweep_nodes(const CadModel& model, const NodeElements& around, const std::vector<int>& candidates,
                const SweepSettings& settings, double on_cad_tolerance, Mesh* mesh, SweepState* state) {
  const auto& tets = mesh->tets;
  const int num_nodes = static_cast<int>(mesh->nodes.rows());
  const bool has_params = mesh->node_param.rows() == num_nodes;
  const bool classified = mesh->node_dim.size() == num_nodes;
  // Motions of the candidates, then of the boundary nodes that their boundary corners carry.
  auto compute_motions = [&](const std::vector<int>& which) {
    parallel_for(static_cast<long long>(which.size()), settings.threads, [&](long long begin, long long end) {
      for (long long i = begin; i < end; ++i) {
        const int node = which[i];
        if (state->motion_known[node]) continue;
        const int dim = classified ? mesh->node_dim(node) : 3;
        const Eigen::Vector2d guess = has_params ? Eigen::Vector2d(mesh->node_param.row(node).transpose()) : Eigen::Vector2d::Zero();
        state->motion[node] = node_motion_at(model, dim, classified ? mesh->node_entity(node) : 0,
                                             mesh->nodes.row(node).transpose(), on_cad_tolerance,
                                             has_params ? &guess : nullptr);
        state->motion_known[node] = 1;
      }
    }, kNodeGrain);
  };
  compute_motions(candidates);
  auto is_boundary_corner = [&](int node) {
    if (!state->motion[node] || state->motion[node]->dim == 3 || around.start[node] == around.start[node + 1]) return false;
    return local_row(tets, around.elements[around.start[node]], node) < 4;
  };
  std::vector<int> carried;
  for (int node : candidates)
    if (is_boundary_corner(node)) {
      const std::vector<int> c = carried_boundary_nodes(state->order, tets, mesh->node_dim, around.elements.data() + around.start[node],
                                                        around.elements.data() + around.start[node + 1], node);
      carried.insert(carried.end(), c.begin(), c.end());
    }
  std::sort(carried.begin(), carried.end());
  carried.erase(std::unique(carried.begin(), carried.end()), carried.end());
  compute_motions(carried);
  std::vector<int> nodes;
  for (int node : candidates)
    if (state->motion[node]) nodes.push_back(node);
  const std::vector<std::vector<int>> colours = colour_nodes(nodes, tets, around, num_nodes);
  std::vector<double>& quality = state->quality;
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
  SweepStats stats;
  stats.nodes = static_cast<int>(nodes.size());
  stats.colours = static_cast<int>(colours.size());
  int& visits = stats.visits;
  // A node is visited again only when one of its elements changed since its last visit (stamps
  // count colour groups).
  std::vector<long> element_stamp(tets.rows(), 0), node_stamp(num_nodes, -1);
  long stamp = 0;
  for (int sweep = 0; sweep < settings.sweeps; ++sweep) {
    check_deadline(settings.deadline, settings.stage, "sweep " + std::to_string(sweep + 1));
    const double sweep_start = region_min();
    std::vector<char> node_moved(num_nodes, 0);
    for (const std::vector<int>& group : colours) {
      ++stamp;
      parallel_for(static_cast<long long>(group.size()), settings.threads, [&](long long begin, long long end) {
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
          if (worst >= settings.goal) continue;  // nothing around it to raise
          if (node_stamp[node] >= 0 && changed < node_stamp[node]) continue;  // nothing changed around it
          node_stamp[node] = stamp;
          const GuardView guard{mesh->nodes, mesh->node_param, state->motion};
          if (is_boundary_corner(node)) {
            if (!slide_boundary_corner(model, tets, mesh->node_dim, first, last, node, settings, guard, state,
                                       &mesh->nodes, &node_moved))
              continue;
          } else if (!ascend_node(model, tets, *state, guard, first, last, node, settings, &*state->motion[node],
                                  &mesh->nodes)) {
            continue;
          }
          node_moved[node] = 1;
          for (const int* e = first; e != last; ++e) {
            quality[*e] = element_quality(state->order, *mesh, *e);
            element_stamp[*e] = stamp;
          }
        }
      }, kNodeGrain);
    }
    for (int node : nodes) {
      visits += node_moved[node];
      state->moved[node] |= node_moved[node];
    }
    for (int node : carried) state->moved[node] |= node_moved[node];
    if (region_min() <= sweep_start * (1 + 1e-3)) break;
  }
  // The nodes this call can have moved: its candidates and the boundary nodes their corners carried.
  auto write_param = [&](int node) {
    if (state->moved[node] && state->motion[node] && state->motion[node]->dim < 3)
      mesh->node_param.row(node) = state->motion[node]->param.transpose();
  };
  if (has_params) {
    for (int node : nodes) write_param(node);
    for (int node : carried) write_param(node);
  }
  return stats;
}

#define CURVEMESH_SWEEP_INSTANCES(Mesh)                                                                         \
  template SweepState initial_sweep_state(const Mesh&, int, const std::vector<char>&, double);                \
  template double element_quality(const ElementOrder&, const Mesh&, int);                                     \
  template std::vector<std::vector<int>> colour_nodes(const std::vector<int>&, const decltype(Mesh::tets)&,    \
                                                      const NodeElements&, int);                             \
  template SweepStats sweep_nodes(const CadModel&, const NodeElements&, const std::vector<int>&,              \
                                  const SweepSettings&, double, Mesh*, SweepState*);
CURVEMESH_SWEEP_INSTANCES(QuadraticTetMesh)
CURVEMESH_SWEEP_INSTANCES(HighOrderTetMesh)
#undef CURVEMESH_SWEEP_INSTANCES

}  // namespace detail
}  // namespace curvemesh
