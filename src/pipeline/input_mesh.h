// pipeline, private: a linear tet mesh made elsewhere (Gmsh .msh 2.2 / 4.1, Medit .mesh), read,
// split into tets where it has prisms or pyramids, and classified on the CAD it was made from
// (classify_input_mesh), so that the stages from curving on run on it as on a TetGen mesh.
#pragma once

#include <map>
#include <string>

#include "curvemesh/cad/cad.h"
#include "curvemesh/core/log.h"
#include "curvemesh/core/mesh.h"
#include "curvemesh/pipeline/pipeline.h"

namespace curvemesh::pipeline_detail {

/// What was read, in the file's numbering (nodes in file order, 0-based).
struct InputMesh {
  std::string format;        // "msh 4.1 binary", "msh 2.2 ascii", "medit"
  Points nodes;
  Tets tets;                 // positively oriented; prisms and pyramids split (split_mixed_elements)
  Tags tet_group;            // the input's volume tag: physical, else elementary (Gmsh), Medit ref
  Tags tet_entity;           // Gmsh's elementary tag (a CAD solid, unchecked), Medit's ref
  Tris triangles;            // the triangles the file lists
  Tags triangle_group;       // their tag: physical, else elementary / ref
  Tags triangle_entity;      // Gmsh's elementary tag (a hint for the CAD face), 0 = none
  std::map<int, std::string> region_names, face_names;  // group names by tag (MSH physical names)
  long long input_tets = 0, prisms = 0, pyramids = 0;
};

/// Reads `path` by its extension (.msh, .mesh). Throws Error(io, input) (exit 3) when unreadable,
/// when it holds no tets, quadratic elements, hexahedra, a degenerate element or a bad index.
InputMesh read_input_mesh(const std::string& path);

/// A mesh on the CAD: the TetMesh the curving stage takes (boundary nodes snapped onto their CAD
/// entity), with the input's groups for the writers.
struct ClassifiedMesh {
  TetMesh mesh;
  Tags output_tet_group, output_triangle_group;  // per tet / per mesh.boundary_triangles row
  InputMeshReport report;
};

/// Classifies every boundary node and triangle of `input` on `cad` (see README, "Curving a mesh
/// made elsewhere"). Throws Error(Stage::volume, ExitCode::input) naming how many and where when
/// something does not lie on the CAD.
ClassifiedMesh classify_input_mesh(const InputMesh& input, const CadModel& cad, int threads, const Log& log);

/// The whole job on --mesh: cad, read and classify (the volume stage), then curving -> optimize ->
/// quality as for a TetGen mesh, one attempt (no re-meshing).
PipelineResult run_pipeline_on_mesh(const PipelineOptions& options, const Log& log);

}  // namespace curvemesh::pipeline_detail
