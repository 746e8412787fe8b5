// load_cad: read, heal, close into solids, fuse, index.
#include <Standard_Failure.hxx>
#include <TopExp_Explorer.hxx>

#include <sstream>

#include "cad/read.h"
#include "cad/occt_model.h"
#include "curvemesh/core/error.h"

namespace curvemesh {

CadModel load_cad(const std::string& path, const CadOptions& options, const Log& log) {
  Stopwatch clock;
  cad_detail::ReadResult read = cad_detail::read_cad_file(path, log);
  cad_detail::ClosedShape closed;
  try {
    closed = cad_detail::close_into_solids(read.shape, options.sew_tolerance_rel, log);
  } catch (const Standard_Failure& e) {
    throw Error(Stage::cad, ExitCode::input,
                "cad: " + path + ": healing/sewing failed: " + e.GetMessageString());
  }
  int n_solids = 0;
  for (TopExp_Explorer ex(closed.solids, TopAbs_SOLID); ex.More(); ex.Next()) ++n_solids;
  if (n_solids == 0) {
    std::ostringstream os;
    os << "cad: " << path << ": no closed solid (" << closed.free_edges << " free edges after sewing at tol "
       << closed.sew_tolerance << " = " << options.sew_tolerance_rel << " x diagonal)";
    throw Error(Stage::cad, ExitCode::input, os.str());
  }
  if (closed.open_faces > 0) {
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
  CadModel model = make_cad_model(closed.solids, seed, options);
  const int open_edges = cad_detail::count_free_edges(model.occt->shape);
  if (open_edges > 0) {  // a solid of the file is not closed: keep it, but say so
    model.info.free_edges += open_edges;
    log.info("cad: warning: the solids have " + std::to_string(open_edges) + " free edges");
  }
  std::ostringstream os;
  os << "cad: " << model.info.solids << (model.info.solids == 1 ? " solid, " : " solids, ") << model.info.faces
     << " faces, " << model.info.edges << " edges, units " << model.info.units
     << ", sewn: " << (model.info.sewn ? "yes" : "no") << " (" << clock.seconds() << " s)";
  log.info(os.str());
  os.str("");
  os << "cad: bbox diagonal " << model.info.bbox_diagonal << ", volume " << model.info.volume
     << ", shortest edge " << model.info.min_edge_length;
  log.verbose(os.str());
  return model;
}

}  // namespace curvemesh
