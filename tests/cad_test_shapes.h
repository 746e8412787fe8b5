// In-memory OCCT shapes and helpers shared by the cad tests.
#pragma once

#include <BRepAlgoAPI_Cut.hxx>
#include <BRepBuilderAPI_NurbsConvert.hxx>
#include <BRepBuilderAPI_MakeEdge.hxx>
#include <BRepBuilderAPI_MakeFace.hxx>
#include <BRepBuilderAPI_MakeWire.hxx>
#include <BRepPrimAPI_MakeBox.hxx>
#include <BRepPrimAPI_MakeRevol.hxx>
#include <Geom_BezierCurve.hxx>
#include <TColgp_Array1OfPnt.hxx>
#include <gp.hxx>
#include <BRepPrimAPI_MakeCylinder.hxx>
#include <BRepPrimAPI_MakeSphere.hxx>
#include <BRepPrimAPI_MakeTorus.hxx>
#include <BRep_Builder.hxx>
#include <TopoDS_Compound.hxx>
#include <gp_Ax2.hxx>

#include <random>

#include "cad/occt_model.h"

namespace cadtest {

inline curvemesh::CadModel model_of(const TopoDS_Shape& s, bool fuse = true) {
  curvemesh::CadInfo seed;
  seed.format = "test";
  seed.units = "mm";
  curvemesh::CadOptions opt;
  opt.fuse_solids = fuse;
  return curvemesh::make_cad_model(s, seed, opt);
}

inline TopoDS_Shape box(double x0, double y0, double z0, double dx, double dy, double dz) {
  return BRepPrimAPI_MakeBox(gp_Pnt(x0, y0, z0), dx, dy, dz).Shape();
}
inline TopoDS_Shape sphere(double r) { return BRepPrimAPI_MakeSphere(r).Shape(); }
inline TopoDS_Shape cylinder(double r, double h) { return BRepPrimAPI_MakeCylinder(r, h).Shape(); }
inline TopoDS_Shape torus(double R, double r) { return BRepPrimAPI_MakeTorus(R, r).Shape(); }
inline TopoDS_Shape compound(const TopoDS_Shape& a, const TopoDS_Shape& b) {
  TopoDS_Compound c;
  BRep_Builder bld;
  bld.MakeCompound(c);
  bld.Add(c, a);
  bld.Add(c, b);
  return c;
}

/// `n` uv samples strictly inside face `face` (by the model's classifier), deterministic.
inline std::vector<Eigen::Vector2d> face_samples(const curvemesh::CadModel& m, int face, int n,
                                                 unsigned seed = 7) {
  const auto& d = m.occt->face_data[face - 1];
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(0.02, 0.98);
  std::vector<Eigen::Vector2d> out;
  for (int k = 0; k < 100 * n && static_cast<int>(out.size()) < n; ++k) {
    const Eigen::Vector2d uv(d.u0 + U(rng) * (d.u1 - d.u0), d.v0 + U(rng) * (d.v1 - d.v0));
    if (d.classifier->Perform(gp_Pnt2d(uv.x(), uv.y()), Standard_False) == TopAbs_IN) out.push_back(uv);
  }
  return out;
}

}  // namespace cadtest
