// Gmsh MSH files (https://gmsh.info/doc/texinfo/gmsh.html#MSH-file-format): versions 4.1 and
// 2.2, ASCII and binary. Node order inside elements = internal order (io/node_ordering.h).
//
// What the writer stores (both versions):
//  - node tag = node index + 1; element tags: triangle f -> f + 1, tet t -> #F + t + 1;
//  - physical groups: one per CAD face (dim 2, tag = face id, name "face_<id>") and one per
//    region (dim 3, tag = region id, name "solid_<id>");
//  - 4.1: one surface entity per CAD face (tag = face id) and one volume entity per region
//    (tag = region id), each carrying its physical group and its bounding box; no point/curve
//    entities (numPoints = numCurves = 0). Each node is listed in the block of the entity it
//    belongs to: a node of a boundary triangle in the surface of the first such triangle,
//    any other node in the volume of its first tet. Triangles (type 2, 9, 21 or 23 at orders 1..4) sit in their face's
//    block, tets (type 4, 11, 29 or 30) in their region's block.
//  - 2.2: every element carries 2 tags: physical = elementary = CAD face id / region id.
// A partitioned mesh (VolumeMeshData::tet_partition; a boundary triangle is in its tet's partition):
//  - 4.1 as Gmsh writes it: the CAD entities above in $Entities, then $PartitionedEntities (no
//    ghosts): one surface / volume per (CAD face / region, partition) with elements, tagged after
//    the dimension's largest CAD tag in increasing (CAD tag, partition) order, naming its parent
//    and partition and carrying the parent's physical group; the node and element blocks are those
//    of the partitioned entities (a node in that of its first triangle, else of its first tet).
//  - 2.2: 4 tags per element: physical, elementary, 1 (partitions), the partition.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "curvemesh/core/mesh.h"
#include "curvemesh/io/volume_mesh_data.h"

namespace curvemesh::io {

enum class MshVersion { v41, v22 };

struct MshWriteOptions {
  MshVersion version = MshVersion::v41;  // default: 4.1, what Gmsh >= 4.0 writes by default
  bool binary = false;                   // binary = little-endian, data size 8
};

/// Writes `mesh` (validated first) atomically to `path`. Throws Error(io, input) on I/O failure.
void write_msh(const std::string& path, const VolumeMeshData& mesh,
               const MshWriteOptions& options = {});
/// MSH 4.1 ASCII of a linear mesh: 4-node tets (type 4), 3-node triangles (type 2).
void write_msh41(const std::string& path, const TetMesh& mesh);
/// MSH 4.1 ASCII of a quadratic mesh: 10-node tets (type 11), 6-node triangles (type 9).
void write_msh41(const std::string& path, const QuadraticTetMesh& mesh);

struct MshPhysicalName {
  int dim = 0;
  int tag = 0;
  std::string name;
};

/// What read_msh returns. In `mesh`, triangle_face / tet_region is the element's (first)
/// physical tag, or its entity (elementary) tag when it has none; region_names / face_names are
/// the physical names of dimension 3 / 2 when every tet / triangle has a physical tag. node_dim/node_entity are the
/// node blocks' entities (4.1 only; empty for 2.2). Nodes are ordered by increasing node tag,
/// elements of each kind by increasing element tag. A partitioned MSH 4.1 file (Gmsh's -part N, or
/// ours) reads as the unpartitioned mesh: a partitioned entity's elements and nodes are given its
/// parent entity's tag, and its physical group (else the parent's); the partitions are not kept.
struct MshReadResult {
  VolumeMeshData mesh;
  Tags triangle_entity, triangle_physical;  // #F each; physical 0 = none
  Tags tet_entity, tet_physical;            // #T each
  std::vector<MshPhysicalName> physical_names;
  std::size_t ignored_elements = 0;          // points, lines and other element types skipped
  MixedVolumeElements mixed;                 // linear prisms and pyramids (also in ignored_elements)
  double version = 0;                        // 2.2 or 4.1
  bool binary = false;
};

/// Reads MSH 4.1 or 2.2, ASCII or binary (little-endian). Keeps tets of one order 1..4 (4, 10, 20
/// or 35 nodes: types 4, 11, 29, 30; mesh.order) and triangles of the same order (3, 6, 10, 15
/// nodes: types 2, 9, 21, 23), in Gmsh's node order, and lists linear prisms and pyramids
/// (and counts other volume elements) in `mixed`; every other element counts in ignored_elements. Throws Error(io, input) for a missing/unreadable/malformed file.
MshReadResult read_msh(const std::string& path);

}  // namespace curvemesh::io
