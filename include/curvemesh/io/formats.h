// Writers for the solver/visualisation formats, and the Medit reader. Every writer takes a
// VolumeMeshData (io/volume_mesh_data.h; build one from TetMesh / QuadraticTetMesh with
// to_volume_mesh_data), validates it, writes atomically (io/atomic_file.h) and throws
// Error(Stage::io, ExitCode::input, "cannot write <path>: ...") on failure.
// Node orders: io/node_ordering.h. All formats store Lagrange nodes (points on the curved
// element), never Bezier control points.
#pragma once

#include <string>

#include "curvemesh/io/volume_mesh_data.h"

namespace curvemesh::io {

/// VTK XML unstructured grid (.vtu), raw binary appended data (UInt64 headers, little-endian).
/// Cells: tets (VTK_TETRA 10 / VTK_QUADRATIC_TETRA 24 / from order 3 VTK_LAGRANGE_TETRAHEDRON 71,
/// in vtk_tet_lattice's order) first, then triangles (VTK_TRIANGLE 5 / VTK_QUADRATIC_TRIANGLE 22 /
/// VTK_LAGRANGE_TRIANGLE 69). Cell data: "region" (tets: region id, triangles: 0) and
/// "cad_face" (triangles: CAD face id, tets: 0), and for a partitioned mesh "partition" (1..P; a
/// triangle: its tet's). Readable by VTK/ParaView and meshio.
void write_vtu(const std::string& path, const VolumeMeshData& mesh);

/// Abaqus / CalculiX input deck (.inp): *NODE, one *ELEMENT block per region (TYPE=C3D4 or
/// C3D10, ELSET=solid_<id>), and per CAD face <id>: *NSET face_<id> (all its triangle nodes),
/// *ELSET face_<id>_S<k> and an element-based *SURFACE face_<id> (TYPE=ELEMENT) listing, for
/// each boundary triangle, the tet owning it with the face label S1..S4. Interface triangles
/// are given to the tet of the smaller region id. Node ids = index + 1, element ids = tet
/// index + 1. Throws Error(io, input) if a triangle is not a face of any tet, Error(io, usage)
/// above order 2 (Abaqus has no tetrahedron above C3D10).
void write_abaqus(const std::string& path, const VolumeMeshData& mesh);

/// I-DEAS universal file (.unv): dataset 2411 (nodes), 2412 (tets 111 / 118 with labels
/// 1..#T, then triangles 91 / 92 with labels #T+1..#T+#F), 2467 (one group "face_<id>" per CAD
/// face holding its triangle elements, one group "solid_<id>" per region holding its tets).
/// Throws Error(io, usage) above order 2 (no UNV descriptor above 118).
void write_unv(const std::string& path, const VolumeMeshData& mesh);

/// Medit ASCII .mesh (MeshVersionFormatted 2, Dimension 3). Order 1: Vertices, Triangles,
/// Tetrahedra (ref = CAD face id / region id). Order 2 (the paper's Appendix A extension plus
/// libMeshb's P2 keywords): "Order 2", "NumberOfP1Dofs <#corner nodes>", Vertices (corner nodes
/// first; nodes are renumbered for the file only if the mesh does not already list them first),
/// TrianglesP2Ordering / TetrahedraP2Ordering (libMeshb Bezier indices, see
/// kMeditTet10Bezier), TrianglesP2, TetrahedraP2 (libMeshb/ViZiR default order). Orders 3, 4:
/// the same with "Order <p>", TrianglesP<p>Ordering / TetrahedraP<p>Ordering listing
/// tri_lattice(p) / tet_lattice(p) (libMeshb's keywords for P3 and P4), then TrianglesP<p>,
/// TetrahedraP<p> in that (internal, Gmsh) order.
void write_medit(const std::string& path, const VolumeMeshData& mesh);

/// Reads a Medit ASCII .mesh: Vertices, Triangles, Tetrahedra (order 1) or TrianglesP2,
/// TetrahedraP2 (order 2, honouring *P2Ordering keywords when present), TrianglesP3/P4,
/// TetrahedraP3/P4 (orders 3, 4: only with their *P<p>Ordering, libMeshb having no default order
/// there). Element refs become
/// triangle_face / tet_region. With `mixed`, Prisms and Pyramids are listed there (and Hexahedra
/// counted); other keywords are skipped. Throws Error(io, input).
VolumeMeshData read_medit(const std::string& path, MixedVolumeElements* mixed = nullptr);

}  // namespace curvemesh::io
