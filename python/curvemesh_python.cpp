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

// A dict of the written mesh (output_mesh_data: the groups and names the CLI writes) as numpy
// arrays, and the report as a Python dict (through JSON text).
py::dict result_dict(const cm::PipelineResult& result) {
  py::dict out;
  const py::module_ json = py::module_::import("json");
  out["report"] = json.attr("loads")(cm::report_json(result, "").dump());
  const cm::io::VolumeMeshData data = cm::output_mesh_data(result);
  out["order"] = data.order;
  out["nodes"] = data.nodes;
  out["tets"] = data.tets;
  out["tet_region"] = data.tet_region;
  out["boundary_triangles"] = data.triangles;
  out["boundary_face"] = data.triangle_face;
  out["node_dim"] = data.node_dim;
  out["node_entity"] = data.node_entity;
  out["region_names"] = data.region_names;
  out["face_names"] = data.face_names;
  if (data.tet_partition.size() > 0) out["tet_partition"] = data.tet_partition;
  return out;
}

py::dict mesh(const std::string& path, double size, int order, int threads, bool optimize, double time_limit,
              bool verbose, int partitions, const std::string& input_mesh, const std::string& bl_faces, int bl_layers,
              double bl_first, double bl_thickness, double bl_growth) {
  cm::PipelineOptions options;
  options.input = path;
  options.input_mesh = input_mesh;
  options.size = size;
  options.order = order;
  options.threads = threads;
  options.optimize = optimize;
  options.time_limit_seconds = time_limit;
  options.partitions = partitions;
  options.boundary_layer_faces = bl_faces;
  options.boundary_layer.layers = bl_layers;
  options.boundary_layer.first_height = bl_first;
  options.boundary_layer.thickness = bl_thickness;
  options.boundary_layer.growth = bl_growth;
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
        py::arg("mesh") = "", py::arg("bl_faces") = "", py::arg("bl_layers") = 10, py::arg("bl_first") = 0.0,
        py::arg("bl_thickness") = 0.0, py::arg("bl_growth") = 1.2,
        "Meshes a STEP/IGES file: a certified curved mesh (order 2) or the linear one (order 1), as a dict of\n"
        "numpy arrays (nodes, tets in Gmsh's node order, tet_region, boundary_triangles, boundary_face,\n"
        "node_dim, node_entity, region_names and face_names (group names by tag, where the job named them);\n"
        "with partitions > 1 also tet_partition, 1..partitions, by METIS) and\n"
        "'report', the CLI's JSON report. size 0: 0.05 x the bounding-box diagonal; threads 0: all cores\n"
        "(the mesh does not depend on it). Raises curvemesh.Error (with .stage and .exit_code, as the\n"
        "CLI's) on bad input or a mesh that cannot be certified. As the CLI's options: mesh (--mesh: curve\n"
        "this linear tet mesh of the CAD instead of meshing it), bl_faces, bl_layers, bl_first,\n"
        "bl_thickness, bl_growth (--bl-faces ...: boundary layers, lengths in the CAD file's unit).");
}
