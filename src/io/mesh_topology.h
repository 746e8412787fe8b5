// Private to curvemesh_io: small topology helpers shared by the writers.
#pragma once

#include <vector>

#include "curvemesh/io/volume_mesh_data.h"

namespace curvemesh::io::detail {

/// Node -> (dim, entity) used to place nodes in entity blocks: a node of a boundary triangle
/// belongs to (2, CAD face of the first such triangle), any other node used by a tet to
/// (3, region of its first tet), an unused node to (3, smallest region id, or 1).
void classify_nodes_by_elements(const VolumeMeshData& data, Tags& dim, Tags& entity);
/// The same with the triangles' and tets' entities given (#F and #T) instead of the CAD's.
void classify_nodes_by_elements(const VolumeMeshData& data, const Tags& triangle_entity, const Tags& tet_entity,
                                Tags& dim, Tags& entity);

/// For each boundary triangle f: owner_tet[f] = a tet having the triangle's three corners as a
/// face (-1 if none), owner_face[f] = that face's Abaqus label 0..3 (kAbaqusTetFace).
/// A triangle between two tets is given the tet of the smaller region id (then smaller index).
void boundary_owners(const VolumeMeshData& data, std::vector<int>& owner_tet,
                     std::vector<int>& owner_face);

/// For a partitioned mesh (data.tet_partition not empty): each boundary triangle's partition, that
/// of its owner tet (boundary_owners), or 1 for a triangle that is no tet's face.
Tags triangle_partitions(const VolumeMeshData& data);

/// Sorted distinct values of a tag vector.
std::vector<int> distinct(const Tags& tags);

}  // namespace curvemesh::io::detail
