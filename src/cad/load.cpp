// load_cad: read, heal, close into solids, fuse, index.
#include <Standard_Failure.hxx>
#include <TopExp_Explorer.hxx>

#include <cmath>
#include <sstream>

#include "cad/faults.h"
#include "cad/read.h"
#include "cad/occt_model.h"
#include "curvemesh/core/error.h"

namespace curvemesh {
namespace {

// Geometry that no mesher resolves: non-finite or empty bounds, no volume, or a shortest edge
// below options.min_edge_ratio x diagonal. Throws Error(cad, input) with the figures.
// Checked on the closed solids before fusing and indexing them (which can run for minutes on
// absurd scales), and on the model's own figures after.
void check_scale(const std::string& path, const Eigen::Vector3d& bbox_min, const Eigen::Vector3d& bbox_max,
                 double min_edge_length, const CadOptions& options) {
  std::ostringstream os;
  os << "cad: " << path << ": ";
  const double diagonal = (bbox_max - bbox_min).norm();
  const bool finite = bbox_min.allFinite() && bbox_max.allFinite() && std::isfinite(diagonal);
  if (!finite || !(diagonal > 0)) {
    os << (finite ? "empty" : "non-finite") << " bounding box (" << bbox_min.transpose() << ") - ("
       << bbox_max.transpose() << "), diagonal " << diagonal;
    throw Error(Stage::cad, ExitCode::input, os.str());
  }
  const double ratio = min_edge_length / diagonal;
  if (!(ratio >= options.min_edge_ratio)) {
    os << "absurd scale: shortest edge " << min_edge_length << " is " << ratio << " x the bounding-box diagonal "
       << diagonal << " (limit " << options.min_edge_ratio << "; are some coordinates scaled?)";
    throw Error(Stage::cad, ExitCode::input, os.str());
  }
}

void check_volume(const CadInfo& info) {
  if (std::isfinite(info.volume) && info.volume > 0) return;
  std::ostringstream os;
  os << "cad: " << info.path << ": the solids have no finite volume (" << info.volume << ", diagonal "
     << info.bbox_diagonal << ")";
  throw Error(Stage::cad, ExitCode::input, os.str());
}

[[noreturn]] void occt_failure(const std::string& path, const char* what, const Standard_Failure& e) {
  throw Error(Stage::cad, ExitCode::input,
              "cad: " + path + ": " + what + " failed (" + e.DynamicType()->Name() + "): " + e.GetMessageString());
}

}  // namespace

CadModel load_cad(const std::string& path, const CadOptions& options, const Log& log) {
  Stopwatch clock;
  cad_detail::ReadResult read = cad_detail::read_cad_file(path, log);
  check_deadline(options.deadline, Stage::cad, "after reading");
  const double read_seconds = clock.seconds();
  cad_detail::ClosedShape closed;
  try {
    closed = cad_detail::guarded_occt_call(
        [&] { return cad_detail::close_into_solids(read.shape, options, read.uncertainty, log); });
  } catch (const Standard_Failure& e) {
    occt_failure(path, "healing/sewing", e);
  }
  int n_solids = 0;
  for (TopExp_Explorer ex(closed.solids, TopAbs_SOLID); ex.More(); ex.Next()) ++n_solids;
  if (options.surface_only) {
    int n_faces = 0;
    for (TopExp_Explorer ex(closed.surfaces, TopAbs_FACE); ex.More(); ex.Next()) ++n_faces;
    if (n_faces == 0) throw Error(Stage::cad, ExitCode::input, "cad: " + path + ": no face");
  } else if (n_solids == 0 && closed.tolerances_tried == 0)
    throw Error(Stage::cad, ExitCode::input,
                "cad: " + path + ": no solid with a volume (the file's solids are empty or degenerate)");
  if (n_solids == 0 && !options.surface_only) {
    std::ostringstream os;
    os << "cad: " << path << ": no closed solid (" << closed.free_edges << " free edges after sewing at tol "
       << closed.sew_tolerance << " = " << options.sew_tolerance_rel << " x diagonal";
    if (closed.tolerances_tried > 1)
      os << "; " << closed.tolerances_tried - 1 << " larger tolerance(s) up to "
         << std::max(options.max_sew_tolerance_rel, options.sew_tolerance_rel) << " x diagonal (or the file's own "
         << read.uncertainty << ") did not close it either";
    os << ")";
    throw Error(Stage::cad, ExitCode::input, os.str());
  }
  if (closed.open_faces > 0 && !options.surface_only) {
    std::ostringstream os;
    os << "cad: warning: " << closed.open_faces << " faces are in no closed solid and are ignored";
    log.info(os.str());
  }
  CadInfo seed;
  seed.path = path;
  seed.format = read.format;
  seed.units = read.units;
  seed.unit_in_meters = read.unit_in_meters;
  seed.free_edges = closed.free_edges;
  seed.sewn = closed.sewn;
  seed.sew_tolerance = closed.sewn ? closed.sew_tolerance : 0;
  seed.sew_attempts = closed.tolerances_tried;
  const double close_seconds = clock.seconds() - read_seconds;
  CadModel model;
  int open_edges = 0;
  try {
    cad_detail::guarded_occt_call([&] {
      const TopoDS_Shape& kept = options.surface_only ? closed.surfaces : closed.solids;
      const cad_detail::ScaleFacts scale = cad_detail::measure_scale(kept);
      check_scale(path, scale.bbox_min, scale.bbox_max, scale.min_edge_length, options);
      model = make_cad_model(kept, seed, options);
      open_edges = cad_detail::count_free_edges(model.occt->shape);
      return 0;
    });
  } catch (const Standard_Failure& e) {
    occt_failure(path, "building the model", e);
  }
  check_scale(path, model.info.bbox_min, model.info.bbox_max, model.info.min_edge_length, options);
  if (!options.surface_only) check_volume(model.info);
  if (open_edges > 0 && !options.surface_only) {  // a solid of the file is not closed: keep it, but say so
    model.info.free_edges += open_edges;
    log.info("cad: warning: the solids have " + std::to_string(open_edges) + " free edges");
  }
  std::ostringstream os;
  os << "cad: " << model.info.solids << (model.info.solids == 1 ? " solid, " : " solids, ") << model.info.faces
     << " faces, " << model.info.edges << " edges, units " << model.info.units
     << ", sewn: " << (model.info.sewn ? "yes" : "no") << " (" << clock.seconds() << " s)";
  log.info(os.str());
  if (model.info.sewn) {
    os.str("");
    os << "cad: sewing closed the loose faces at tol " << model.info.sew_tolerance << " = "
       << model.info.sew_tolerance / model.info.bbox_diagonal << " x diagonal (" << closed.tolerances_tried
       << " tolerance(s) tried)";
    (closed.tolerances_tried > 1 ? log.info(os.str()) : log.verbose(os.str()));
  }
  os.str("");
  os << "cad: read " << read_seconds << " s, healing/sewing " << close_seconds << " s, model "
     << clock.seconds() - read_seconds - close_seconds << " s (fuse " << model.info.fuse_seconds << " s)";
  log.verbose(os.str());
  os.str("");
  os << "cad: bbox diagonal " << model.info.bbox_diagonal << ", volume " << model.info.volume
     << ", shortest edge " << model.info.min_edge_length;
  log.verbose(os.str());
  return model;
}

}  // namespace curvemesh
