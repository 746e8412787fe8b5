// make_cad_model: ids, adjacency, facts and per-face/edge query caches of a closed shape.
#include <BRepAdaptor_Curve.hxx>
#include <BOPAlgo_CellsBuilder.hxx>
#include <BRepBndLib.hxx>
#include <BRepGProp.hxx>
#include <BRepTools.hxx>
#include <BRep_Builder.hxx>
#include <BRep_Tool.hxx>
#include <Bnd_Box.hxx>
#include <GCPnts_AbscissaPoint.hxx>
#include <GProp_GProps.hxx>
#include <Geom2d_OffsetCurve.hxx>
#include <Geom2d_TrimmedCurve.hxx>
#include <Geom_BSplineSurface.hxx>
#include <Geom_BezierSurface.hxx>
#include <Geom_ConicalSurface.hxx>
#include <Geom_CylindricalSurface.hxx>
#include <Geom_OffsetCurve.hxx>
#include <Geom_Plane.hxx>
#include <Geom_RectangularTrimmedSurface.hxx>
#include <Geom_SphericalSurface.hxx>
#include <Geom_ToroidalSurface.hxx>
#include <Geom_TrimmedCurve.hxx>
#include <Precision.hxx>
#include <Standard_Failure.hxx>
#include <TopExp.hxx>
#include <TopExp_Explorer.hxx>
#include <TopTools_ListIteratorOfListOfShape.hxx>
#include <TopTools_ListOfShape.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Compound.hxx>
#include <TopoDS_Iterator.hxx>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "cad/faults.h"
#include "cad/uv_domain.h"
#include "cad/occt_model.h"
#include "curvemesh/core/error.h"
#include "curvemesh/core/log.h"
#include "curvemesh/core/parallel.h"

namespace curvemesh {
namespace {

// Surfaces whose evaluation touches no mutable shared state (no internal adaptor caches).
bool surface_is_thread_safe(Handle(Geom_Surface) s) {
  while (auto t = Handle(Geom_RectangularTrimmedSurface)::DownCast(s)) s = t->BasisSurface();
  return s->IsKind(STANDARD_TYPE(Geom_Plane)) || s->IsKind(STANDARD_TYPE(Geom_CylindricalSurface)) ||
         s->IsKind(STANDARD_TYPE(Geom_ConicalSurface)) ||
         s->IsKind(STANDARD_TYPE(Geom_SphericalSurface)) ||
         s->IsKind(STANDARD_TYPE(Geom_ToroidalSurface)) ||
         s->IsKind(STANDARD_TYPE(Geom_BSplineSurface)) || s->IsKind(STANDARD_TYPE(Geom_BezierSurface));
}

bool curve_is_thread_safe(Handle(Geom_Curve) c) {
  while (auto t = Handle(Geom_TrimmedCurve)::DownCast(c)) c = t->BasisCurve();
  return !c->IsKind(STANDARD_TYPE(Geom_OffsetCurve));
}

bool pcurve_is_thread_safe(Handle(Geom2d_Curve) c) {
  while (auto t = Handle(Geom2d_TrimmedCurve)::DownCast(c)) c = t->BasisCurve();
  return !c->IsKind(STANDARD_TYPE(Geom2d_OffsetCurve));
}

OcctFaceData build_face_data(const TopoDS_Face& face_any, const TopTools_IndexedMapOfShape& edges) {
  const TopoDS_Face face = TopoDS::Face(face_any.Oriented(TopAbs_FORWARD));
  OcctFaceData d;
  d.surface = BRep_Tool::Surface(face);
  CURVEMESH_VERIFY(!d.surface.IsNull(), Stage::cad, ExitCode::input, "a face has no surface");
  BRepTools::UVBounds(face, d.u0, d.u1, d.v0, d.v1);
  if (d.surface->IsUPeriodic()) d.u_period = d.surface->UPeriod();
  if (d.surface->IsVPeriodic()) d.v_period = d.surface->VPeriod();
  if (!surface_is_thread_safe(d.surface)) d.lock = std::make_shared<std::mutex>();
  const double tol_uv = 1e-9 * std::max({d.u1 - d.u0, d.v1 - d.v0, 1e-300});
  d.classifier = std::make_shared<BRepTopAdaptor_FClass2d>(face, tol_uv);
  d.domain = std::make_shared<const cad_detail::UvDomain>(cad_detail::build_uv_domain(face));
  for (TopExp_Explorer ex(face, TopAbs_EDGE); ex.More(); ex.Next()) {
    const int id = edges.FindIndex(ex.Current());
    if (id > 0 && std::find(d.edges.begin(), d.edges.end(), id) == d.edges.end()) d.edges.push_back(id);
  }
  // Seeds: a grid over the uv box, kept where the classifier says the point is on the face.
  const int n = 12;
  std::vector<Eigen::Vector2d> uv_in, uv_all;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const Eigen::Vector2d uv(d.u0 + (d.u1 - d.u0) * (i + 0.5) / n, d.v0 + (d.v1 - d.v0) * (j + 0.5) / n);
      uv_all.push_back(uv);
      if (d.classifier->Perform(gp_Pnt2d(uv.x(), uv.y()), Standard_False) != TopAbs_OUT) uv_in.push_back(uv);
    }
  const auto& uvs = uv_in.empty() ? uv_all : uv_in;
  d.seed_uv.resize(uvs.size(), 2);
  d.seed_xyz.resize(uvs.size(), 3);
  for (size_t k = 0; k < uvs.size(); ++k) {
    d.seed_uv.row(k) = uvs[k].transpose();
    d.seed_xyz.row(k) = to_eigen(d.surface->Value(uvs[k].x(), uvs[k].y())).transpose();
  }
  return d;
}

OcctEdgeData build_edge_data(const TopoDS_Edge& edge) {
  OcctEdgeData d;
  BRep_Tool::Range(edge, d.t0, d.t1);
  for (TopoDS_Iterator it(edge); it.More(); it.Next())  // degenerate edges: their vertex
    d.box.extend(to_eigen(BRep_Tool::Pnt(TopoDS::Vertex(it.Value()))));
  if (BRep_Tool::Degenerated(edge)) return d;
  double f = 0, l = 0;
  d.curve = BRep_Tool::Curve(edge, f, l);
  if (d.curve.IsNull()) return d;
  if (d.curve->IsPeriodic() && std::abs(d.t1 - d.t0 - d.curve->Period()) < 1e-9 * d.curve->Period())
    d.period = d.curve->Period();
  if (!curve_is_thread_safe(d.curve)) d.lock = std::make_shared<std::mutex>();
  const int n = 33;
  d.seed_xyz.resize(n, 3);
  double step = 0;
  for (int i = 0; i < n; ++i) {
    d.seed_xyz.row(i) = to_eigen(d.curve->Value(d.t0 + (d.t1 - d.t0) * i / (n - 1))).transpose();
    d.box.extend(d.seed_xyz.row(i).transpose());
    if (i > 0) step = std::max(step, (d.seed_xyz.row(i) - d.seed_xyz.row(i - 1)).norm());
  }
  // Between samples the curve strays from the chord by less than the chord (generous margin).
  const double margin = step + BRep_Tool::Tolerance(edge);
  d.box.min().array() -= margin;
  d.box.max().array() += margin;
  return d;
}

// Gauss-Kronrod over the B-spline spans: the default BRepGProp rule is off by ~1e-3 on
// trimmed B-spline faces (e.g. dm1_assembly_bspline), this one agrees with fine triangulations.
double solid_volume(const TopoDS_Shape& solid) {
  GProp_GProps props;
  BRepGProp::VolumePropertiesGK(solid, props, 1e-7, Standard_False, Standard_True);
  return props.Mass();
}

// Sum of the solids' volumes, in solid order. The integration (up to ~1 s per solid of an
// assembly, e.g. as1's rotated bolts) runs on `threads` when the model's geometry may be evaluated
// concurrently (no face or edge needs a lock), each solid on one thread under its own fault guard.
double total_solid_volume(const OcctModel& m, int threads) {
  const int n = m.solids.Extent();
  const bool concurrent =
      std::none_of(m.face_data.begin(), m.face_data.end(), [](const OcctFaceData& f) { return bool(f.lock); }) &&
      std::none_of(m.edge_data.begin(), m.edge_data.end(), [](const OcctEdgeData& e) { return bool(e.lock); });
  std::vector<double> volume(n, 0.0);
  std::vector<std::string> failure(n);
  const TopTools_IndexedMapOfShape& solids = m.solids;
  parallel_for(
      n, concurrent ? threads : 1,
      [&](long long begin, long long end) {
        for (long long s = begin; s < end; ++s) {
          try {
            volume[s] = cad_detail::catch_occt_signals([&] { return solid_volume(solids(static_cast<int>(s) + 1)); });
          } catch (const Standard_Failure& e) {
            failure[s] = e.GetMessageString();
          }
        }
      },
      1);
  double total = 0;
  for (int s = 0; s < n; ++s) {
    CURVEMESH_VERIFY(failure[s].empty(), Stage::cad, ExitCode::input,
                     "cad: OpenCASCADE failure while integrating the volume of solid " << s + 1 << ": " << failure[s]);
    total += volume[s];
  }
  return total;
}

double edge_length(const TopoDS_Edge& edge) {
  if (BRep_Tool::Degenerated(edge)) return 0;
  double f = 0, l = 0;
  if (BRep_Tool::Curve(edge, f, l).IsNull()) return 0;
  BRepAdaptor_Curve c(edge);
  return GCPnts_AbscissaPoint::Length(c);
}

}  // namespace

Eigen::AlignedBox3d shape_box(const TopoDS_Shape& shape) {
  Bnd_Box box;
  BRepBndLib::AddOptimal(shape, box, Standard_False, Standard_False);
  return to_eigen(box);
}

TopoDS_Shape fuse_solids(const TopoDS_Shape& shape, bool parallel) {
  TopTools_ListOfShape args;
  for (TopExp_Explorer ex(shape, TopAbs_SOLID); ex.More(); ex.Next()) args.Append(ex.Current());
  if (args.Extent() < 2) {
    TopoDS_Compound out;
    BRep_Builder b;
    b.MakeCompound(out);
    for (TopTools_ListIteratorOfListOfShape it(args); it.More(); it.Next()) b.Add(out, it.Value());
    return out;
  }
  try {
    // General fuse, then keep every cell once: a cell inside several solids (an overlap, as in
    // assemblies with interference) goes to the first of them. Cells of one solid are merged
    // back, so touching solids stay separate solids that share their interface faces.
    BOPAlgo_CellsBuilder cells;
    cells.SetArguments(args);
    cells.SetRunParallel(parallel ? Standard_True : Standard_False);
    cells.SetNonDestructive(Standard_True);
    cells.SetUseOBB(Standard_True);
    cells.Perform();
    CURVEMESH_VERIFY(!cells.HasErrors(), Stage::cad, ExitCode::input,
                     "cad: fusing " << args.Extent() << " solids failed (general fuse reported errors)");
    TopTools_ListOfShape before;
    int material = 0;
    for (TopTools_ListIteratorOfListOfShape it(args); it.More(); it.Next()) {
      TopTools_ListOfShape take;
      take.Append(it.Value());
      cells.AddToResult(take, before, ++material, Standard_False);
      before.Append(it.Value());
    }
    cells.RemoveInternalBoundaries();
    CURVEMESH_VERIFY(!cells.HasErrors(), Stage::cad, ExitCode::input,
                     "cad: fusing " << args.Extent() << " solids failed (cell merging reported errors)");
    TopoDS_Compound out;
    BRep_Builder b;
    b.MakeCompound(out);
    for (TopExp_Explorer ex(cells.Shape(), TopAbs_SOLID); ex.More(); ex.Next()) b.Add(out, ex.Current());
    return out;
  } catch (const Standard_Failure& e) {
    throw Error(Stage::cad, ExitCode::input,
                std::string("cad: fusing solids failed: ") + e.GetMessageString());
  }
}

CadModel make_cad_model(const TopoDS_Shape& solids_in, const CadInfo& info_seed,
                        const CadOptions& options) {
  try {
    auto m = std::make_shared<OcctModel>();
    double fuse_seconds = 0;
    int n_in = 0;
    for (TopExp_Explorer ex(solids_in, TopAbs_SOLID); ex.More(); ex.Next()) ++n_in;
    CURVEMESH_VERIFY(n_in > 0 || options.surface_only, Stage::cad, ExitCode::input, "cad: the model has no solid");
    if (options.surface_only) {
      m->shape = solids_in;  // the faces as they are: solids and (open) shells, not fused
    } else if (options.fuse_solids && n_in > 1) {
      Stopwatch fuse;
      m->shape = fuse_solids(solids_in, options.threads != 1);
      fuse_seconds = fuse.seconds();
    } else {
      TopoDS_Compound out;
      BRep_Builder b;
      b.MakeCompound(out);
      for (TopExp_Explorer ex(solids_in, TopAbs_SOLID); ex.More(); ex.Next()) b.Add(out, ex.Current());
      m->shape = out;
    }
    TopExp::MapShapes(m->shape, TopAbs_SOLID, m->solids);
    TopExp::MapShapes(m->shape, TopAbs_FACE, m->faces);
    TopExp::MapShapes(m->shape, TopAbs_EDGE, m->edges);
    TopExp::MapShapes(m->shape, TopAbs_VERTEX, m->vertices);

    CadModel model;
    model.info = info_seed;
    CadInfo& info = model.info;
    info.fuse_seconds = fuse_seconds;
    info.solids = m->solids.Extent();
    info.faces = m->faces.Extent();
    info.edges = m->edges.Extent();
    info.vertices = m->vertices.Extent();

    const Eigen::AlignedBox3d box = shape_box(m->shape);
    CURVEMESH_VERIFY(!box.isEmpty(), Stage::cad, ExitCode::input, "cad: the model has no extent");
    info.bbox_min = box.min();
    info.bbox_max = box.max();
    info.bbox_diagonal = box.diagonal().norm();
    m->diagonal = info.bbox_diagonal;

    // Adjacency and the orientation of each face in its first solid.
    m->face_solids.assign(info.faces, {});
    std::vector<TopAbs_Orientation> orientation(info.faces, TopAbs_FORWARD);
    for (int s = 1; s <= info.solids; ++s) {
      const TopoDS_Shape& solid = m->solids(s);
      for (TopExp_Explorer ex(solid, TopAbs_FACE); ex.More(); ex.Next()) {
        const int f = m->faces.FindIndex(ex.Current());
        auto& list = m->face_solids[f - 1];
        if (list.empty()) orientation[f - 1] = ex.Current().Orientation();
        if (std::find(list.begin(), list.end(), s) == list.end()) list.push_back(s);
      }
    }
    if (options.surface_only)  // faces in no solid: their orientation in their shell
      for (TopExp_Explorer ex(m->shape, TopAbs_FACE); ex.More(); ex.Next()) {
        const int f = m->faces.FindIndex(ex.Current());
        if (m->face_solids[f - 1].empty()) orientation[f - 1] = ex.Current().Orientation();
      }

    m->face_data.reserve(info.faces);
    for (int f = 1; f <= info.faces; ++f) {
      m->face_data.push_back(build_face_data(TopoDS::Face(m->faces(f)), m->edges));
      m->face_data.back().orientation = orientation[f - 1];
    }
    info.min_edge_length = std::numeric_limits<double>::infinity();
    m->edge_data.reserve(info.edges);
    for (int e = 1; e <= info.edges; ++e) {
      const TopoDS_Edge& edge = TopoDS::Edge(m->edges(e));
      m->edge_data.push_back(build_edge_data(edge));
      const double len = edge_length(edge);
      if (len > Precision::Confusion() * 1e-3) info.min_edge_length = std::min(info.min_edge_length, len);
    }
    if (!std::isfinite(info.min_edge_length)) info.min_edge_length = 0;

    // pcurves of every (edge, face) pair, both orientations of the edge.
    for (int f = 1; f <= info.faces; ++f) {
      const TopoDS_Face face = TopoDS::Face(m->faces(f).Oriented(TopAbs_FORWARD));
      for (int e : m->face_data[f - 1].edges) {
        const TopoDS_Edge& edge = TopoDS::Edge(m->edges(e));
        std::array<Handle(Geom2d_Curve), 2> pc;
        double a = 0, b = 0;
        pc[0] = BRep_Tool::CurveOnSurface(TopoDS::Edge(edge.Oriented(TopAbs_FORWARD)), face, a, b);
        pc[1] = BRep_Tool::CurveOnSurface(TopoDS::Edge(edge.Oriented(TopAbs_REVERSED)), face, a, b);
        for (const auto& c : pc)
          if (!c.IsNull() && !pcurve_is_thread_safe(c) && !m->edge_data[e - 1].lock)
            m->edge_data[e - 1].lock = std::make_shared<std::mutex>();
        m->pcurves[{e, f}] = pc;
      }
    }
    info.volume = options.surface_only ? 0.0 : total_solid_volume(*m, options.threads);
    model.occt = m;
    return model;
  } catch (const Standard_Failure& e) {
    throw Error(Stage::cad, ExitCode::input, std::string("cad: OpenCASCADE failure while building the model: ") +
                                                 e.GetMessageString());
  }
}

}  // namespace curvemesh
