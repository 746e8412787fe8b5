// Reading STEP and IGES files in the file's own length unit.
#include <BRepBuilderAPI_Transform.hxx>
#include <IFSelect_ReturnStatus.hxx>
#include <IGESControl_Controller.hxx>
#include <IGESControl_Reader.hxx>
#include <IGESData_GlobalSection.hxx>
#include <IGESData_IGESModel.hxx>
#include <Message.hxx>
#include <Message_Messenger.hxx>
#include <STEPControl_Controller.hxx>
#include <STEPControl_Reader.hxx>
#include <StepBasic_UncertaintyMeasureWithUnit.hxx>
#include <StepData_StepModel.hxx>
#include <Standard_Failure.hxx>
#include <TColStd_SequenceOfAsciiString.hxx>
#include <gp_Trsf.hxx>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <sstream>

#include "cad/faults.h"
#include "cad/read.h"
#include "curvemesh/core/error.h"
#include "curvemesh/core/file_name.h"

namespace curvemesh::cad_detail {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& why) {
  throw Error(Stage::cad, ExitCode::input, "cad: " + path + ": " + why);
}

// OCCT's readers print to stdout through the default messenger; mute it while reading.
class MuteOcct {
 public:
  MuteOcct() : saved_(Message::DefaultMessenger()->Printers()) {
    Message::DefaultMessenger()->ChangePrinters().Clear();
  }
  ~MuteOcct() { Message::DefaultMessenger()->ChangePrinters() = saved_; }

 private:
  Message_SequenceOfPrinters saved_;
};

struct Unit {
  std::string name;    // ours
  double meters;
};

Unit unit_from_step_name(std::string name) {
  name = lower_case(name);
  if (name.find("milli") != std::string::npos) return {"mm", 1e-3};
  if (name.find("centi") != std::string::npos) return {"cm", 1e-2};
  if (name.find("micro") != std::string::npos) return {"um", 1e-6};
  if (name.find("kilo") != std::string::npos) return {"km", 1e3};
  if (name.find("inch") != std::string::npos) return {"in", 0.0254};
  if (name.find("foot") != std::string::npos || name.find("feet") != std::string::npos)
    return {"ft", 0.3048};
  if (name.find("metre") != std::string::npos || name.find("meter") != std::string::npos) return {"m", 1};
  return {"mm", 1e-3};
}

Unit unit_from_iges_flag(int flag) {
  switch (flag) {
    case 1: return {"in", 0.0254};
    case 4: return {"ft", 0.3048};
    case 5: return {"mi", 1609.344};
    case 6: return {"m", 1};
    case 7: return {"km", 1e3};
    case 8: return {"mil", 2.54e-5};
    case 9: return {"um", 1e-6};
    case 10: return {"cm", 1e-2};
    case 11: return {"uin", 2.54e-8};
    default: return {"mm", 1e-3};
  }
}

// "step", "iges", or "" from the first bytes and the last line of the file.
std::string sniff(const std::string& head, const std::string& tail) {
  size_t i = head.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;
  while (i < head.size() && std::isspace(static_cast<unsigned char>(head[i]))) ++i;
  if (head.compare(i, 12, "ISO-10303-21") == 0) return "step";
  const std::string first = head.substr(0, head.find('\n'));
  if (first.size() >= 73 && first[72] == 'S') return "iges";
  (void)tail;
  return "";
}

void check_complete(const std::string& path, const std::string& format, const std::string& tail) {
  if (format == "step" && tail.find("END-ISO-10303-21") == std::string::npos)
    fail(path, "truncated STEP file (no END-ISO-10303-21 at the end)");
  if (format == "iges") {
    std::string last = tail;
    while (!last.empty() && std::isspace(static_cast<unsigned char>(last.back()))) last.pop_back();
    last = last.substr(last.find_last_of('\n') == std::string::npos ? 0 : last.find_last_of('\n') + 1);
    if (last.size() < 73 || last[72] != 'T') fail(path, "truncated IGES file (no terminate section)");
  }
}

// The largest UNCERTAINTY_MEASURE_WITH_UNIT of the file, in the file's length unit (0: none).
double step_uncertainty(const STEPControl_Reader& reader) {
  double largest = 0;
  const Handle(StepData_StepModel) model = reader.StepModel();
  for (int i = 1; !model.IsNull() && i <= model->NbEntities(); ++i) {
    const auto u = Handle(StepBasic_UncertaintyMeasureWithUnit)::DownCast(model->Value(i));
    if (!u.IsNull() && std::isfinite(u->ValueComponent())) largest = std::max(largest, u->ValueComponent());
  }
  return largest;
}

TopoDS_Shape transfer_step(const std::string& path, Unit& unit, double& uncertainty, const Log& log) {
  STEPControl_Controller::Init();
  STEPControl_Reader reader;
  if (reader.ReadFile(path.c_str()) != IFSelect_RetDone) fail(path, "not a readable STEP file");
  uncertainty = step_uncertainty(reader);
  TColStd_SequenceOfAsciiString lengths, angles, solid_angles;
  reader.FileUnits(lengths, angles, solid_angles);
  unit = lengths.IsEmpty() ? Unit{"mm", 1e-3} : unit_from_step_name(lengths.First().ToCString());
  for (int i = 2; i <= lengths.Length(); ++i)
    if (unit_from_step_name(lengths(i).ToCString()).name != unit.name)
      log.info("cad: warning: several length units in the file; using " + unit.name);
  if (reader.NbRootsForTransfer() == 0) fail(path, "the STEP file holds no shape");
  reader.TransferRoots();
  if (reader.NbShapes() == 0) fail(path, "no shape could be transferred from the STEP file");
  return reader.OneShape();
}

TopoDS_Shape transfer_iges(const std::string& path, Unit& unit, double& uncertainty) {
  IGESControl_Controller::Init();
  IGESControl_Reader reader;
  if (reader.ReadFile(path.c_str()) != IFSelect_RetDone) fail(path, "not a readable IGES file");
  const IGESData_GlobalSection& global = reader.IGESModel()->GlobalSection();
  unit = unit_from_iges_flag(global.UnitFlag());
  if (global.UnitFlag() == 3 && !global.UnitName().IsNull())  // unit given by name only
    unit.name = lower_case(global.UnitName()->ToCString());
  // OCCT's own factor (mm per file unit), so that scaling back undoes its conversion exactly.
  if (global.UnitValue() > 0) unit.meters = global.UnitValue() * 1e-3;
  // IGES's "minimum user-intended resolution", in the file's unit.
  if (std::isfinite(global.Resolution()) && global.Resolution() > 0) uncertainty = global.Resolution();
  if (reader.NbRootsForTransfer() == 0) fail(path, "the IGES file holds no shape");
  reader.TransferRoots();
  if (reader.NbShapes() == 0) fail(path, "no shape could be transferred from the IGES file");
  return reader.OneShape();
}

}  // namespace

ReadResult read_cad_file(const std::string& path, const Log& log) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open the file (missing or unreadable)");
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size <= 0) fail(path, "the file is empty");
  std::string head(static_cast<size_t>(std::min<std::streamoff>(size, 4096)), '\0');
  in.seekg(0);
  in.read(&head[0], head.size());
  std::string tail(static_cast<size_t>(std::min<std::streamoff>(size, 4096)), '\0');
  in.seekg(size - static_cast<std::streamoff>(tail.size()));
  in.read(&tail[0], tail.size());

  const std::string dot = lower_extension(path);
  const std::string by_ext = (dot == ".step" || dot == ".stp")   ? "step"
                             : (dot == ".iges" || dot == ".igs") ? "iges"
                                                                 : "";
  const std::string by_content = sniff(head, tail);
  if (by_content.empty())
    fail(path, by_ext.empty() ? "not a STEP or IGES file" : "not a valid " + by_ext + " file (bad header)");
  if (!by_ext.empty() && by_ext != by_content)
    fail(path, "the extension says " + by_ext + " but the content is " + by_content);
  if (by_ext.empty()) log.verbose("cad: " + path + ": no STEP/IGES extension, content is " + by_content);
  check_complete(path, by_content, tail);

  ReadResult r;
  r.format = by_content;
  Unit unit;
  try {
    MuteOcct mute;
    r.shape = guarded_occt_call([&] {
      return r.format == "step" ? transfer_step(path, unit, r.uncertainty, log) : transfer_iges(path, unit, r.uncertainty);
    });
  } catch (const Standard_Failure& e) {
    fail(path, std::string("OpenCASCADE failed to read it (") + e.DynamicType()->Name() + "): " + e.GetMessageString());
  }
  if (r.shape.IsNull()) fail(path, "the file holds no shape");
  // OCCT transfers in millimetres (its default xstep.cascade.unit); scale back to the file's
  // unit so that coordinates are the ones written in the file.
  if (unit.meters != 1e-3) {
    try {
      gp_Trsf scale;
      scale.SetScale(gp_Pnt(0, 0, 0), 1e-3 / unit.meters);
      r.shape = guarded_occt_call([&] { return BRepBuilderAPI_Transform(r.shape, scale, Standard_True).Shape(); });
    } catch (const Standard_Failure& e) {
      fail(path, std::string("scaling to the file unit failed: ") + e.GetMessageString());
    }
  }
  r.units = unit.name;
  r.unit_in_meters = unit.meters;
  return r;
}

}  // namespace curvemesh::cad_detail
