// io/partition.h: METIS partitions of the tet dual graph, and the partitioned files our own reader
// reads back unchanged (Gmsh's reading of them: tests/test_partitions.py).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <map>
#include <vector>

#include "curvemesh/core/error.h"
#include "curvemesh/io/msh.h"
#include "curvemesh/io/partition.h"
#include "curvemesh/io/write_mesh.h"
#include "io_test_support.h"

namespace io = curvemesh::io;
namespace fs = std::filesystem;
using curvemesh::ExitCode;
using curvemesh::Tags;

namespace {

// Tet pairs sharing a face (from the corners), each pair once.
std::vector<std::pair<int, int>> face_neighbours(const curvemesh::Tets& tets) {
  std::map<std::array<int, 3>, std::vector<int>> faces;
  for (int t = 0; t < tets.rows(); ++t)
    for (int skip = 0; skip < 4; ++skip) {
      std::array<int, 3> key;
      for (int k = 0, j = 0; k < 4; ++k)
        if (k != skip) key[j++] = tets(t, k);
      std::sort(key.begin(), key.end());
      faces[key].push_back(t);
    }
  std::vector<std::pair<int, int>> pairs;
  for (const auto& [key, users] : faces)
    if (users.size() == 2) pairs.emplace_back(users[0], users[1]);
  return pairs;
}

// Whether the tets of partition `p` are connected through shared faces.
bool partition_connected(const Tags& part, int p, const std::vector<std::pair<int, int>>& pairs) {
  std::vector<int> root(static_cast<size_t>(part.size()));
  for (size_t i = 0; i < root.size(); ++i) root[i] = static_cast<int>(i);
  auto find = [&](int x) {
    while (root[static_cast<size_t>(x)] != x) x = root[static_cast<size_t>(x)] = root[static_cast<size_t>(root[static_cast<size_t>(x)])];
    return x;
  };
  for (auto [a, b] : pairs)
    if (part(a) == p && part(b) == p) root[static_cast<size_t>(find(a))] = find(b);
  int components = 0;
  for (int t = 0; t < part.size(); ++t) components += part(t) == p && find(t) == t;
  return components == 1;
}

// Two copies of the cube mesh side by side, sharing nothing.
curvemesh::TetMesh two_apart(const curvemesh::TetMesh& m) {
  curvemesh::TetMesh two = m;
  const auto nv = static_cast<int>(m.vertices.rows());
  two.vertices.resize(2 * nv, 3);
  two.vertices << m.vertices, (m.vertices.rowwise() + Eigen::RowVector3d(3, 0, 0)).eval();
  two.tets.resize(2 * m.tets.rows(), 4);
  two.tets << m.tets, (m.tets.array() + nv).matrix();
  return two;
}

}  // namespace

TEST(IoPartition, FourBalancedConnectedPartitionsOfTheDualGraph) {
  const curvemesh::TetMesh m = io::testing::cube_tet_mesh(6);
  const auto tets = static_cast<int>(m.tets.rows());
  const io::TetPartition p = io::partition_tets(m.tets, 4);
  ASSERT_EQ(p.tet_partition.size(), tets);
  EXPECT_EQ(p.count, 4);
  EXPECT_GE(p.tet_partition.minCoeff(), 1);
  EXPECT_LE(p.tet_partition.maxCoeff(), 4);
  ASSERT_EQ(p.elements.size(), 4u);
  long long total = 0;
  for (int k = 1; k <= 4; ++k) {
    const long long n = (p.tet_partition.array() == k).count();
    EXPECT_EQ(p.elements[static_cast<size_t>(k - 1)], n) << "partition " << k;
    EXPECT_LE(n, 1.05 * tets / 4) << "METIS's balance, partition " << k;
    total += n;
  }
  EXPECT_EQ(total, tets);
  const auto pairs = face_neighbours(m.tets);
  long long cut = 0;
  for (auto [a, b] : pairs) cut += p.tet_partition(a) != p.tet_partition(b);
  EXPECT_EQ(p.interface_faces, cut);
  EXPECT_GT(cut, 0);
  EXPECT_LT(cut, static_cast<long long>(pairs.size()) / 4) << "a partition, not a scatter";
  EXPECT_TRUE(p.contiguous);
  for (int k = 1; k <= 4; ++k) EXPECT_TRUE(partition_connected(p.tet_partition, k, pairs)) << "partition " << k;
  EXPECT_TRUE(io::partition_tets(m.tets, 4).tet_partition == p.tet_partition) << "not deterministic";
}

TEST(IoPartition, DisconnectedMeshIsPartitionedWithoutContiguity) {
  const curvemesh::TetMesh m = two_apart(io::testing::cube_tet_mesh(4));
  const io::TetPartition p = io::partition_tets(m.tets, 3);
  EXPECT_FALSE(p.contiguous);
  EXPECT_EQ(p.elements[0] + p.elements[1] + p.elements[2], m.tets.rows());
  for (long long n : p.elements) EXPECT_GT(n, 0);
}

TEST(IoPartition, OnePartitionAndBadCounts) {
  const curvemesh::TetMesh m = io::testing::cube_tet_mesh(2);
  const io::TetPartition one = io::partition_tets(m.tets, 1);
  EXPECT_TRUE((one.tet_partition.array() == 1).all());
  EXPECT_EQ(one.interface_faces, 0);
  for (int bad : {0, -1, static_cast<int>(m.tets.rows()) + 1}) {
    try {
      io::partition_tets(m.tets, bad);
      ADD_FAILURE() << bad << " partitions accepted";
    } catch (const curvemesh::Error& e) {
      EXPECT_EQ(e.code(), ExitCode::usage) << bad;
    }
  }
  EXPECT_EQ(io::partition_tets(m.tets, static_cast<int>(m.tets.rows())).elements.size(), m.tets.rows());
}

TEST(IoPartition, PartitionedMshReadsBackAsTheSameMesh) {
  const std::string dir = io::testing::temp_dir("partition_msh");
  for (int order = 1; order <= 2; ++order) {
    io::VolumeMeshData d = order == 1 ? io::to_volume_mesh_data(io::testing::cube_tet_mesh(4))
                                      : io::to_volume_mesh_data(io::testing::cube_quadratic_mesh(4));
    d.tet_partition = io::partition_tets(d.tets, 4).tet_partition;
    for (io::MshVersion version : {io::MshVersion::v41, io::MshVersion::v22})
      for (bool binary : {false, true}) {
        SCOPED_TRACE("order " + std::to_string(order) + (version == io::MshVersion::v41 ? " 4.1" : " 2.2") +
                     (binary ? " binary" : " ascii"));
        const std::string path = dir + "/p.msh";
        io::write_msh(path, d, {version, binary});
        const io::MshReadResult r = io::read_msh(path);
        EXPECT_TRUE(r.mesh.nodes == d.nodes);
        EXPECT_TRUE(r.mesh.tets == d.tets);
        EXPECT_TRUE(r.mesh.triangles == d.triangles);
        EXPECT_TRUE(r.tet_physical == d.tet_region) << "the solids' physical groups";
        EXPECT_TRUE(r.triangle_physical == d.triangle_face) << "the faces' physical groups";
        EXPECT_TRUE(r.tet_entity == d.tet_region) << "a partitioned entity reads as its parent";
        EXPECT_TRUE(r.triangle_entity == d.triangle_face);
        if (version == io::MshVersion::v41) {  // the nodes: in the partitioned entities of the same CAD entities
          io::VolumeMeshData whole = d;
          whole.tet_partition.resize(0);
          io::write_msh(dir + "/whole.msh", whole, {version, binary});
          EXPECT_TRUE(io::read_msh(dir + "/whole.msh").mesh.node_entity == r.mesh.node_entity) << "node entities";
        }
      }
  }
  fs::remove_all(dir);
}

TEST(IoPartition, OnlyMshAndVtuTakeAPartitionedMesh) {
  const std::string dir = io::testing::temp_dir("partition_formats");
  io::VolumeMeshData d = io::to_volume_mesh_data(io::testing::cube_quadratic_mesh(2));
  d.tet_partition = io::partition_tets(d.tets, 2).tet_partition;
  for (const char* ext : {".inp", ".unv", ".mesh"}) {
    const std::string path = dir + "/p" + ext;
    try {
      io::write_mesh(path, d);
      ADD_FAILURE() << ext << " written";
    } catch (const curvemesh::Error& e) {
      EXPECT_EQ(e.code(), ExitCode::usage) << ext;
    }
    EXPECT_FALSE(fs::exists(path)) << ext;
  }
  io::write_mesh(dir + "/p.vtu", d);
  EXPECT_TRUE(fs::exists(dir + "/p.vtu"));
  d.tet_partition(0) = 0;
  EXPECT_THROW(io::write_mesh(dir + "/bad.msh", d), curvemesh::Error) << "partition 0";
  EXPECT_FALSE(fs::exists(dir + "/bad.msh"));
  fs::remove_all(dir);
}
