// A plane whose evaluation faults once armed: a real SIGSEGV inside OCCT's evaluation call chain,
// as a damaged B-spline gives, to test that faults become errors on any thread (src/cad/faults.h).
#pragma once

#include <BRepPrimAPI_MakeBox.hxx>
#include <BRep_Builder.hxx>
#include <BRep_Tool.hxx>
#include <Geom_Plane.hxx>
#include <TopExp_Explorer.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Face.hxx>
#include <gp_Pln.hxx>

#include <atomic>
#include <memory>

namespace faulty {

class FaultyPlane;
DEFINE_STANDARD_HANDLE(FaultyPlane, Geom_Plane)

class FaultyPlane : public Geom_Plane {
 public:
  FaultyPlane(const gp_Pln& plane, std::shared_ptr<std::atomic<bool>> armed) : Geom_Plane(plane), armed_(std::move(armed)) {}
  void D0(double u, double v, gp_Pnt& p) const override {
    fault_if_armed();
    Geom_Plane::D0(u, v, p);
  }
  void D1(double u, double v, gp_Pnt& p, gp_Vec& du, gp_Vec& dv) const override {
    fault_if_armed();
    Geom_Plane::D1(u, v, p, du, dv);
  }
  void D2(double u, double v, gp_Pnt& p, gp_Vec& du, gp_Vec& dv, gp_Vec& duu, gp_Vec& dvv, gp_Vec& duv) const override {
    fault_if_armed();
    Geom_Plane::D2(u, v, p, du, dv, duu, dvv, duv);
  }
  Handle(Geom_Geometry) Copy() const override { return new FaultyPlane(Pln(), armed_); }
  DEFINE_STANDARD_RTTI_INLINE(FaultyPlane, Geom_Plane)

 private:
  void fault_if_armed() const {
    if (!armed_->load()) return;
    static volatile int* volatile nowhere = nullptr;
    *nowhere = 1;  // SIGSEGV
  }
  std::shared_ptr<std::atomic<bool>> armed_;
};

/// A unit box whose top face (z = 1) lies on a FaultyPlane; `top` gets that face.
inline TopoDS_Shape box_with_faulty_top(const std::shared_ptr<std::atomic<bool>>& armed, TopoDS_Face* top) {
  TopoDS_Shape box = BRepPrimAPI_MakeBox(1, 1, 1).Shape();
  for (TopExp_Explorer ex(box, TopAbs_FACE); ex.More(); ex.Next()) {
    const TopoDS_Face& face = TopoDS::Face(ex.Current());
    TopLoc_Location where;
    Handle(Geom_Plane) plane = Handle(Geom_Plane)::DownCast(BRep_Tool::Surface(face, where));
    if (plane.IsNull() || std::abs(plane->Location().Z() - 1) > 1e-12 || std::abs(plane->Axis().Direction().Z()) < 0.5) continue;
    BRep_Builder().UpdateFace(face, new FaultyPlane(plane->Pln(), armed), where, BRep_Tool::Tolerance(face));
    *top = face;
  }
  return box;
}

}  // namespace faulty
