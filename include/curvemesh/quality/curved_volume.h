// Exact volume of curved P2 tets: det J is a cubic whose Bézier coefficients N_γ all integrate to the
// same value over the reference tet, so the volume is mean(N_γ) / 6.
#pragma once

#include "curvemesh/core/mesh.h"
#include "curvemesh/bezier/bezier.h"

namespace curvemesh {

/// Signed volume of one P2 tet given its 10 Lagrange nodes (internal node order).
double tet_curved_volume(const Tet10Nodes& lagrange);

/// Sum of the signed volumes of all P2 tets: `nodes` #N by 3 Lagrange nodes, `tets` #T by 10.
double mesh_curved_volume(const Points& nodes, const Tets10& tets);

}  // namespace curvemesh
