#include "optimize/corner_slide.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>

#include "curvemesh/curving/local_step.h"
#include "optimize/node_ascent.h"
#include "optimize/relative_quality.h"

namespace curvemesh {
namespace detail {
namespace {

// Central-difference step of the slide, times the shortest corner edge around the corner: the move
// is smooth (CAD points), so the truncation error is ~1e-8 relative and the rounding ~1e-12.
constexpr double kDifferenceStep = 1e-4;

// Six times the signed volume of the straight tet whose corner `corner` (0..3) is at x and whose
// other corners are `others` (corners corner+1, corner+2, corner+3 mod 4): the sign is the tet's own.
double corner_volume(const std::array<Eigen::Vector3d, 3>& others, const Eigen::Vector3d& x, int corner) {
  const double v = (others[0] - x).dot((others[1] - x).cross(others[2] - x));
  return corner % 2 == 0 ? v : -v;
}

// What the corner carries: per carried node, its share of the corner's step and whether it is on
// the boundary (then moved onto its CAD entity); per element around the corner, its rows that move.
struct Carried {
  std::vector<int> node;
  std::vector<double> share;
  std::vector<char> boundary;
  std::vector<std::vector<std::pair<int, int>>> rows;  // (row, index into node; -1: the corner itself)
};

template <typename Elements>
Carried carried_by(const ElementOrder& order, const Elements& tets, const Tags& node_dim, const int* first,
                   const int* last, int node) {
  Carried c;
  for (const int* e = first; e != last; ++e) {
    const int corner = local_row(tets, *e, node);
    std::vector<std::pair<int, int>> rows = {{corner, -1}};
    for (int k = 4; k < order.nodes; ++k) {
      const int weight = order.lattice[static_cast<std::size_t>(k)][static_cast<std::size_t>(corner)];
      if (weight == 0) continue;
      const int other = tets(*e, k);
      auto it = std::find(c.node.begin(), c.node.end(), other);
      if (it == c.node.end()) {
        const bool boundary = node_dim(other) < 3;
        c.node.push_back(other);
        // A boundary node follows the straight position its lattice weight gives; an interior one
        // keeps its control point (order.carry), as for an interior corner.
        c.share.push_back(boundary ? static_cast<double>(weight) / order.order : order.carry[k][corner]);
        c.boundary.push_back(boundary);
        it = c.node.end() - 1;
      }
      rows.emplace_back(k, static_cast<int>(it - c.node.begin()));
    }
    c.rows.push_back(std::move(rows));
  }
  return c;
}

// Where the corner and the nodes it carries are during the slide.
struct SlideState {
  Eigen::Vector3d corner;
  NodeMotion corner_motion;
  std::vector<Eigen::Vector3d> x;   // per carried node
  std::vector<NodeMotion> motion;   // per carried node (used for the boundary ones)
};

// The frames of the corner (first) and of each carried node at `s`.
std::vector<MotionFrame> slide_frames(const CadModel& model, const Carried& c, const SlideState& s) {
  std::vector<MotionFrame> frames = {motion_frame(model, s.corner_motion)};
  for (std::size_t i = 0; i < c.node.size(); ++i)
    frames.push_back(c.boundary[i] ? motion_frame(model, s.motion[i]) : MotionFrame{});
  return frames;
}

// The slide from `from` by `step` (a tangent vector at the corner), or empty when a node would
// leave its CAD entity's range or the evaluation fails.
std::optional<SlideState> slide_by(const CadModel& model, const Carried& c, const std::vector<MotionFrame>& frames,
                                   const SlideState& from, const Eigen::Vector3d& step) {
  SlideState to = from;
  const std::optional<Eigen::Vector3d> p = moved_position(model, frames[0], &to.corner_motion, from.corner, step);
  if (!p) return std::nullopt;
  to.corner = *p;
  const Eigen::Vector3d d = to.corner - from.corner;
  for (std::size_t i = 0; i < c.node.size(); ++i) {
    if (!c.boundary[i]) {
      to.x[i] = from.x[i] + c.share[i] * d;
      continue;
    }
    const std::optional<Eigen::Vector3d> q = moved_position(model, frames[i + 1], &to.motion[i], from.x[i], c.share[i] * d);
    if (!q) return std::nullopt;
    to.x[i] = *q;
  }
  return to;
}

// The corner and the boundary nodes it carries at s, for the face guard.
std::vector<TrialNode> trial_nodes(int node, const Carried& c, const SlideState& s) {
  std::vector<TrialNode> trial = {{node, s.corner, &s.corner_motion}};
  for (std::size_t i = 0; i < c.node.size(); ++i)
    if (c.boundary[i]) trial.push_back({c.node[i], s.x[i], &s.motion[i]});
  return trial;
}

bool inside_trimmed_faces(const CadModel& model, const Carried& c, const SlideState& s) {
  if (!inside_trimmed_face(model, s.corner_motion)) return false;
  for (std::size_t i = 0; i < c.node.size(); ++i)
    if (c.boundary[i] && !inside_trimmed_face(model, s.motion[i])) return false;
  return true;
}

}  // namespace

bool CornerVolumeFloor::keeps(const Eigen::Vector3d& p) const {
  for (std::size_t i = 0; i < opposite.size(); ++i)
    if (!(corner_volume(opposite[i], p, corner[i]) >= min_volume[i])) return false;
  return true;
}

template <typename Elements>
CornerVolumeFloor corner_volume_floor(const Elements& tets, const Points& nodes, const int* first, const int* last,
                                      int node) {
  CornerVolumeFloor floor;
  const Eigen::Vector3d x = nodes.row(node).transpose();
  for (const int* e = first; e != last; ++e) {
    const int i = local_row(tets, *e, node);
    std::array<Eigen::Vector3d, 4> c;
    for (int k = 0; k < 4; ++k) c[k] = nodes.row(tets(*e, k)).transpose();
    floor.corner.push_back(i);
    floor.opposite.push_back({c[(i + 1) % 4], c[(i + 2) % 4], c[(i + 3) % 4]});
    floor.min_volume.push_back(0.5 * corner_volume(floor.opposite.back(), x, i));
  }
  return floor;
}

template <typename Elements>
std::vector<int> carried_boundary_nodes(const ElementOrder& order, const Elements& tets, const Tags& node_dim,
                                        const int* first, const int* last, int node) {
  const Carried c = carried_by(order, tets, node_dim, first, last, node);
  std::vector<int> result;
  for (std::size_t i = 0; i < c.node.size(); ++i)
    if (c.boundary[i]) result.push_back(c.node[i]);
  std::sort(result.begin(), result.end());
  return result;
}

template <typename Elements>
bool slide_boundary_corner(const CadModel& model, const Elements& tets, const Tags& node_dim, const int* first,
                           const int* last, int node, const SweepSettings& settings, const GuardView& guard,
                           SweepState* state, Points* nodes, std::vector<char>* moved) {
  const ElementOrder& order = state->order;
  const Carried c = carried_by(order, tets, node_dim, first, last, node);
  SlideState now;
  now.corner = nodes->row(node).transpose();
  now.corner_motion = *state->motion[node];
  now.x.resize(c.node.size());
  now.motion.resize(c.node.size());
  for (std::size_t i = 0; i < c.node.size(); ++i) {
    now.x[i] = nodes->row(c.node[i]).transpose();
    if (!c.boundary[i]) continue;
    if (!state->motion[c.node[i]] || state->motion[c.node[i]]->dim == 3) return false;
    now.motion[i] = *state->motion[c.node[i]];
  }
  const int count = static_cast<int>(last - first);
  std::vector<ElementPoints> base;
  for (const int* e = first; e != last; ++e) base.push_back(gather_rows(*nodes, tets, *e));
  const bool relative = !state->stretch_floor.empty();
  auto points_at = [&](int e, const SlideState& s) {
    ElementPoints x = base[e];
    for (const auto& [row, i] : c.rows[e]) x.row(row) = (i < 0 ? s.corner : s.x[i]).transpose();
    return x;
  };
  auto has_stretch = [&](int e) { return relative && state->stretch_floor[first[e]] != kNoStretchFloor; };
  // The exact smallest q around the corner at s, or -inf when s breaks a constraint: a stretch
  // floor, or a carried boundary node outside the middle of its straight edge or face.
  auto worst_at = [&](const SlideState& s) {
    double worst = std::numeric_limits<double>::infinity();
    for (int e = 0; e < count; ++e) {
      const ElementPoints x = points_at(e, s);
      for (const auto& [row, i] : c.rows[e])
        if (i >= 0 && c.boundary[i] && !within_span(node_span(order, x, row), s.x[i]))
          return -std::numeric_limits<double>::infinity();
      if (has_stretch(e) &&
          !(stretch_quality(corner_stretches(Tet10Nodes(x), state->reference[first[e]])) >= state->stretch_floor[first[e]]))
        return -std::numeric_limits<double>::infinity();
      worst = std::min(worst, coefficient_quality(element_coefficients(order, x)));
    }
    return worst;
  };
  double worst = worst_at(now);
  if (!(worst > 0)) return false;
  const CornerVolumeFloor volume_floor = corner_volume_floor(tets, *nodes, first, last, node);
  const double edge = shortest_corner_edge(tets, *nodes, first, last);
  const double reach = 0.25 * edge, h = kDifferenceStep * edge;
  bool any = false;
  for (int step = 0; step < settings.node_steps && worst < settings.goal; ++step) {
    const std::vector<MotionFrame> frames = slide_frames(model, c, now);
    const Eigen::MatrixXd& tangent = frames[0].tangent;
    if (tangent.cols() == 0) break;
    // The affine model of every element's coefficients (and stretches) in the corner's step, by
    // central differences along the tangent directions.
    std::vector<AffineCoefficients> forms(count);
    for (int e = 0; e < count; ++e) {
      const ElementPoints x = points_at(e, now);
      forms[e].base = element_coefficients(order, x);
      forms[e].slope = Eigen::MatrixXd::Zero(forms[e].base.size(), 3);
      forms[e].relative = has_stretch(e);
      if (forms[e].relative) {
        forms[e].stretch = corner_stretches(Tet10Nodes(x), state->reference[first[e]]);
        forms[e].stretch_floor = state->stretch_floor[first[e]];
        for (auto& s : forms[e].stretch_slope) s.fill(Eigen::Matrix3d::Zero());
      }
    }
    bool differentiable = true;
    for (Eigen::Index j = 0; j < tangent.cols() && differentiable; ++j) {
      const Eigen::Vector3d t = tangent.col(j);
      const std::optional<SlideState> plus = slide_by(model, c, frames, now, h * t);
      const std::optional<SlideState> minus = slide_by(model, c, frames, now, -h * t);
      if (!plus || !minus) {
        differentiable = false;
        break;
      }
      for (int e = 0; e < count; ++e) {
        const ElementPoints xp = points_at(e, *plus), xm = points_at(e, *minus);
        const Eigen::VectorXd rate = (element_coefficients(order, xp) - element_coefficients(order, xm)) / (2 * h);
        forms[e].slope += rate * t.transpose();
        if (!forms[e].relative) continue;
        const CornerStretches fp = corner_stretches(Tet10Nodes(xp), state->reference[first[e]]);
        const CornerStretches fm = corner_stretches(Tet10Nodes(xm), state->reference[first[e]]);
        for (int d = 0; d < 3; ++d)
          for (int i = 0; i < 4; ++i) forms[e].stretch_slope[d][i] += (fp[i] - fm[i]) / (2 * h) * t(d);
      }
    }
    if (!differentiable) break;
    double predicted = 0;
    const Eigen::Vector3d d = ascent_direction(forms, now.corner, now.corner, tangent, kActiveGap, &predicted);
    const double norm = d.norm();
    if (!(norm > 0)) break;
    double s = std::min(predicted, reach / norm);
    bool accepted = false;
    for (int halving = 0; halving < 12 && !accepted; ++halving, s *= 0.5) {
      const std::optional<SlideState> trial = slide_by(model, c, frames, now, s * d);
      if (!trial || !volume_floor.keeps(trial->corner)) continue;
      const double value = worst_at(*trial);
      if (value > worst * (1 + 1e-9) && inside_trimmed_faces(model, c, *trial) &&
          keeps_faces(model, guard, trial_nodes(node, c, *trial), state->faces)) {
        worst = value;
        now = *trial;
        accepted = any = true;
      }
    }
    if (!accepted) break;
  }
  if (!any) return false;
  nodes->row(node) = now.corner.transpose();
  *state->motion[node] = now.corner_motion;
  (*moved)[node] = 1;
  for (std::size_t i = 0; i < c.node.size(); ++i) {
    nodes->row(c.node[i]) = now.x[i].transpose();
    if (!c.boundary[i]) continue;
    *state->motion[c.node[i]] = now.motion[i];
    (*moved)[c.node[i]] = 1;
  }
  return true;
}

#define CURVEMESH_SLIDE_INSTANCES(Elements)                                                                     \
  template CornerVolumeFloor corner_volume_floor(const Elements&, const Points&, const int*, const int*, int); \
  template std::vector<int> carried_boundary_nodes(const ElementOrder&, const Elements&, const Tags&,          \
                                                   const int*, const int*, int);                              \
  template bool slide_boundary_corner(const CadModel&, const Elements&, const Tags&, const int*, const int*, int, \
                                      const SweepSettings&, const GuardView&, SweepState*, Points*,               \
                                      std::vector<char>*);
CURVEMESH_SLIDE_INSTANCES(Tets10)
CURVEMESH_SLIDE_INSTANCES(NodeIndices)
#undef CURVEMESH_SLIDE_INSTANCES

}  // namespace detail
}  // namespace curvemesh
