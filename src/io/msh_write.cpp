// Gmsh MSH 4.1 / 2.2 writers (ASCII and binary), see curvemesh/io/msh.h.
#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <map>

#include "curvemesh/bezier/order_p.h"
#include "curvemesh/io/msh.h"
#include "mesh_topology.h"
#include "text_writer.h"

namespace curvemesh::io {
namespace {

using detail::TextWriter;

/// Writes one value stream either as space-separated ASCII or as raw binary; `data_size` is 8.
class Emitter {
 public:
  Emitter(TextWriter& w, bool binary) : w_(w), binary_(binary) {}
  void size(std::size_t v) {
    if (binary_) {
      w_.binary<std::uint64_t>(v);
    } else {
      sep();
      w_ << static_cast<std::uint64_t>(v);
    }
  }
  void i32(int v) {
    if (binary_) {
      w_.binary<std::int32_t>(v);
    } else {
      sep();
      w_ << v;
    }
  }
  void f64(double v) {
    if (binary_) {
      w_.binary<double>(v);
    } else {
      sep();
      w_ << v;
    }
  }
  void eol() {
    if (!binary_) w_ << '\n';
    first_ = true;
  }
  bool binary() const { return binary_; }

 private:
  void sep() {
    if (!first_) w_ << ' ';
    first_ = false;
  }
  TextWriter& w_;
  bool binary_;
  bool first_ = true;
};

struct Box {
  std::array<double, 3> lo{std::numeric_limits<double>::max(), std::numeric_limits<double>::max(),
                           std::numeric_limits<double>::max()};
  std::array<double, 3> hi{std::numeric_limits<double>::lowest(),
                           std::numeric_limits<double>::lowest(),
                           std::numeric_limits<double>::lowest()};
  void add(const Points& p, int v) {
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], p(v, k));
      hi[k] = std::max(hi[k], p(v, k));
    }
  }
};

// Entities of one dimension: sorted tags, each with its bounding box and its elements.
struct EntityGroup {
  std::vector<int> tags;
  std::map<int, Box> box;
  std::map<int, std::vector<int>> elements;  // entity tag -> element rows (increasing)
  std::map<int, std::vector<int>> nodes;     // entity tag -> node indices (increasing)
};

EntityGroup group_elements(const IndexMatrix& elems, const Tags& tag, const Points& nodes) {
  EntityGroup g;
  g.tags = detail::distinct(tag);
  for (Eigen::Index e = 0; e < elems.rows(); ++e) {
    g.elements[tag(e)].push_back(static_cast<int>(e));
    Box& b = g.box[tag(e)];
    for (Eigen::Index k = 0; k < elems.cols(); ++k) b.add(nodes, elems(e, k));
  }
  return g;
}

void write_header(TextWriter& w, const char* version, bool binary) {
  w << "$MeshFormat\n" << version << (binary ? " 1 8\n" : " 0 8\n");
  if (binary) {
    w.binary<std::int32_t>(1);
    w << '\n';
  }
  w << "$EndMeshFormat\n";
}

void write_physical_names(TextWriter& w, const VolumeMeshData& d, const EntityGroup& curves, const EntityGroup& faces,
                          const EntityGroup& regions) {
  auto quoted = [](std::string name) {
    std::replace(name.begin(), name.end(), '"', '\'');  // MSH has no escape inside its quotes
    return '"' + name + '"';
  };
  w << "$PhysicalNames\n" << curves.tags.size() + faces.tags.size() + regions.tags.size() << '\n';
  for (int c : curves.tags) w << "1 " << c << " \"edge_" << c << "\"\n";
  for (int f : faces.tags) w << "2 " << f << ' ' << quoted(group_name(d, true, f)) << '\n';
  for (int r : regions.tags) w << "3 " << r << ' ' << quoted(group_name(d, false, r)) << '\n';
  w << "$EndPhysicalNames\n";
}

void end_section(TextWriter& w, Emitter& out, const char* name) {
  if (out.binary()) w << '\n';
  w << "$End" << name << '\n';
}

void write_entities41(TextWriter& w, Emitter& out, const EntityGroup& curves, const EntityGroup& faces,
                      const EntityGroup& regions) {
  w << "$Entities\n";
  out.size(0);
  out.size(curves.tags.size());
  out.size(faces.tags.size());
  out.size(regions.tags.size());
  out.eol();
  for (const EntityGroup* g : {&curves, &faces, &regions})
    for (int tag : g->tags) {
      out.i32(tag);
      const auto it = g->box.find(tag);
      const Box b = it == g->box.end() ? Box{{0, 0, 0}, {0, 0, 0}} : it->second;
      for (double v : b.lo) out.f64(v);
      for (double v : b.hi) out.f64(v);
      out.size(1);  // one physical group, same tag as the entity
      out.i32(tag);
      out.size(0);  // no bounding entities listed
      out.eol();
    }
  end_section(w, out, "Entities");
}

void write_nodes41(TextWriter& w, Emitter& out, const VolumeMeshData& d,
                   const EntityGroup& faces, const EntityGroup& regions) {
  const std::size_t n = static_cast<std::size_t>(d.nodes.rows());
  w << "$Nodes\n";
  out.size(faces.tags.size() + regions.tags.size());
  out.size(n);
  out.size(n == 0 ? 0 : 1);
  out.size(n);
  out.eol();
  auto block = [&](int dim, int tag, const std::vector<int>& nodes) {
    out.i32(dim);
    out.i32(tag);
    out.i32(0);
    out.size(nodes.size());
    out.eol();
    for (int v : nodes) {
      out.size(static_cast<std::size_t>(v) + 1);
      out.eol();
    }
    for (int v : nodes) {
      out.f64(d.nodes(v, 0));
      out.f64(d.nodes(v, 1));
      out.f64(d.nodes(v, 2));
      out.eol();
    }
  };
  static const std::vector<int> kNone;
  for (int f : faces.tags) {
    const auto it = faces.nodes.find(f);
    block(2, f, it == faces.nodes.end() ? kNone : it->second);
  }
  for (int r : regions.tags) {
    const auto it = regions.nodes.find(r);
    block(3, r, it == regions.nodes.end() ? kNone : it->second);
  }
  end_section(w, out, "Nodes");
}

void write_elements41(TextWriter& w, Emitter& out, const VolumeMeshData& d, const EntityGroup& curves,
                      const EntityGroup& faces, const EntityGroup& regions) {
  const std::size_t nf = static_cast<std::size_t>(d.triangles.rows());
  const std::size_t nt = static_cast<std::size_t>(d.tets.rows());
  const std::size_t n = nf + nt + static_cast<std::size_t>(d.lines.rows());
  w << "$Elements\n";
  out.size(curves.tags.size() + faces.tags.size() + regions.tags.size());
  out.size(n);
  out.size(n == 0 ? 0 : 1);
  out.size(n);
  out.eol();
  auto block = [&](int dim, int tag, int type, const IndexMatrix& elems,
                   const std::vector<int>& rows, std::size_t tag_offset) {
    out.i32(dim);
    out.i32(tag);
    out.i32(type);
    out.size(rows.size());
    out.eol();
    for (int e : rows) {
      out.size(tag_offset + static_cast<std::size_t>(e) + 1);
      for (Eigen::Index k = 0; k < elems.cols(); ++k)
        out.size(static_cast<std::size_t>(elems(e, k)) + 1);
      out.eol();
    }
  };
  static const std::vector<int> kNone;
  const int tri_type = gmsh_tri_type(d.order), tet_type = gmsh_tet_type(d.order);
  for (int f : faces.tags) block(2, f, tri_type, d.triangles, faces.elements.at(f), 0);
  for (int r : regions.tags) {
    const auto it = regions.elements.find(r);
    block(3, r, tet_type, d.tets, it == regions.elements.end() ? kNone : it->second, nf);
  }
  for (int c : curves.tags) block(1, c, gmsh_line_type(d.order), d.lines, curves.elements.at(c), nf + nt);
  end_section(w, out, "Elements");
}

// The node and element blocks of MSH 4.1: one entity per distinct triangle / tet entity tag.
struct Blocks41 {
  EntityGroup faces, regions;
};

Blocks41 blocks41(const VolumeMeshData& d, const Tags& triangle_entity, const Tags& tet_entity) {
  Blocks41 b{group_elements(d.triangles, triangle_entity, d.nodes), group_elements(d.tets, tet_entity, d.nodes)};
  Tags dim, entity;
  detail::classify_nodes_by_elements(d, triangle_entity, tet_entity, dim, entity);
  for (Eigen::Index v = 0; v < d.nodes.rows(); ++v) {
    EntityGroup& g = dim(v) == 2 ? b.faces : b.regions;
    g.nodes[entity(v)].push_back(static_cast<int>(v));
    if (dim(v) == 3 && !std::binary_search(g.tags.begin(), g.tags.end(), entity(v))) {
      g.tags.insert(std::lower_bound(g.tags.begin(), g.tags.end(), entity(v)), entity(v));
      g.box[entity(v)];
    }
  }
  for (int r : b.regions.tags) b.regions.box[r];  // unused fallback entity: keep a (degenerate) box
  for (auto& [tag, nodes] : b.regions.nodes)
    for (int v : nodes) b.regions.box[tag].add(d.nodes, v);
  return b;
}

// Gmsh's partitioned entities: one per (CAD entity, partition) holding elements, tagged after the
// dimension's largest CAD entity tag in increasing (entity, partition) order.
struct PartitionedTags {
  Tags element_tag;                          // per element: its partitioned entity
  std::map<int, std::pair<int, int>> parent;  // partitioned tag -> (CAD entity tag, partition)
};

PartitionedTags partitioned_tags(const Tags& entity, const Tags& partition) {
  std::map<std::pair<int, int>, int> index;
  for (Eigen::Index e = 0; e < entity.size(); ++e) index[{entity(e), partition(e)}];
  PartitionedTags p;
  int next = entity.size() > 0 ? entity.maxCoeff() + 1 : 1;
  for (auto& [key, tag] : index) {
    tag = next++;
    p.parent[tag] = key;
  }
  p.element_tag.resize(entity.size());
  for (Eigen::Index e = 0; e < entity.size(); ++e) p.element_tag(e) = index.at({entity(e), partition(e)});
  return p;
}

void write_partitioned_entities41(TextWriter& w, Emitter& out, int partitions, const Blocks41& b,
                                  const PartitionedTags& faces, const PartitionedTags& regions) {
  w << "$PartitionedEntities\n";
  out.size(static_cast<std::size_t>(partitions));
  out.eol();
  out.size(0);  // no ghost entities
  out.eol();
  out.size(0);
  out.size(0);
  out.size(b.faces.tags.size());
  out.size(b.regions.tags.size());
  out.eol();
  auto entities = [&](int dim, const EntityGroup& g, const PartitionedTags& p) {
    for (int tag : g.tags) {
      const auto [parent, partition] = p.parent.at(tag);
      out.i32(tag);
      out.i32(dim);
      out.i32(parent);
      out.size(1);
      out.i32(partition);
      const Box& box = g.box.at(tag);
      for (double v : box.lo) out.f64(v);
      for (double v : box.hi) out.f64(v);
      out.size(1);  // the CAD entity's physical group
      out.i32(parent);
      out.size(0);
      out.eol();
    }
  };
  entities(2, b.faces, faces);
  entities(3, b.regions, regions);
  end_section(w, out, "PartitionedEntities");
}

void write41(AtomicFile& file, const VolumeMeshData& d, bool binary) {
  TextWriter w(file);
  write_header(w, "4.1", binary);
  Emitter out(w, binary);
  const EntityGroup curves = group_elements(d.lines, d.line_curve, d.nodes);  // none when partitioned
  if (d.tet_partition.size() == 0) {
    const Blocks41 b = blocks41(d, d.triangle_face, d.tet_region);
    write_physical_names(w, d, curves, b.faces, b.regions);
    write_entities41(w, out, curves, b.faces, b.regions);
    write_nodes41(w, out, d, b.faces, b.regions);
    write_elements41(w, out, d, curves, b.faces, b.regions);
    return;
  }
  // Partitioned as Gmsh writes it: the CAD entities in $Entities, the partitioned ones (each naming
  // its CAD entity and carrying its physical group) in $PartitionedEntities, and the node and
  // element blocks in the partitioned entities.
  const EntityGroup faces = group_elements(d.triangles, d.triangle_face, d.nodes);
  const EntityGroup regions = group_elements(d.tets, d.tet_region, d.nodes);
  const PartitionedTags pf = partitioned_tags(d.triangle_face, detail::triangle_partitions(d));
  const PartitionedTags pr = partitioned_tags(d.tet_region, d.tet_partition);
  const Blocks41 b = blocks41(d, pf.element_tag, pr.element_tag);
  write_physical_names(w, d, curves, faces, regions);
  write_entities41(w, out, curves, faces, regions);
  write_partitioned_entities41(w, out, d.tet_partition.maxCoeff(), b, pf, pr);
  write_nodes41(w, out, d, b.faces, b.regions);
  write_elements41(w, out, d, curves, b.faces, b.regions);
}

void write22(AtomicFile& file, const VolumeMeshData& d, bool binary) {
  TextWriter w(file);
  const EntityGroup curves = group_elements(d.lines, d.line_curve, d.nodes);
  const EntityGroup faces = group_elements(d.triangles, d.triangle_face, d.nodes);
  const EntityGroup regions = group_elements(d.tets, d.tet_region, d.nodes);
  write_header(w, "2.2", binary);
  write_physical_names(w, d, curves, faces, regions);
  w << "$Nodes\n" << d.nodes.rows() << '\n';
  for (Eigen::Index v = 0; v < d.nodes.rows(); ++v) {
    if (binary) {
      w.binary<std::int32_t>(static_cast<std::int32_t>(v + 1));
      for (int k = 0; k < 3; ++k) w.binary<double>(d.nodes(v, k));
    } else {
      w << v + 1 << ' ' << d.nodes(v, 0) << ' ' << d.nodes(v, 1) << ' ' << d.nodes(v, 2) << '\n';
    }
  }
  if (binary) w << '\n';
  w << "$EndNodes\n$Elements\n" << d.triangles.rows() + d.tets.rows() + d.lines.rows() << '\n';
  // Tags: physical, elementary, and for a partitioned mesh Gmsh's partition count (1) and partition.
  const bool partitioned = d.tet_partition.size() > 0;
  const int tags = partitioned ? 4 : 2;
  auto elements = [&](const IndexMatrix& elems, const Tags& tag, const Tags& partition, int type, Eigen::Index offset) {
    if (elems.rows() == 0) return;
    if (binary) {
      w.binary<std::int32_t>(type);
      w.binary<std::int32_t>(static_cast<std::int32_t>(elems.rows()));
      w.binary<std::int32_t>(tags);
    }
    for (Eigen::Index e = 0; e < elems.rows(); ++e) {
      if (binary) {
        w.binary<std::int32_t>(static_cast<std::int32_t>(offset + e + 1));
        w.binary<std::int32_t>(tag(e));
        w.binary<std::int32_t>(tag(e));
        if (partitioned) {
          w.binary<std::int32_t>(1);
          w.binary<std::int32_t>(partition(e));
        }
        for (Eigen::Index k = 0; k < elems.cols(); ++k) w.binary<std::int32_t>(elems(e, k) + 1);
      } else {
        w << offset + e + 1 << ' ' << type << ' ' << tags << ' ' << tag(e) << ' ' << tag(e);
        if (partitioned) w << " 1 " << partition(e);
        for (Eigen::Index k = 0; k < elems.cols(); ++k) w << ' ' << elems(e, k) + 1;
        w << '\n';
      }
    }
  };
  const Tags triangle_partition = partitioned ? detail::triangle_partitions(d) : Tags();
  elements(d.triangles, d.triangle_face, triangle_partition, gmsh_tri_type(d.order), 0);
  elements(d.tets, d.tet_region, d.tet_partition, gmsh_tet_type(d.order), d.triangles.rows());
  elements(d.lines, d.line_curve, Tags(), gmsh_line_type(d.order), d.triangles.rows() + d.tets.rows());
  if (binary) w << '\n';
  w << "$EndElements\n";
}

}  // namespace

void write_msh(const std::string& path, const VolumeMeshData& mesh, const MshWriteOptions& options) {
  validate(mesh);
  write_file_atomically(path, [&](AtomicFile& file) {
    if (options.version == MshVersion::v41) {
      write41(file, mesh, options.binary);
    } else {
      write22(file, mesh, options.binary);
    }
  });
}

void write_msh41(const std::string& path, const TetMesh& mesh) {
  write_msh(path, to_volume_mesh_data(mesh));
}

void write_msh41(const std::string& path, const QuadraticTetMesh& mesh) {
  write_msh(path, to_volume_mesh_data(mesh));
}

}  // namespace curvemesh::io
