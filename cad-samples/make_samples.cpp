// make_samples: builds curvemesh's own STEP samples with OpenCASCADE and writes them
// (AP214, millimetres, fixed header) into the folder given as argv[1].
//
//   build/bin/make_samples cad-samples
//
// bracket.step        L-bracket 60 x 40 x 60 mm, 6 mm thick, filleted bend, 2 through holes
// cylinder_hole.step  cylinder r 20 h 50 with an off-axis through hole r 4
// sphere_in_box.step  40 mm box minus a centred sphere r 14 (one solid with a spherical void)
// wing_in_box.step    box minus a tapered, swept NACA 0012 B-spline wing (loft of 3 sections)
// torus.step          solid torus R 20, r 6
// two_boxes.step      two touching boxes 30 x 20 x 20 and 20 x 20 x 20 (one shared face)
// 2d/notched_plate.step  a planar face in z = 0 (a 2D domain, the paper's first 2D case): plate
//                     100 x 60 with a circular notch r 26 bitten out of its top edge and two holes
//                     r 7 and r 5 (non-convex, curved boundaries)
// 2d/trefoil_in_square.step  a square 60 x 60 in z = 0 minus a trefoil-like hole r = 10 (1 + 0.2 cos 3θ)
//                     (one periodic B-spline edge; the paper's boundary-layer case)
// 2d/rae2822_in_box.step  a box 350 x 200 in z = 0 minus an RAE 2822 airfoil of chord 100 (one
//                     B-spline edge through the public coordinates, trailing edge to leading edge
//                     and back; the paper's third 2D case)
#include <APIHeaderSection_MakeHeader.hxx>
#include <BRepAlgoAPI_Cut.hxx>
#include <BRepBuilderAPI_MakeEdge.hxx>
#include <BRepBuilderAPI_MakePolygon.hxx>
#include <BRepBuilderAPI_MakeFace.hxx>
#include <GC_MakeCircle.hxx>
#include <gp_Circ.hxx>
#include <gp_Pln.hxx>
#include <BRepBuilderAPI_MakeWire.hxx>
#include <BRepFilletAPI_MakeFillet.hxx>
#include <BRepOffsetAPI_ThruSections.hxx>
#include <BRepPrimAPI_MakeBox.hxx>
#include <BRepPrimAPI_MakeCylinder.hxx>
#include <BRepPrimAPI_MakePrism.hxx>
#include <BRepPrimAPI_MakeSphere.hxx>
#include <BRepPrimAPI_MakeTorus.hxx>
#include <BRep_Builder.hxx>
#include <BRep_Tool.hxx>
#include <GeomAPI_Interpolate.hxx>
#include <Geom_BSplineCurve.hxx>
#include <Interface_Static.hxx>
#include <Message.hxx>
#include <Message_Messenger.hxx>
#include <Message_PrinterOStream.hxx>
#include <STEPControl_Controller.hxx>
#include <STEPControl_Writer.hxx>
#include <Standard_Failure.hxx>
#include <TColgp_HArray1OfPnt.hxx>
#include <TopExp.hxx>
#include <TopExp_Explorer.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Compound.hxx>
#include <gp_Ax2.hxx>

#include <cmath>
#include <iostream>
#include <string>
#include <vector>

namespace {

TopoDS_Shape cut(const TopoDS_Shape& a, const TopoDS_Shape& b) {
  BRepAlgoAPI_Cut op(a, b);
  if (!op.IsDone()) throw std::runtime_error("boolean cut failed");
  return op.Shape();
}

TopoDS_Shape bracket() {
  const double L = 60, W = 40, T = 6;
  // L profile in the xz plane, extruded along y.
  BRepBuilderAPI_MakePolygon profile;
  for (const auto& p : std::vector<gp_Pnt>{{0, 0, 0}, {L, 0, 0}, {L, 0, T}, {T, 0, T}, {T, 0, L}, {0, 0, L}})
    profile.Add(p);
  profile.Close();
  TopoDS_Shape s = BRepPrimAPI_MakePrism(BRepBuilderAPI_MakeFace(profile.Wire()).Face(), gp_Vec(0, W, 0)).Shape();
  // Fillet the two bend edges (the lines along y at x = z = T inside and x = z = 0 outside).
  BRepFilletAPI_MakeFillet fillet(s);
  for (TopExp_Explorer ex(s, TopAbs_EDGE); ex.More(); ex.Next()) {
    const TopoDS_Edge& e = TopoDS::Edge(ex.Current());
    const gp_Pnt a = BRep_Tool::Pnt(TopExp::FirstVertex(e)), b = BRep_Tool::Pnt(TopExp::LastVertex(e));
    if (std::abs(a.X() - b.X()) > 1e-9 || std::abs(a.Z() - b.Z()) > 1e-9) continue;
    if (std::abs(a.X() - T) < 1e-9 && std::abs(a.Z() - T) < 1e-9) fillet.Add(5.0, e);
    if (std::abs(a.X()) < 1e-9 && std::abs(a.Z()) < 1e-9) fillet.Add(11.0, e);
  }
  fillet.Build();
  if (!fillet.IsDone()) throw std::runtime_error("bracket fillet failed");
  s = fillet.Shape();
  s = cut(s, BRepPrimAPI_MakeCylinder(gp_Ax2(gp_Pnt(38, W / 2, -1), gp::DZ()), 5, T + 2).Shape());
  s = cut(s, BRepPrimAPI_MakeCylinder(gp_Ax2(gp_Pnt(-1, W / 2, 38), gp::DX()), 5, T + 2).Shape());
  return s;
}

TopoDS_Shape cylinder_hole() {
  const TopoDS_Shape c = BRepPrimAPI_MakeCylinder(20, 50).Shape();
  return cut(c, BRepPrimAPI_MakeCylinder(gp_Ax2(gp_Pnt(-30, 8, 25), gp::DX()), 4, 60).Shape());
}

TopoDS_Shape sphere_in_box() {
  const TopoDS_Shape box = BRepPrimAPI_MakeBox(gp_Pnt(-20, -20, -20), 40, 40, 40).Shape();
  return cut(box, BRepPrimAPI_MakeSphere(14).Shape());
}

// NACA 00tt half thickness (closed trailing edge), chord 1.
double naca_thickness(double x, double t) {
  return 5 * t * (0.2969 * std::sqrt(x) - 0.1260 * x - 0.3516 * x * x + 0.2843 * x * x * x - 0.1036 * x * x * x * x);
}

// One airfoil section at span y: two B-spline edges (upper, lower) from TE to LE, tangent-continuous at the LE.
TopoDS_Wire naca_section(double y, double chord, double x_le, double t) {
  const int n = 25;
  TopoDS_Edge edges[2];
  for (int side = 0; side < 2; ++side) {
    Handle(TColgp_HArray1OfPnt) pts = new TColgp_HArray1OfPnt(1, n);
    for (int i = 0; i < n; ++i) {
      const double beta = M_PI * i / (n - 1);
      const double x = 0.5 * (1 + std::cos(beta));  // 1 (TE) -> 0 (LE)
      const double z = (side == 0 ? 1 : -1) * naca_thickness(x, t);
      pts->SetValue(i + 1, gp_Pnt(x_le + chord * x, y, chord * z));
    }
    GeomAPI_Interpolate interp(pts, Standard_False, 1e-9);
    interp.Load(gp_Vec(-1, 0, 0), gp_Vec(0, 0, side == 0 ? -1 : 1), Standard_True);
    interp.Perform();
    if (!interp.IsDone()) throw std::runtime_error("airfoil interpolation failed");
    edges[side] = BRepBuilderAPI_MakeEdge(interp.Curve()).Edge();
  }
  BRepBuilderAPI_MakeWire wire(edges[0], edges[1]);
  if (!wire.IsDone()) throw std::runtime_error("airfoil wire failed");
  return wire.Wire();
}

TopoDS_Shape wing_in_box() {
  BRepOffsetAPI_ThruSections loft(Standard_True, Standard_False);
  loft.AddWire(naca_section(-5, 40, 0, 0.12));
  loft.AddWire(naca_section(12, 35, 3, 0.12));
  loft.AddWire(naca_section(30, 28, 7, 0.12));
  loft.Build();
  if (!loft.IsDone()) throw std::runtime_error("wing loft failed");
  const TopoDS_Shape box = BRepPrimAPI_MakeBox(gp_Pnt(-20, 0, -25), 90, 50, 50).Shape();
  return cut(box, loft.Shape());
}

// A cylinder r 5 across a 80 x 40 x 20 box, wall to wall along z (a 2.5D cylinder in a channel):
// its face meets both walls, where a boundary layer on it must lie on them.
TopoDS_Shape cylinder_in_box() {
  const TopoDS_Shape box = BRepPrimAPI_MakeBox(gp_Pnt(-20, -20, 0), 80, 40, 20).Shape();
  return cut(box, BRepPrimAPI_MakeCylinder(gp_Ax2(gp_Pnt(0, 0, -5), gp::DZ()), 5, 30).Shape());
}

TopoDS_Shape torus() { return BRepPrimAPI_MakeTorus(20, 6).Shape(); }

TopoDS_Shape two_boxes() {
  TopoDS_Compound c;
  BRep_Builder b;
  b.MakeCompound(c);
  b.Add(c, BRepPrimAPI_MakeBox(gp_Pnt(0, 0, 0), 30, 20, 20).Shape());
  b.Add(c, BRepPrimAPI_MakeBox(gp_Pnt(30, 0, 0), 20, 20, 20).Shape());
  return c;
}

TopoDS_Face disk(double x, double y, double r) {
  const gp_Circ circle(gp_Ax2(gp_Pnt(x, y, 0), gp_Dir(0, 0, 1)), r);
  const TopoDS_Wire wire = BRepBuilderAPI_MakeWire(BRepBuilderAPI_MakeEdge(circle).Edge()).Wire();
  return BRepBuilderAPI_MakeFace(gp_Pln(gp::XOY()), wire).Face();
}

TopoDS_Shape notched_plate() {
  BRepBuilderAPI_MakePolygon outline(gp_Pnt(0, 0, 0), gp_Pnt(100, 0, 0), gp_Pnt(100, 60, 0), gp_Pnt(0, 60, 0), true);
  TopoDS_Shape plate = BRepBuilderAPI_MakeFace(gp_Pln(gp::XOY()), outline.Wire()).Face();
  plate = cut(plate, disk(50, 66, 26));
  plate = cut(plate, disk(20, 20, 7));
  return cut(plate, disk(80, 18, 5));
}

TopoDS_Face face_in_z0(const TopoDS_Wire& wire) {
  BRepBuilderAPI_MakeFace face(gp_Pln(gp::XOY()), wire);
  if (!face.IsDone()) throw std::runtime_error("planar face failed");
  return face.Face();
}

TopoDS_Shape rectangle(double x0, double y0, double x1, double y1) {
  BRepBuilderAPI_MakePolygon outline(gp_Pnt(x0, y0, 0), gp_Pnt(x1, y0, 0), gp_Pnt(x1, y1, 0), gp_Pnt(x0, y1, 0), true);
  return face_in_z0(outline.Wire());
}

TopoDS_Shape trefoil_in_square() {
  const int n = 48;
  Handle(TColgp_HArray1OfPnt) pts = new TColgp_HArray1OfPnt(1, n);
  for (int i = 0; i < n; ++i) {
    const double t = 2 * M_PI * i / n, r = 10 * (1 + 0.2 * std::cos(3 * t));
    pts->SetValue(i + 1, gp_Pnt(r * std::cos(t), r * std::sin(t), 0));
  }
  GeomAPI_Interpolate interp(pts, Standard_True, 1e-9);
  interp.Perform();
  if (!interp.IsDone()) throw std::runtime_error("trefoil interpolation failed");
  const TopoDS_Wire wire = BRepBuilderAPI_MakeWire(BRepBuilderAPI_MakeEdge(interp.Curve()).Edge()).Wire();
  return cut(rectangle(-30, -30, 30, 30), face_in_z0(wire));
}

// RAE 2822, upper surface from the trailing edge to the leading edge (x, y per chord; the lower
// surface has the same x). Coordinates as published (e.g. the UIUC airfoil database's rae2822.dat).
constexpr double kRaeX[] = {1, 0.999398, 0.997592, 0.994588, 0.990393, 0.985016, 0.97847, 0.970772, 0.96194,
                            0.951995, 0.940961, 0.928864, 0.915735, 0.901604, 0.886505, 0.870476, 0.853553,
                            0.835779, 0.817197, 0.79785, 0.777785, 0.757051, 0.735698, 0.713778, 0.691342,
                            0.668445, 0.645142, 0.62149, 0.597545, 0.573365, 0.549009, 0.524534, 0.5, 0.475466,
                            0.450991, 0.426635, 0.402455, 0.37851, 0.354858, 0.331555, 0.308658, 0.286222,
                            0.264302, 0.242949, 0.222215, 0.20215, 0.182803, 0.164221, 0.146447, 0.129524,
                            0.113495, 0.098396, 0.084265, 0.071136, 0.059039, 0.048005, 0.03806, 0.029228,
                            0.02153, 0.014984, 0.009607, 0.005412, 0.002408, 0.000602, 0};
constexpr double kRaeUpper[] = {0, 0.000128, 0.00051, 0.001137, 0.002001, 0.003092, 0.004401, 0.005915, 0.007622,
                                0.009508, 0.011562, 0.013769, 0.016113, 0.01858, 0.021153, 0.023817, 0.026554,
                                0.029347, 0.032176, 0.035017, 0.037847, 0.040641, 0.043377, 0.046029, 0.048575,
                                0.050993, 0.053258, 0.055344, 0.057218, 0.058845, 0.060194, 0.061254, 0.062029,
                                0.06253, 0.062774, 0.062779, 0.062562, 0.062133, 0.061497, 0.06066, 0.059629,
                                0.058414, 0.057026, 0.05547, 0.053753, 0.051885, 0.049874, 0.047729, 0.045457,
                                0.043071, 0.040585, 0.038011, 0.03536, 0.032644, 0.029874, 0.027062, 0.024219,
                                0.021348, 0.018441, 0.015489, 0.01248, 0.009416, 0.006306, 0.003165, 0};
constexpr double kRaeLower[] = {0, 0.000035, 0.000137, 0.000296, 0.000497, 0.000719, 0.000935, 0.001112, 0.001212,
                                0.001197, 0.001033, 0.000694, 0.000157, -0.0006, -0.001592, -0.002829, -0.004314,
                                -0.006048, -0.008027, -0.010244, -0.01269, -0.015357, -0.018232, -0.021289,
                                -0.024495, -0.027814, -0.031207, -0.034631, -0.038043, -0.041397, -0.044642,
                                -0.047719, -0.050563, -0.053099, -0.055257, -0.056979, -0.058224, -0.058974,
                                -0.059236, -0.059046, -0.058459, -0.057547, -0.056376, -0.054994, -0.053427,
                                -0.051694, -0.049805, -0.047773, -0.04561, -0.043326, -0.040929, -0.038431,
                                -0.035843, -0.03317, -0.030416, -0.027586, -0.024685, -0.021722, -0.018707,
                                -0.015649, -0.012559, -0.009443, -0.006308, -0.00316, 0};

// The airfoil (chord 100) as one B-spline edge through the upper points from the trailing edge to
// the leading edge and the lower ones back: smooth at the leading edge, a corner at the trailing edge.
TopoDS_Shape rae2822_in_box() {
  const int n = static_cast<int>(sizeof(kRaeX) / sizeof(kRaeX[0]));
  Handle(TColgp_HArray1OfPnt) pts = new TColgp_HArray1OfPnt(1, 2 * n - 1);
  for (int i = 0; i < n; ++i) pts->SetValue(i + 1, gp_Pnt(100 * kRaeX[i], 100 * kRaeUpper[i], 0));
  for (int i = 1; i < n; ++i) pts->SetValue(n + i, gp_Pnt(100 * kRaeX[n - 1 - i], 100 * kRaeLower[n - 1 - i], 0));
  GeomAPI_Interpolate interp(pts, Standard_False, 1e-9);
  interp.Perform();
  if (!interp.IsDone()) throw std::runtime_error("airfoil interpolation failed");
  const TopoDS_Wire wire = BRepBuilderAPI_MakeWire(BRepBuilderAPI_MakeEdge(interp.Curve()).Edge()).Wire();
  return cut(rectangle(-100, -100, 250, 100), face_in_z0(wire));
}

void write_step(const TopoDS_Shape& shape, const std::string& path, const std::string& name) {
  STEPControl_Writer writer;
  Interface_Static::SetCVal("write.step.schema", "AP214IS");
  Interface_Static::SetCVal("write.step.unit", "MM");
  if (writer.Transfer(shape, STEPControl_AsIs) != IFSelect_RetDone) throw std::runtime_error("STEP transfer failed");
  // A fixed header, so that regenerating gives identical files.
  APIHeaderSection_MakeHeader header(writer.Model());
  header.SetName(new TCollection_HAsciiString(name.c_str()));
  header.SetTimeStamp(new TCollection_HAsciiString("2024-01-01T00:00:00"));
  header.SetAuthorValue(1, new TCollection_HAsciiString("curvemesh make_samples"));
  header.SetOrganizationValue(1, new TCollection_HAsciiString("curvemesh"));
  header.SetOriginatingSystem(new TCollection_HAsciiString("curvemesh make_samples (OpenCASCADE)"));
  header.SetAuthorisation(new TCollection_HAsciiString(""));
  if (writer.Write(path.c_str()) != IFSelect_RetDone) throw std::runtime_error("cannot write " + path);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: make_samples <output folder>\n";
    return 2;
  }
  const std::string dir = argv[1];
  Message::DefaultMessenger()->RemovePrinters(STANDARD_TYPE(Message_PrinterOStream));  // OCCT's chatter
  STEPControl_Controller::Init();
  struct Sample {
    const char* name;
    TopoDS_Shape (*make)();
  };
  const Sample samples[] = {{"bracket", bracket},   {"cylinder_hole", cylinder_hole}, {"sphere_in_box", sphere_in_box},
                            {"wing_in_box", wing_in_box}, {"torus", torus},       {"two_boxes", two_boxes}, {"cylinder_in_box", cylinder_in_box},
                            {"2d/notched_plate", notched_plate}, {"2d/trefoil_in_square", trefoil_in_square},
                            {"2d/rae2822_in_box", rae2822_in_box}};
  try {
    for (const Sample& s : samples) {
      const std::string path = dir + "/" + s.name + ".step";
      write_step(s.make(), path, std::string(s.name) + ".step");
      std::cerr << "wrote " << path << "\n";
    }
  } catch (const Standard_Failure& e) {
    std::cerr << "make_samples: OpenCASCADE failure: " << e.GetMessageString() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "make_samples: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
