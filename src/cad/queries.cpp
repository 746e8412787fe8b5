// Geometric queries on a CadModel: projection, evaluation, normals, pcurves.
// All read the caches built by make_cad_model; evaluators that mutate shared OCCT state are
// serialised on the per-face / per-edge lock (see OcctFaceData::lock).
#include <BRepBndLib.hxx>
#include <BRep_Tool.hxx>
#include <Bnd_Box.hxx>
#include <GeomAPI_ProjectPointOnCurve.hxx>
#include <GeomAPI_ProjectPointOnSurf.hxx>
#include <GeomAdaptor_Surface.hxx>
#include <Geom_Plane.hxx>
#include <Geom_RectangularTrimmedSurface.hxx>
#include <GeomLProp_SLProps.hxx>
#include <Standard_Failure.hxx>
#include <TopExp.hxx>
#include <TopExp_Explorer.hxx>
#include <TopTools_MapOfShape.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Edge.hxx>
#include <TopoDS_Face.hxx>
#include <TopoDS_Iterator.hxx>
#include <TopoDS_Vertex.hxx>
#include <gp_Pnt2d.hxx>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <tuple>

#include "cad/faults.h"
#include "cad/surface_newton.h"
#include "cad/uv_domain.h"
#include "cad/occt_model.h"
#include "curvemesh/core/error.h"

namespace curvemesh {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;


// Every OCCT call of a query runs under OCC_CATCH_SIGNALS (faults.h): a fault on this thread
// becomes a Standard_Failure, which the query reports as an Error. It follows the MaybeLock of the
// same scope, so that the exception thrown from its frame still releases the lock.
class MaybeLock {
 public:
  explicit MaybeLock(const std::shared_ptr<std::mutex>& m) : m_(m.get()) { if (m_) m_->lock(); }
  ~MaybeLock() { if (m_) m_->unlock(); }
  MaybeLock(const MaybeLock&) = delete;
  MaybeLock& operator=(const MaybeLock&) = delete;

 private:
  std::mutex* m_;
};

const OcctModel& occt_of(const CadModel& model) {
  CURVEMESH_VERIFY(model.occt, Stage::cad, ExitCode::meshing, "cad: query on an empty CadModel");
  return *model.occt;
}
const OcctFaceData& face_of(const OcctModel& m, int face) {
  CURVEMESH_VERIFY(face >= 1 && face <= static_cast<int>(m.face_data.size()), Stage::cad,
                   ExitCode::meshing, "cad: no face " << face);
  return m.face_data[face - 1];
}
const OcctEdgeData& edge_of(const OcctModel& m, int edge) {
  CURVEMESH_VERIFY(edge >= 1 && edge <= static_cast<int>(m.edge_data.size()), Stage::cad,
                   ExitCode::meshing, "cad: no edge " << edge);
  return m.edge_data[edge - 1];
}

// Brings a periodic parameter next to [lo, hi], then clamps it unless the range is a full period.
double fit_param(double u, double lo, double hi, double period) {
  if (period > 0) {
    const double a = lo - 0.5 * std::max(0.0, period - (hi - lo));
    u = a + std::fmod(u - a, period);
    if (u < a) u += period;
    if (hi - lo >= period * (1 - 1e-9)) return u;
  }
  return std::clamp(u, lo, hi);
}

Vector2d fit_uv(const OcctFaceData& d, const Vector2d& uv) {
  return {fit_param(uv.x(), d.u0, d.u1, d.u_period), fit_param(uv.y(), d.v0, d.v1, d.v_period)};
}

bool on_face(const OcctFaceData& d, const Vector2d& uv) {
  const cad_detail::UvState s = cad_detail::classify_uv(*d.domain, uv);
  if (s != cad_detail::UvState::unknown) return s == cad_detail::UvState::in;
  return d.classifier->Perform(gp_Pnt2d(uv.x(), uv.y()), Standard_False) != TopAbs_OUT;  // rare, slow
}

int nearest_seed(const Eigen::Matrix<double, Eigen::Dynamic, 3>& seeds, const Vector3d& p) {
  int best = 0;
  (seeds.rowwise() - p.transpose()).rowwise().squaredNorm().minCoeff(&best);
  return best;
}

FacePoint face_point_of(const cad_detail::SurfaceFoot& foot) { return {foot.point, foot.uv, foot.distance}; }

// Newton from `uv` on the face's untrimmed surface (`surface`: d.surface or an adaptor of it),
// iterates kept in its uv box.
// `lean`: FootSearch::derivatives_at_full_step, and stop_before_small_step at 1e-5 (distances
// change by <= 5e-11 relative): one evaluation per step, none for the steps that would only
// confirm the foot or ascend by round-off (an adaptor's Value costs nearly its D2).
template <class Surface>
cad_detail::SurfaceFoot newton_face(const OcctFaceData& d, const Surface& surface, const Vector3d& p,
                                    const Vector2d& uv, double tol, bool lean = false) {
  cad_detail::FootSearch search;
  search.tol = tol;
  search.derivatives_at_full_step = lean;
  search.stop_before_small_step = lean;
  search.small_step_rel = 1e-5;
  return cad_detail::newton_foot(surface, p, uv, search, [&d](const Vector2d& q) { return fit_uv(d, q); });
}
cad_detail::SurfaceFoot newton_face(const OcctFaceData& d, const Vector3d& p, const Vector2d& uv, double tol) {
  return newton_face(d, *d.surface, p, uv, tol);
}

struct CurveLocal {
  EdgePoint ep;
  bool converged = false;
};

double fit_t(const OcctEdgeData& d, double t) { return fit_param(t, d.t0, d.t1, d.period); }

CurveLocal newton_edge(const OcctEdgeData& d, const Vector3d& p, double t, double tol) {
  t = fit_t(d, t);
  gp_Pnt C;
  gp_Vec C1, C2;
  d.curve->D2(t, C, C1, C2);
  Vector3d x = to_eigen(C);
  double f = (x - p).squaredNorm();
  CurveLocal out;
  for (int it = 0; it < 40; ++it) {
    const Vector3d r = x - p, c1 = to_eigen(C1);
    const double g = r.dot(c1);
    double h = c1.squaredNorm() + r.dot(to_eigen(C2));
    if (!(h > 0)) h = c1.squaredNorm();
    h += 1e-12 * c1.squaredNorm() + 1e-300;
    const double step = -g / h;
    bool accepted = false;
    double s = 1, cand = t;
    Vector3d xc;
    for (int k = 0; k < 30; ++k, s *= 0.5) {
      cand = fit_t(d, t + s * step);
      xc = to_eigen(d.curve->Value(cand));
      const double fc = (xc - p).squaredNorm();
      if (fc <= f) {
        f = fc;
        accepted = true;
        break;
      }
    }
    if (!accepted) {
      out.converged = true;
      break;
    }
    const double moved = (xc - x).norm();
    t = cand;
    d.curve->D2(t, C, C1, C2);
    x = to_eigen(C);
    f = (x - p).squaredNorm();
    if (moved <= tol) {
      out.converged = true;
      break;
    }
  }
  out.ep = {x, t, std::sqrt(f)};
  return out;
}

// Distances up to this fraction of the diagonal count as "on the entity" (round-off of the
// surface stage's projections is ~1e-14).
constexpr double kOnCurveRel = 1e-10;

EdgePoint project_edge_impl(const OcctModel& m, int edge, const Vector3d& p, const double* t_guess) {
  const OcctEdgeData& d = edge_of(m, edge);
  if (d.curve.IsNull()) {  // degenerate: the edge is its vertex
    const TopoDS_Edge& e = TopoDS::Edge(m.edges(edge));
    Vector3d x = Vector3d::Zero();
    for (TopoDS_Iterator it(e); it.More(); it.Next()) {
      x = to_eigen(BRep_Tool::Pnt(TopoDS::Vertex(it.Value())));
      break;
    }
    return {x, t_guess ? std::clamp(*t_guess, d.t0, d.t1) : d.t0, (x - p).norm()};
  }
  MaybeLock lock(d.lock);
  OCC_CATCH_SIGNALS
  const double tol = 1e-13 * m.diagonal;
  double t0 = t_guess ? *t_guess
                      : d.t0 + (d.t1 - d.t0) * nearest_seed(d.seed_xyz, p) / (d.seed_xyz.rows() - 1);
  CurveLocal local = newton_edge(d, p, t0, tol);
  // Without a guess, a converged Newton step that stays away from the curve may be a local
  // minimum (the nearest sample on another turn of a helix): check it against all extrema.
  if (local.converged && (t_guess || local.ep.distance <= kOnCurveRel * m.diagonal)) return local.ep;
  EdgePoint best = local.ep;
  GeomAPI_ProjectPointOnCurve proj(to_occt(p), d.curve, d.t0, d.t1);
  for (int i = 1; i <= proj.NbPoints(); ++i)
    if (proj.Distance(i) < best.distance) best = {to_eigen(proj.Point(i)), proj.Parameter(i), proj.Distance(i)};
  return best;
}

Vector2d pcurve_value(const OcctModel& m, int edge, int face, double t, int side) {
  auto it = m.pcurves.find({edge, face});
  CURVEMESH_VERIFY(it != m.pcurves.end(), Stage::cad, ExitCode::meshing,
                   "cad: edge " << edge << " does not bound face " << face);
  const Handle(Geom2d_Curve)& c = (side == 1 && !it->second[1].IsNull()) ? it->second[1] : it->second[0];
  CURVEMESH_VERIFY(!c.IsNull(), Stage::cad, ExitCode::meshing,
                   "cad: edge " << edge << " has no pcurve on face " << face);
  MaybeLock lock(m.edge_data[edge - 1].lock);
  OCC_CATCH_SIGNALS
  const gp_Pnt2d uv = c->Value(t);
  return {uv.X(), uv.Y()};
}

// Nearest point of the face boundary, with its uv from the pcurve side nearest to `uv_near`.
// Edges are visited by the distance to their bounding box, and skipped once it exceeds the best.
FacePoint project_face_boundary(const OcctModel& m, int face, const Vector3d& p, const Vector2d& uv_near) {
  const OcctFaceData& d = m.face_data[face - 1];
  std::vector<std::pair<double, int>> order;
  order.reserve(d.edges.size());
  for (int e : d.edges) order.emplace_back(m.edge_data[e - 1].box.exteriorDistance(p), e);
  std::sort(order.begin(), order.end());
  FacePoint best;
  best.distance = std::numeric_limits<double>::infinity();
  int best_edge = 0;
  double best_t = 0;
  for (const auto& [bound, e] : order) {
    if (bound >= best.distance) break;
    const EdgePoint ep = project_edge_impl(m, e, p, nullptr);
    if (ep.distance < best.distance) {
      best.distance = ep.distance;
      best_edge = e;
      best_t = ep.t;
    }
  }
  if (best_edge == 0) return best;
  Vector2d uv = pcurve_value(m, best_edge, face, best_t, 0);
  const Vector2d uv1 = pcurve_value(m, best_edge, face, best_t, 1);
  if ((uv1 - uv_near).norm() < (uv - uv_near).norm()) uv = uv1;
  uv = fit_uv(d, uv);
  MaybeLock lock(d.lock);
  OCC_CATCH_SIGNALS
  best.uv = uv;
  best.point = to_eigen(d.surface->Value(uv.x(), uv.y()));
  best.distance = (best.point - p).norm();
  return best;
}

// Global search (Extrema) over the face, keeping solutions on the trimmed face.
FacePoint project_face_extrema(const OcctFaceData& d, const Vector3d& p) {
  FacePoint best;
  best.distance = std::numeric_limits<double>::infinity();
  MaybeLock lock(d.lock);
  OCC_CATCH_SIGNALS
  GeomAPI_ProjectPointOnSurf proj(to_occt(p), d.surface, d.u0, d.u1, d.v0, d.v1);
  for (int i = 1; i <= proj.NbPoints(); ++i) {
    double u = 0, v = 0;
    proj.Parameters(i, u, v);
    const Vector2d uv = fit_uv(d, {u, v});
    if (proj.Distance(i) < best.distance && on_face(d, uv)) best = {to_eigen(proj.Point(i)), uv, proj.Distance(i)};
  }
  return best;
}

}  // namespace

FacePoint project_to_face(const CadModel& model, int face, const Vector3d& p, const Vector2d* uv_guess) {
  const OcctModel& m = occt_of(model);
  const OcctFaceData& d = face_of(m, face);
  try {
    const double tol = 1e-13 * m.diagonal;
    // Fast path: Newton from the guess, then from the nearest interior sample.
    cad_detail::SurfaceFoot from_guess, from_seed;
    bool seed_in = false;
    {
      MaybeLock lock(d.lock);
      OCC_CATCH_SIGNALS
      if (uv_guess) {
        from_guess = newton_face(d, p, *uv_guess, tol);
        if (from_guess.converged && on_face(d, from_guess.uv)) return face_point_of(from_guess);
      }
      const Vector2d seed = d.seed_uv.row(nearest_seed(d.seed_xyz, p)).transpose();
      from_seed = newton_face(d, p, seed, tol);
      seed_in = from_seed.converged && on_face(d, from_seed.uv);
      // Without a guess, a point on the face must come back at distance ~0; a larger one may be a
      // local minimum next to the right one (the nearest sample on another turn of a thread).
      if (seed_in && !uv_guess && from_seed.distance <= kOnCurveRel * m.diagonal) return face_point_of(from_seed);
    }
    // The local minimum is off the trimmed face: the nearest point is on the boundary, or at
    // another interior minimum (the sample's), or somewhere only a global search finds.
    const FacePoint near = face_point_of(uv_guess ? from_guess : from_seed);
    FacePoint best = project_face_boundary(m, face, p, near.uv);
    if (seed_in && from_seed.distance < best.distance) best = face_point_of(from_seed);
    const bool any_converged = from_seed.converged || (uv_guess && from_guess.converged);
    if (!any_converged || !std::isfinite(best.distance) || (!uv_guess && best.distance > kOnCurveRel * m.diagonal)) {
      const FacePoint global = project_face_extrema(d, p);
      if (global.distance < best.distance) best = global;
    }
    return std::isfinite(best.distance) ? best : near;
  } catch (const Standard_Failure& e) {
    throw Error(Stage::cad, ExitCode::meshing,
                "cad: projection onto face " + std::to_string(face) + " failed: " + e.GetMessageString());
  }
}

FacePoint project_to_surface(const CadModel& model, int face, const Vector3d& p, const Vector2d& uv_guess) {
  const OcctModel& m = occt_of(model);
  const OcctFaceData& d = face_of(m, face);
  MaybeLock lock(d.lock);
  try {
    return face_point_of(newton_face(d, p, uv_guess, 1e-13 * m.diagonal));
  } catch (const Standard_Failure& e) {
    throw Error(Stage::cad, ExitCode::meshing,
                "cad: projection onto the surface of face " + std::to_string(face) + " failed: " + e.GetMessageString());
  }
}

[[noreturn]] static void rethrow(const Standard_Failure& e, const char* what, int id) {
  throw Error(Stage::cad, ExitCode::meshing,
              std::string("cad: ") + what + " " + std::to_string(id) + ": " + e.GetMessageString());
}

struct FaceProjector::Impl {
  const OcctFaceData& d;
  double tol;
  // Of the face's surface, or of a private copy of it when evaluating the shared one mutates
  // shared state (OcctFaceData::lock; the classification then still takes the lock, for the
  // pcurves). Empty if the copy fails: every query goes through the locked functions above.
  std::optional<GeomAdaptor_Surface> surface;
};

// on_face under the face's lock (the pcurves of a face with a lock may not be thread-safe).
bool on_face_locked(const OcctFaceData& d, const Vector2d& uv) {
  MaybeLock lock(d.lock);
  OCC_CATCH_SIGNALS
  return on_face(d, uv);
}

FaceProjector::FaceProjector(const CadModel& model, int face)
    : model_(model), face_(face),
      impl_(new Impl{face_of(occt_of(model), face), 1e-13 * occt_of(model).diagonal, std::nullopt}) {
  const OcctFaceData& d = impl_->d;
  if (!d.lock) {
    impl_->surface.emplace(d.surface);
    return;
  }
  MaybeLock lock(d.lock);
  try {
    OCC_CATCH_SIGNALS
    const Handle(Geom_Surface) copy = Handle(Geom_Surface)::DownCast(d.surface->Copy());
    if (!copy.IsNull()) impl_->surface.emplace(copy);
  } catch (const Standard_Failure&) {
    // No private copy: the locked path.
  }
}

FaceProjector::~FaceProjector() = default;

FacePoint FaceProjector::project_to_face(const Vector3d& p, const Vector2d& uv_guess) const {
  if (impl_->surface) {
    try {
      OCC_CATCH_SIGNALS
      const cad_detail::SurfaceFoot foot = newton_face(impl_->d, *impl_->surface, p, uv_guess, impl_->tol, true);
      if (foot.converged && (impl_->d.lock ? on_face_locked(impl_->d, foot.uv) : on_face(impl_->d, foot.uv)))
        return face_point_of(foot);
    } catch (const Standard_Failure& e) {
      rethrow(e, "projection failed on face", face_);
    }
  }
  return curvemesh::project_to_face(model_, face_, p, &uv_guess);
}

FacePoint FaceProjector::project_to_surface(const Vector3d& p, const Vector2d& uv_guess) const {
  if (!impl_->surface) return curvemesh::project_to_surface(model_, face_, p, uv_guess);
  try {
    OCC_CATCH_SIGNALS
    return face_point_of(newton_face(impl_->d, *impl_->surface, p, uv_guess, impl_->tol, true));
  } catch (const Standard_Failure& e) {
    rethrow(e, "projection failed on the surface of face", face_);
  }
}

Vector2d FaceProjector::unwrap_near(const Vector2d& uv, const Vector2d& ref) const {
  auto near = [](double a, double r, double period) { return period > 0 ? a - period * std::round((a - r) / period) : a; };
  return {near(uv.x(), ref.x(), impl_->d.u_period), near(uv.y(), ref.y(), impl_->d.v_period)};
}

EdgePoint project_to_edge(const CadModel& model, int edge, const Vector3d& p, const double* t_guess) {
  try {
    return project_edge_impl(occt_of(model), edge, p, t_guess);
  } catch (const Standard_Failure& e) {
    throw Error(Stage::cad, ExitCode::meshing,
                "cad: projection onto edge " + std::to_string(edge) + " failed: " + e.GetMessageString());
  }
}

Vector3d face_point(const CadModel& model, int face, const Vector2d& uv) {
  const OcctFaceData& d = face_of(occt_of(model), face);
  MaybeLock lock(d.lock);
  try {
    OCC_CATCH_SIGNALS
    return to_eigen(d.surface->Value(uv.x(), uv.y()));
  } catch (const Standard_Failure& e) {
    rethrow(e, "evaluation failed on face", face);
  }
}

bool uv_on_face(const CadModel& model, int face, const Vector2d& uv) {
  const OcctFaceData& d = face_of(occt_of(model), face);
  MaybeLock lock(d.lock);
  try {
    OCC_CATCH_SIGNALS
    // Outside the parameter box (after a periodic shift towards its centre): not on the face.
    auto outside = [](double a, double lo, double hi, double period) {
      if (period > 0) a -= period * std::round((a - 0.5 * (lo + hi)) / period);
      const double eps = 1e-12 * std::max(hi - lo, 1e-300);
      return a < lo - eps || a > hi + eps;
    };
    if (outside(uv.x(), d.u0, d.u1, d.u_period) || outside(uv.y(), d.v0, d.v1, d.v_period)) return false;
    const Vector2d fitted = fit_uv(d, uv);
    return on_face(d, fitted);
  } catch (const Standard_Failure& e) {
    rethrow(e, "classification failed on face", face);
  }
}

Vector3d face_normal(const CadModel& model, int face, const Vector2d& uv) {
  const OcctFaceData& d = face_of(occt_of(model), face);
  MaybeLock lock(d.lock);
  try {
    OCC_CATCH_SIGNALS
  gp_Pnt S;
  gp_Vec Su, Sv;
  d.surface->D1(uv.x(), uv.y(), S, Su, Sv);
  Vector3d n = to_eigen(Su).cross(to_eigen(Sv));
  if (!(n.norm() > 1e-12 * (to_eigen(Su).norm() * to_eigen(Sv).norm() + 1e-300)) || n.norm() < 1e-300) {
    // Singular point (pole, apex): use higher derivatives, or step slightly into the face.
    GeomLProp_SLProps props(d.surface, uv.x(), uv.y(), 2, 1e-12);
    if (props.IsNormalDefined()) {
      n = to_eigen(gp_Vec(props.Normal().XYZ()));
    } else {
      const Vector2d mid(0.5 * (d.u0 + d.u1), 0.5 * (d.v0 + d.v1));
      const Vector2d q = uv + 1e-6 * (mid - uv);
      d.surface->D1(q.x(), q.y(), S, Su, Sv);
      n = to_eigen(Su).cross(to_eigen(Sv));
    }
  }
  n.normalize();
  return d.orientation == TopAbs_REVERSED ? Vector3d(-n) : n;
  } catch (const Standard_Failure& e) {
    rethrow(e, "normal evaluation failed on face", face);
  }
}

Vector3d edge_point(const CadModel& model, int edge, double t) {
  const OcctModel& m = occt_of(model);
  const OcctEdgeData& d = edge_of(m, edge);
  if (d.curve.IsNull()) return project_edge_impl(m, edge, Vector3d::Zero(), &t).point;
  MaybeLock lock(d.lock);
  try {
    OCC_CATCH_SIGNALS
    return to_eigen(d.curve->Value(t));
  } catch (const Standard_Failure& e) {
    rethrow(e, "evaluation failed on edge", edge);
  }
}

Eigen::Vector2d edge_range(const CadModel& model, int edge) {
  const OcctEdgeData& d = edge_of(occt_of(model), edge);
  return {d.t0, d.t1};
}

Vector3d vertex_point(const CadModel& model, int vertex) {
  const OcctModel& m = occt_of(model);
  CURVEMESH_VERIFY(vertex >= 1 && vertex <= m.vertices.Extent(), Stage::cad, ExitCode::meshing,
                   "cad: no vertex " << vertex);
  return to_eigen(BRep_Tool::Pnt(TopoDS::Vertex(m.vertices(vertex))));
}

double face_corner_angle_deg(const CadModel& model, int face, int vertex) {
  const OcctModel& m = occt_of(model);
  face_of(m, face);
  CURVEMESH_VERIFY(vertex >= 1 && vertex <= m.vertices.Extent(), Stage::cad, ExitCode::meshing,
                   "cad: no vertex " << vertex);
  const TopoDS_Vertex& v = TopoDS::Vertex(m.vertices(vertex));
  std::vector<Vector3d> leaving;  // unit tangents of the edges leaving v
  TopTools_MapOfShape seen;
  try {
    OCC_CATCH_SIGNALS
    for (TopExp_Explorer ex(m.faces(face), TopAbs_EDGE); ex.More(); ex.Next()) {
      const TopoDS_Edge& edge = TopoDS::Edge(ex.Current());
      if (BRep_Tool::Degenerated(edge) || !seen.Add(edge.Oriented(TopAbs_FORWARD))) continue;
      double t0 = 0, t1 = 0;
      const Handle(Geom_Curve) curve = BRep_Tool::Curve(edge, t0, t1);
      if (curve.IsNull()) continue;
      TopoDS_Vertex first, last;
      TopExp::Vertices(TopoDS::Edge(edge.Oriented(TopAbs_FORWARD)), first, last);
      for (const auto& [end, t, sign] : {std::tuple{first, t0, 1.0}, std::tuple{last, t1, -1.0}}) {
        if (end.IsNull() || !end.IsSame(v)) continue;
        gp_Pnt p;
        gp_Vec d1;
        curve->D1(t, p, d1);
        const Vector3d d = sign * to_eigen(d1);
        if (d.norm() > 0) leaving.push_back(d.normalized());
      }
    }
  } catch (const Standard_Failure& e) {
    rethrow(e, "corner angle failed on face", face);
  }
  double smallest = 180;
  for (size_t i = 0; i < leaving.size(); ++i)
    for (size_t j = i + 1; j < leaving.size(); ++j)
      smallest = std::min(smallest, std::acos(std::clamp(leaving[i].dot(leaving[j]), -1.0, 1.0)) * 180 / M_PI);
  return smallest;
}

Eigen::AlignedBox3d face_bounding_box(const CadModel& model, int face) {
  const OcctModel& m = occt_of(model);
  face_of(m, face);
  try {
    OCC_CATCH_SIGNALS
    Bnd_Box box;
    BRepBndLib::Add(TopoDS::Face(m.faces(face)), box, Standard_False);
    return to_eigen(box);
  } catch (const Standard_Failure&) {
    return Eigen::AlignedBox3d();
  }
}

std::vector<int> face_solids(const CadModel& model, int face) {
  const OcctModel& m = occt_of(model);
  face_of(m, face);
  return m.face_solids[face - 1];
}

Eigen::Vector2d edge_uv_on_face(const CadModel& model, int edge, int face, double t, int side) {
  const OcctModel& m = occt_of(model);
  face_of(m, face);
  edge_of(m, edge);
  try {
    return pcurve_value(m, edge, face, t, side);
  } catch (const Standard_Failure& e) {
    throw Error(Stage::cad, ExitCode::meshing, std::string("cad: pcurve evaluation failed: ") + e.GetMessageString());
  }
}

bool face_plane(const CadModel& model, int face, Eigen::Vector4d* plane) {
  const OcctFaceData& d = face_of(occt_of(model), face);
  Handle(Geom_Surface) s = d.surface;
  while (auto t = Handle(Geom_RectangularTrimmedSurface)::DownCast(s)) s = t->BasisSurface();
  const auto p = Handle(Geom_Plane)::DownCast(s);
  if (p.IsNull()) return false;
  const gp_Ax3 axis = p->Position();
  // The surface normal D1u x D1v (face_normal's before the orientation) is XDirection x YDirection.
  Vector3d n = to_eigen(gp_Vec(axis.XDirection().XYZ())).cross(to_eigen(gp_Vec(axis.YDirection().XYZ())));
  if (d.orientation == TopAbs_REVERSED) n = -n;
  const Vector3d origin = to_eigen(axis.Location());
  *plane << n, n.dot(origin);
  return true;
}

}  // namespace curvemesh
