// Private: run TetGen 1.5 on a surface mesh in a helper process (apps/curvemesh_tetgen.cpp).
//
// Why a child process: TetGen 1.5.0's error path (terminatetetgen) frees its memory pools and
// throws, and the unwinding destructor frees them again, so a self-intersecting input crashes
// the process (SIGSEGV) instead of throwing. TetGen also printf()s. In the child, stdout/stderr go
// to a temp file and any crash is contained; the parent gets either the raw arrays or an Error.
// Why a spawned executable and not fork(): the parent is multi-threaded (TBB workers), and the
// child of a fork() may then only make async-signal-safe calls (no malloc, no stdio).
#pragma once

#include <string>
#include <vector>

#include "curvemesh/core/mesh.h"
#include "curvemesh/volume/volume.h"

namespace curvemesh {

/// TetGen's raw output (0-based indices, TetGen's orientation and order).
struct TetgenOutput {
  Points points;                   // #P by 3, the input points first (with -J)
  Tets tets;                       // #T by 4
  Tets neighbors;                  // #T by 4, neighbor opposite corner j, -1 = none
  std::vector<double> attributes;  // #T, region attribute (-A)
  std::string printed;             // whatever TetGen printed (normally nothing: -Q)
  std::string helper;              // the curvemesh-tetgen executable that ran
};

/// Runs TetGen with tetgen_switches(options) (exact numeric values set on tetgenbehavior) on the
/// PLC whose facets are the surface triangles. Throws Error(Stage::volume, ExitCode::meshing)
/// with TetGen's reason on any failure, including a crash of the child process, or when no
/// curvemesh-tetgen is found (VolumeOptions::tetgen_helper says where it is looked for).
TetgenOutput run_tetgen(const SurfaceMesh& surface, const VolumeOptions& options);

}  // namespace curvemesh
