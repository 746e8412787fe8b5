// The Python module `curvemesh`: the whole job as one call, with the mesh as numpy arrays.
//   import curvemesh
//   r = curvemesh.mesh("part.step", size=5.0)   # certified P2 mesh, or curvemesh.Error
//   r["nodes"] (#N, 3), r["tets"] (#T, 10, Gmsh's node order), r["report"] (the CLI's JSON report)
// The mesh is in the CAD file's unit (r["report"]["units"]). curvemesh.to_meshio(r) (__init__.py)
// makes a meshio.Mesh.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>

#include "curvemesh/core/error.h"
#include "curvemesh/core/log.h"
#include "curvemesh/pipeline/pipeline.h"
#include "curvemesh/pipeline/report.h"

namespace py = pybind11;
namespace cm = curvemesh;

namespace {

// The mesh's arrays (copies) into `out`; the same keys for the linear and the curved mesh.
template <class Tets, class Tris>
void put_mesh(int order, const cm::Points& nodes, const Tets& tets, const cm::Tags& region, const Tris& triangles,
              const cm::Tags& faces, const cm::Tags& dim, const cm::Tags& entity, py::dict* out) {
  (*out)["order"] = order;
  (*out)["nodes"] = nodes;
  (*out)["tets"] = tets;
  (*out)["tet_region"] = region;
  (*out)["boundary_triangles"] = triangles;
  (*out)["boundary_face"] = faces;
  (*out)["node_dim"] = dim;
  (*out)["node_entity"] = entity;
}

// A dict of the mesh as numpy arrays and the report as a Python dict (through JSON text).
py::dict result_dict(const cm::PipelineResult& result) {
  py::dict out;
  const py::module_ json = py::module_::import("json");
  out["report"] = json.attr("loads")(cm::report_json(result, "").dump());
  if (result.curving) {
    const cm::QuadraticTetMesh& m = result.curving->mesh;
    put_mesh(2, m.nodes, m.tets, m.tet_region, m.boundary_triangles, m.boundary_face, m.node_dim, m.node_entity, &out);
  } else if (result.high_order) {
    const cm::HighOrderTetMesh& m = result.high_order->mesh;
    put_mesh(m.order, m.nodes, m.tets, m.tet_region, m.boundary_triangles, m.boundary_face, m.node_dim, m.node_entity,
             &out);
  } else {
    const cm::TetMesh& m = result.volume;
    put_mesh(1, m.vertices, m.tets, m.tet_region, m.boundary_triangles, m.boundary_face, m.vertex_on.dim,
             m.vertex_on.entity, &out);
  }
  if (result.partition) out["tet_partition"] = result.partition->tet_partition;
  return out;
}

py::dict mesh(const std::string& path, double size, int order, int threads, bool optimize, double time_limit,
              bool verbose, int partitions) {
  cm::PipelineOptions options;
  options.input = path;
  options.size = size;
  options.order = order;
  options.threads = threads;
  options.optimize = optimize;
  options.time_limit_seconds = time_limit;
  options.partitions = partitions;
  cm::PipelineResult result;
  {
    py::gil_scoped_release release;  // the job runs its own threads; Python waits
    result = cm::run_pipeline(options, verbose ? cm::Log{} : cm::silent_log());
  }
  return result_dict(result);
}

}  // namespace

PYBIND11_MODULE(_curvemesh, m) {
  m.doc() = "curvemesh: CAD (STEP/IGES) -> certified curved P2 tetrahedral mesh on the CAD";
  static py::exception<cm::Error> error(m, "Error");
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const cm::Error& e) {
      // The message, with the stage and exit code the CLI would give as attributes.
      PyObject* type = error.ptr();
      py::object instance = py::reinterpret_steal<py::object>(PyObject_CallFunction(type, "s", e.what()));
      instance.attr("stage") = cm::stage_name(e.stage());
      instance.attr("exit_code") = static_cast<int>(e.code());
      PyErr_SetObject(type, instance.ptr());
    }
  });
  m.def("mesh", &mesh, py::arg("path"), py::arg("size") = 0.0, py::arg("order") = 2, py::arg("threads") = 0,
        py::arg("optimize") = true, py::arg("time_limit") = 0.0, py::arg("verbose") = false, py::arg("partitions") = 1,
        "Meshes a STEP/IGES file: a certified curved mesh (order 2) or the linear one (order 1), as a dict of\n"
        "numpy arrays (nodes, tets in Gmsh's node order, tet_region, boundary_triangles, boundary_face,\n"
        "node_dim, node_entity; with partitions > 1 also tet_partition, 1..partitions, by METIS) and\n"
        "'report', the CLI's JSON report. size 0: 0.05 x the bounding-box diagonal; threads 0: all cores\n"
        "(the mesh does not depend on it). Raises curvemesh.Error (with .stage and .exit_code, as the\n"
        "CLI's) on bad input or a mesh that cannot be certified.");
}
