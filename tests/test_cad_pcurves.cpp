// A pcurve that strays from its 3D curve (as sewing's approximation made one on cad-real's t106) is
// projected again; consistent ones are left alone.
#include <gtest/gtest.h>

#include <BRepPrimAPI_MakeBox.hxx>
#include <BRep_Builder.hxx>
#include <BRep_Tool.hxx>
#include <Geom2d_BSplineCurve.hxx>
#include <TColStd_Array1OfInteger.hxx>
#include <TColStd_Array1OfReal.hxx>
#include <TColgp_Array1OfPnt2d.hxx>
#include <TopExp_Explorer.hxx>
#include <TopoDS.hxx>
#include <gp_Pnt2d.hxx>

#include "cad/read.h"

namespace {

using namespace curvemesh::cad_detail;

// The pcurve of `edge` on `face` replaced by a degree-1 B-spline through 9 points of it, the middle
// one moved by 0.3 in (u, v): a spike a quarter of the edge long.
void put_spike(const TopoDS_Edge& edge, const TopoDS_Face& face) {
  double t0 = 0, t1 = 0;
  const Handle(Geom2d_Curve) line = BRep_Tool::CurveOnSurface(edge, face, t0, t1);
  TColgp_Array1OfPnt2d poles(1, 9);
  TColStd_Array1OfReal knots(1, 9);
  TColStd_Array1OfInteger mults(1, 9);
  for (int i = 1; i <= 9; ++i) {
    const double t = t0 + (t1 - t0) * (i - 1) / 8;
    poles(i) = line->Value(t);
    knots(i) = t;
    mults(i) = (i == 1 || i == 9) ? 2 : 1;
  }
  poles(5).SetCoord(poles(5).X() + 0.3, poles(5).Y() + 0.3);
  BRep_Builder().UpdateEdge(edge, new Geom2d_BSplineCurve(poles, knots, mults, 1), face, BRep_Tool::Tolerance(edge));
  BRep_Builder().Range(edge, face, t0, t1);
}

TEST(CadPcurves, AStrayPcurveIsProjectedAgainFromTheCurve) {
  const TopoDS_Shape box = BRepPrimAPI_MakeBox(1, 1, 1).Shape();
  EXPECT_EQ(reproject_stray_pcurves(box, 1e-6), 0);  // a consistent model is left as it is
  const TopoDS_Face face = TopoDS::Face(TopExp_Explorer(box, TopAbs_FACE).Current());
  const TopoDS_Edge edge = TopoDS::Edge(TopExp_Explorer(face, TopAbs_EDGE).Current());
  const double tolerance = BRep_Tool::Tolerance(edge);
  EXPECT_LT(pcurve_deviation(edge, face), tolerance);
  put_spike(edge, face);
  EXPECT_GT(pcurve_deviation(edge, face), 0.1);
  EXPECT_EQ(reproject_stray_pcurves(box, 1e-6), 1);
  EXPECT_LT(pcurve_deviation(edge, face), tolerance);
  EXPECT_EQ(reproject_stray_pcurves(box, 1e-6), 0);
}

}  // namespace
