// Private to curvemesh_io: small topology helpers shared by the writers.
#pragma once

#include <vector>

#include "curvemesh/io/volume_mesh_data.h"

namespace curvemesh::io::detail {

/// Node -> (dim, entity) used to place nodes in entity blocks: a node of a boundary triangle
/// belongs to (2, CAD face of the first such triangle), any other node used by a tet to
/// (3, region of its first tet), an unused node to (3, smallest region id, or 1).
void classify_nodes_by_elements(const VolumeMeshData& data, Tags& dim, Tags& entity);

/// For each boundary triangle f: owner_tet[f] = a tet having the triangle's three corners as a
/// face (-1 if none), owner_face[f] = that face's Abaqus label 0..3 (kAbaqusTetFace).
/// A triangle between two tets is given the tet of the smaller region id (then smaller index).
void boundary_owners(const VolumeMeshData& data, std::vector<int>& owner_tet,
                     std::vector<int>& owner_face);

/// Sorted distinct values of a tag vector.
std::vector<int> distinct(const Tags& tags);

}  // namespace curvemesh::io::detail
