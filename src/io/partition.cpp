// Tet partitions by METIS over the element dual graph, see curvemesh/io/partition.h.
#include "curvemesh/io/partition.h"

#include <metis.h>

#include <algorithm>
#include <array>

#include "curvemesh/core/error.h"
#include "curvemesh/core/tet_faces.h"

namespace curvemesh::io {
namespace {

// The dual graph in METIS's compressed form: the neighbours of tet t are
// adjacency[offsets[t] .. offsets[t + 1]), in increasing order.
struct DualGraph {
  std::vector<idx_t> offsets, adjacency;
  long long edges = 0;
};

DualGraph dual_graph(const std::vector<int>& corners, int tets) {
  const Eigen::Map<const Tets> rows(corners.data(), tets, 4);
  std::vector<std::vector<idx_t>> neighbours(static_cast<std::size_t>(tets));
  DualGraph g;
  for (const TetFace& f : match_tet_faces(rows).faces)
    if (f.tet[1] >= 0) {
      neighbours[static_cast<std::size_t>(f.tet[0])].push_back(f.tet[1]);
      neighbours[static_cast<std::size_t>(f.tet[1])].push_back(f.tet[0]);
      ++g.edges;
    }
  g.offsets.assign(1, 0);
  for (auto& list : neighbours) {
    std::sort(list.begin(), list.end());
    g.adjacency.insert(g.adjacency.end(), list.begin(), list.end());
    g.offsets.push_back(static_cast<idx_t>(g.adjacency.size()));
  }
  return g;
}

bool connected(const DualGraph& g, int tets) {
  std::vector<char> seen(static_cast<std::size_t>(tets), 0);
  std::vector<idx_t> stack = {0};
  seen[0] = 1;
  int reached = 1;
  while (!stack.empty()) {
    const idx_t t = stack.back();
    stack.pop_back();
    for (idx_t k = g.offsets[t]; k < g.offsets[t + 1]; ++k)
      if (!seen[g.adjacency[k]]) {
        seen[g.adjacency[k]] = 1;
        ++reached;
        stack.push_back(g.adjacency[k]);
      }
  }
  return reached == tets;
}

// METIS_PartGraphKway with fixed options: its own seed, so the same graph gives the same parts.
std::vector<idx_t> metis_kway(DualGraph& g, int tets, int parts, bool contiguous) {
  idx_t options[METIS_NOPTIONS];
  METIS_SetDefaultOptions(options);
  options[METIS_OPTION_SEED] = 1;
  options[METIS_OPTION_NUMBERING] = 0;
  options[METIS_OPTION_CONTIG] = contiguous ? 1 : 0;
  idx_t vertices = tets, constraints = 1, nparts = parts, cut = 0;
  std::vector<idx_t> part(static_cast<std::size_t>(tets), 0);
  if (g.adjacency.empty()) g.adjacency.push_back(0);  // METIS reads no entry of it, but wants a pointer
  const int status = METIS_PartGraphKway(&vertices, &constraints, g.offsets.data(), g.adjacency.data(), nullptr,
                                         nullptr, nullptr, &nparts, nullptr, nullptr, options, &cut, part.data());
  CURVEMESH_VERIFY(status == METIS_OK, Stage::io, ExitCode::meshing,
                   "METIS could not partition the " << tets << " tetrahedra into " << parts << " parts (status "
                                                    << status << ")");
  return part;
}

}  // namespace

TetPartition partition_tet_corners(const std::vector<int>& corners, int parts) {
  const int tets = static_cast<int>(corners.size() / 4);
  CURVEMESH_VERIFY(parts >= 1, Stage::io, ExitCode::usage, "the number of partitions must be at least 1, not " << parts);
  CURVEMESH_VERIFY(parts <= tets, Stage::io, ExitCode::usage,
                   "cannot make " << parts << " partitions of a mesh of " << tets << " tetrahedra");
  TetPartition p;
  p.count = parts;
  p.tet_partition = Tags::Ones(tets);
  p.elements.assign(static_cast<std::size_t>(parts), 0);
  if (parts == 1) {
    p.elements[0] = tets;
    return p;
  }
  DualGraph g = dual_graph(corners, tets);
  p.contiguous = connected(g, tets);
  const std::vector<idx_t> part = metis_kway(g, tets, parts, p.contiguous);
  for (int t = 0; t < tets; ++t) {
    p.tet_partition(t) = static_cast<int>(part[static_cast<std::size_t>(t)]) + 1;
    ++p.elements[static_cast<std::size_t>(part[static_cast<std::size_t>(t)])];
    for (idx_t k = g.offsets[t]; k < g.offsets[t + 1]; ++k)
      if (g.adjacency[k] > t && part[static_cast<std::size_t>(g.adjacency[k])] != part[static_cast<std::size_t>(t)])
        ++p.interface_faces;
  }
  return p;
}

}  // namespace curvemesh::io
