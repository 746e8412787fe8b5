// Reading a linear mesh made elsewhere, and splitting its prisms and pyramids (input_mesh.h).
#include "pipeline/input_mesh.h"

#include <algorithm>
#include <array>
#include <sstream>

#include "curvemesh/core/error.h"
#include "curvemesh/core/file_name.h"
#include "curvemesh/core/geometry.h"
#include "curvemesh/io/formats.h"
#include "curvemesh/io/msh.h"
#include "curvemesh/volume/volume.h"

namespace curvemesh::pipeline_detail {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw Error(Stage::io, ExitCode::input, "cannot use " + path + " as the input mesh: " + what);
}

// Appends the rows of `add` (tets of one element) to `out`, with `group`.
struct TetList {
  std::vector<std::array<int, 4>> tets;
  std::vector<int> group, entity;
  void add(const Tets& add, int g, int e) {
    for (Eigen::Index r = 0; r < add.rows(); ++r) {
      tets.push_back({add(r, 0), add(r, 1), add(r, 2), add(r, 3)});
      group.push_back(g);
      entity.push_back(e);
    }
  }
};

// Tets of `data` and of the split prisms and pyramids of `mixed`, positively oriented.
void collect_tets(const std::string& path, const io::VolumeMeshData& data, const Tags& tet_entity,
                  const io::MixedVolumeElements& mixed, InputMesh* in) {
  if (mixed.other > 0) fail(path, std::to_string(mixed.other) + " hexahedra or high-order non-tet elements (only linear tets, prisms and pyramids are read)");
  const Eigen::Index n = data.nodes.rows();
  auto check = [&](const int* v, int count, const char* what) {
    for (int k = 0; k < count; ++k)
      if (v[k] < 0 || v[k] >= n) fail(path, std::string("a ") + what + " uses node " + std::to_string(v[k] + 1) + " out of range");
  };
  TetList list;
  for (Eigen::Index t = 0; t < data.tets.rows(); ++t)
    list.add(data.tets.row(t), data.tet_region(t), tet_entity.size() ? tet_entity(t) : data.tet_region(t));
  for (Eigen::Index p = 0; p < mixed.prisms.rows(); ++p) {
    check(&mixed.prisms(p, 0), 6, "prism");
    list.add(split_prism(&mixed.prisms(p, 0)), mixed.prism_region(p), mixed.prism_entity(p));
  }
  for (Eigen::Index p = 0; p < mixed.pyramids.rows(); ++p) {
    check(&mixed.pyramids(p, 0), 5, "pyramid");
    list.add(split_pyramid(&mixed.pyramids(p, 0)), mixed.pyramid_region(p), mixed.pyramid_entity(p));
  }
  const auto& tets = list.tets;
  if (tets.empty()) fail(path, "it holds no tetrahedra, prisms or pyramids");
  in->tets.resize(static_cast<Eigen::Index>(tets.size()), 4);
  in->tet_group.resize(in->tets.rows());
  in->tet_entity.resize(in->tets.rows());
  for (size_t t = 0; t < tets.size(); ++t) {
    auto v = tets[t];
    const auto x = [&](int k) -> Eigen::RowVector3d { return in->nodes.row(v[k]); };
    const double volume = tet_volume(x(0), x(1), x(2), x(3));
    if (!(volume != 0)) {
      std::ostringstream os;
      os << "element " << t + 1 << " (a tet, or a piece of a split prism or pyramid) is flat, at (" << x(0) << ")";
      fail(path, os.str());
    }
    if (volume < 0) std::swap(v[1], v[2]);
    for (int k = 0; k < 4; ++k) in->tets(static_cast<Eigen::Index>(t), k) = v[k];
    in->tet_group(static_cast<Eigen::Index>(t)) = list.group[t];
    in->tet_entity(static_cast<Eigen::Index>(t)) = list.entity[t];
  }
}

void copy_triangles(const io::VolumeMeshData& data, const Tags& entity, InputMesh* in) {
  in->triangles.resize(data.triangles.rows(), 3);
  for (Eigen::Index f = 0; f < data.triangles.rows(); ++f)
    for (int k = 0; k < 3; ++k) in->triangles(f, k) = data.triangles(f, k);
  in->triangle_group = data.triangle_face;
  in->triangle_entity = entity.size() == data.triangles.rows() ? entity : Tags(Tags::Zero(data.triangles.rows()));
}

}  // namespace

InputMesh read_input_mesh(const std::string& path) {
  const std::string ext = lower_extension(path);
  InputMesh in;
  io::VolumeMeshData data;
  io::MixedVolumeElements mixed;
  Tags entity, tet_entity;
  if (ext == ".msh") {
    io::MshReadResult r = io::read_msh(path);
    in.format = std::string("msh ") + (r.version >= 4 ? "4.1" : "2.2") + (r.binary ? " binary" : " ascii");
    data = std::move(r.mesh);
    mixed = std::move(r.mixed);
    entity = r.triangle_entity;
    tet_entity = r.tet_entity;
  } else if (ext == ".mesh") {
    in.format = "medit";
    data = io::read_medit(path, &mixed);
    entity = data.triangle_face;  // Gmsh writes its elementary tags as the refs
  } else {
    throw Error(Stage::cli, ExitCode::usage, "--mesh " + path + ": unknown extension '" + ext + "' (use .msh or .mesh)");
  }
  if (data.order == 2) fail(path, "it is a quadratic mesh (give the linear one)");
  if (data.order != 1) fail(path, "it is a curved mesh of order " + std::to_string(data.order) + " (give the linear one)");
  in.nodes = data.nodes;
  in.input_tets = data.tets.rows();
  in.prisms = mixed.prisms.rows();
  in.pyramids = mixed.pyramids.rows();
  collect_tets(path, data, tet_entity, mixed, &in);
  copy_triangles(data, entity, &in);
  in.region_names = std::move(data.region_names);
  in.face_names = std::move(data.face_names);
  return in;
}

}  // namespace curvemesh::pipeline_detail
