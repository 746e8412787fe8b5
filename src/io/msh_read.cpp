// Gmsh MSH 4.1 / 2.2 reader (ASCII and little-endian binary), see curvemesh/io/msh.h.
#include <algorithm>
#include <cstdint>
#include <map>
#include <numeric>
#include <unordered_map>

#include "curvemesh/io/msh.h"
#include "text_reader.h"

namespace curvemesh::io {
namespace {

using detail::Cursor;

/// Nodes per element for the Gmsh element types we may meet; 0 = unknown type.
int nodes_of_type(int type) {
  switch (type) {
    case 1: return 2;    case 2: return 3;    case 3: return 4;    case 4: return 4;
    case 5: return 8;    case 6: return 6;    case 7: return 5;    case 8: return 3;
    case 9: return 6;    case 10: return 9;   case 11: return 10;  case 12: return 27;
    case 13: return 18;  case 14: return 14;  case 15: return 1;   case 16: return 8;
    case 17: return 20;  case 18: return 15;  case 19: return 13;  case 20: return 9;
    case 21: return 10;  case 22: return 12;  case 23: return 15;  case 24: return 15;
    case 25: return 21;  case 26: return 4;   case 27: return 5;   case 28: return 6;
    case 29: return 20;  case 30: return 35;  case 31: return 56;
    default: return 0;
  }
}

// Tets and triangles of order 1..4 (Gmsh's node order is the internal one, bezier/order_p.h).
constexpr int kTetType[] = {0, 4, 11, 29, 30};
constexpr int kTriangleType[] = {0, 2, 9, 21, 23};
constexpr int kMaxOrder = 4;

int order_in(const int (&types)[kMaxOrder + 1], int type) {
  for (int p = 1; p <= kMaxOrder; ++p)
    if (types[p] == type) return p;
  return 0;
}
int tet_order_of(int type) { return order_in(kTetType, type); }
int triangle_order_of(int type) { return order_in(kTriangleType, type); }

struct ElementList {
  int nodes_per = 0;
  std::vector<std::int64_t> tag;
  std::vector<int> entity, physical;
  std::vector<std::int64_t> nodes;  // nodes_per per element, node tags
};

struct Raw {
  std::vector<std::int64_t> node_tag;
  std::vector<double> xyz;
  std::vector<int> node_dim, node_entity;
  std::map<int, ElementList> by_type;  // only tets, triangles and linear prisms 6, pyramids 7
  std::size_t other_volume = 0;        // hexahedra, high-order prisms and pyramids
  std::map<std::pair<int, int>, int> entity_physical;
  std::map<std::pair<int, int>, int> entity_parent;  // partitioned (dim, tag) -> its entity of that dim
  std::size_t ignored = 0;
  bool binary = false;
  double version = 0;
};

/// Reads an ASCII-or-binary value: MSH binary stores size_t as 8 bytes, int as 4, double as 8.
struct Reader {
  Cursor& c;
  bool bin;
  std::int64_t size() { return bin ? static_cast<std::int64_t>(c.binary<std::uint64_t>()) : c.integer<std::int64_t>(); }
  int i32() { return bin ? c.binary<std::int32_t>() : c.integer<int>(); }
  double f64() { return bin ? c.binary<double>() : c.real(); }
};

void keep_element(Raw& raw, int type, std::int64_t tag, int entity, int physical,
                  const std::int64_t* nodes) {
  if (tet_order_of(type) == 0 && triangle_order_of(type) == 0 && type != 6 && type != 7) {
    ++raw.ignored;
    if (type == 5 || type == 12 || type == 13 || type == 14 || type == 17 || type == 18 || type == 19) ++raw.other_volume;
    return;
  }
  if (type == 6 || type == 7) ++raw.ignored;
  ElementList& l = raw.by_type[type];
  l.nodes_per = nodes_of_type(type);
  l.tag.push_back(tag);
  l.entity.push_back(entity);
  l.physical.push_back(physical);
  l.nodes.insert(l.nodes.end(), nodes, nodes + l.nodes_per);
}

void read_format(Cursor& c, Raw& raw) {
  const std::string_view v = c.token();
  raw.version = std::stod(std::string(v));
  const int file_type = c.integer<int>();
  const int data_size = c.integer<int>();
  raw.binary = file_type == 1;
  if (raw.version < 2.0 || raw.version >= 5.0 || (raw.version >= 3.0 && raw.version < 4.0))
    c.fail("unsupported MSH version " + std::string(v));
  if (raw.binary) {
    if (data_size != 8) c.fail("unsupported binary data size");
    c.skip_line();
    if (c.binary<std::int32_t>() != 1) c.fail("byte-swapped (big-endian) binary MSH is not supported");
  }
  c.expect_end("MeshFormat");
}

void read_physical_names(Cursor& c, MshReadResult& out) {
  const int n = c.integer<int>();
  for (int i = 0; i < n; ++i) {
    MshPhysicalName p;
    p.dim = c.integer<int>();
    p.tag = c.integer<int>();
    std::string_view rest = c.line();
    const auto a = rest.find('"');
    const auto b = rest.rfind('"');
    if (a != std::string_view::npos && b > a) p.name = std::string(rest.substr(a + 1, b - a - 1));
    out.physical_names.push_back(std::move(p));
  }
  c.expect_end("PhysicalNames");
}

// The rest of an entity's line after its tags: the point or box, the physical groups (the first
// kept), the bounding entities.
void read_entity_rest(Reader& r, int dim, int tag, Raw& raw) {
  for (int k = 0; k < (dim == 0 ? 3 : 6); ++k) r.f64();
  const std::int64_t nphys = r.size();
  for (std::int64_t k = 0; k < nphys; ++k) {
    const int p = r.i32();
    if (k == 0) raw.entity_physical[{dim, tag}] = p;
  }
  if (dim > 0) {
    const std::int64_t nb = r.size();
    for (std::int64_t k = 0; k < nb; ++k) r.i32();
  }
}

void read_entities41(Cursor& c, Raw& raw) {
  if (raw.binary) c.skip_line();
  Reader r{c, raw.binary};
  std::int64_t count[4];
  for (auto& n : count) n = r.size();
  for (int dim = 0; dim < 4; ++dim)
    for (std::int64_t e = 0; e < count[dim]; ++e) {
      const int tag = r.i32();
      read_entity_rest(r, dim, tag, raw);
    }
  c.expect_end("Entities");
}

// Gmsh's partitioned entities: their physical groups, and the entity each one is a part of.
void read_partitioned_entities41(Cursor& c, Raw& raw) {
  if (raw.binary) c.skip_line();
  Reader r{c, raw.binary};
  r.size();  // partitions
  const std::int64_t ghosts = r.size();
  for (std::int64_t g = 0; g < ghosts; ++g) {
    r.i32();
    r.i32();
  }
  std::int64_t count[4];
  for (auto& n : count) n = r.size();
  for (int dim = 0; dim < 4; ++dim)
    for (std::int64_t e = 0; e < count[dim]; ++e) {
      const int tag = r.i32();
      const int parent_dim = r.i32();
      const int parent = r.i32();
      const std::int64_t partitions = r.size();
      for (std::int64_t k = 0; k < partitions; ++k) r.i32();
      read_entity_rest(r, dim, tag, raw);
      if (parent_dim == dim) raw.entity_parent[{dim, tag}] = parent;
    }
  c.expect_end("PartitionedEntities");
}

// A partitioned entity's tag -> that of the entity it is a part of (other tags as they are).
int unpartitioned(const Raw& raw, int dim, int tag) {
  const auto it = raw.entity_parent.find({dim, tag});
  return it == raw.entity_parent.end() ? tag : it->second;
}

void read_nodes41(Cursor& c, Raw& raw) {
  if (raw.binary) c.skip_line();
  Reader r{c, raw.binary};
  const std::int64_t blocks = r.size();
  const std::int64_t total = r.size();
  r.size();
  r.size();
  raw.node_tag.reserve(static_cast<std::size_t>(total));
  raw.xyz.reserve(static_cast<std::size_t>(total) * 3);
  for (std::int64_t b = 0; b < blocks; ++b) {
    const int dim = r.i32();
    const int tag = unpartitioned(raw, dim, r.i32());
    const int parametric = r.i32();
    const std::int64_t n = r.size();
    const std::size_t first = raw.node_tag.size();
    for (std::int64_t i = 0; i < n; ++i) raw.node_tag.push_back(r.size());
    for (std::int64_t i = 0; i < n; ++i) {
      for (int k = 0; k < 3; ++k) raw.xyz.push_back(r.f64());
      if (parametric)
        for (int k = 0; k < dim; ++k) r.f64();
    }
    raw.node_dim.resize(first + static_cast<std::size_t>(n), dim);
    raw.node_entity.resize(first + static_cast<std::size_t>(n), tag);
  }
  c.expect_end("Nodes");
}

void read_elements41(Cursor& c, Raw& raw) {
  if (raw.binary) c.skip_line();
  Reader r{c, raw.binary};
  const std::int64_t blocks = r.size();
  r.size();
  r.size();
  r.size();
  std::vector<std::int64_t> nodes;
  for (std::int64_t b = 0; b < blocks; ++b) {
    const int dim = r.i32();
    const int block_entity = r.i32();
    const int type = r.i32();
    const std::int64_t n = r.size();
    const int per = nodes_of_type(type);
    const int entity = unpartitioned(raw, dim, block_entity);
    auto phys = raw.entity_physical.find({dim, block_entity});
    if (phys == raw.entity_physical.end()) phys = raw.entity_physical.find({dim, entity});
    const int physical = phys == raw.entity_physical.end() ? 0 : phys->second;
    if (per == 0) {
      if (raw.binary) c.fail("unknown element type " + std::to_string(type));
      c.skip_line();
      for (std::int64_t i = 0; i < n; ++i) c.skip_line();
      raw.ignored += static_cast<std::size_t>(n);
      continue;
    }
    nodes.resize(static_cast<std::size_t>(per));
    for (std::int64_t i = 0; i < n; ++i) {
      const std::int64_t tag = r.size();
      for (int k = 0; k < per; ++k) nodes[static_cast<std::size_t>(k)] = r.size();
      keep_element(raw, type, tag, entity, physical, nodes.data());
    }
  }
  c.expect_end("Elements");
}

void read_nodes22(Cursor& c, Raw& raw) {
  const std::int64_t n = c.integer<std::int64_t>();
  if (raw.binary) c.skip_line();
  raw.node_tag.reserve(static_cast<std::size_t>(n));
  raw.xyz.reserve(static_cast<std::size_t>(n) * 3);
  for (std::int64_t i = 0; i < n; ++i) {
    raw.node_tag.push_back(raw.binary ? c.binary<std::int32_t>() : c.integer<std::int64_t>());
    for (int k = 0; k < 3; ++k) raw.xyz.push_back(raw.binary ? c.binary<double>() : c.real());
  }
  c.expect_end("Nodes");
}

void read_elements22(Cursor& c, Raw& raw) {
  const std::int64_t n = c.integer<std::int64_t>();
  std::vector<std::int64_t> nodes;
  if (raw.binary) {
    c.skip_line();
    std::int64_t done = 0;
    while (done < n) {
      const int type = c.binary<std::int32_t>();
      const int count = c.binary<std::int32_t>();
      const int ntags = c.binary<std::int32_t>();
      const int per = nodes_of_type(type);
      if (per == 0) c.fail("unknown element type " + std::to_string(type));
      nodes.resize(static_cast<std::size_t>(per));
      for (int i = 0; i < count; ++i) {
        const int tag = c.binary<std::int32_t>();
        int physical = 0, entity = 0;
        for (int k = 0; k < ntags; ++k) {
          const int t = c.binary<std::int32_t>();
          if (k == 0) physical = t;
          if (k == 1) entity = t;
        }
        for (int k = 0; k < per; ++k) nodes[static_cast<std::size_t>(k)] = c.binary<std::int32_t>();
        keep_element(raw, type, tag, entity, physical, nodes.data());
      }
      done += count;
    }
  } else {
    for (std::int64_t i = 0; i < n; ++i) {
      const std::int64_t tag = c.integer<std::int64_t>();
      const int type = c.integer<int>();
      const int ntags = c.integer<int>();
      int physical = 0, entity = 0;
      for (int k = 0; k < ntags; ++k) {
        const int t = c.integer<int>();
        if (k == 0) physical = t;
        if (k == 1) entity = t;
      }
      const int per = nodes_of_type(type);
      if (per == 0) {
        c.skip_line();
        ++raw.ignored;
        continue;
      }
      nodes.resize(static_cast<std::size_t>(per));
      for (int k = 0; k < per; ++k) nodes[static_cast<std::size_t>(k)] = c.integer<std::int64_t>();
      keep_element(raw, type, tag, entity, physical, nodes.data());
    }
  }
  c.expect_end("Elements");
}

/// Converts one kind of element: sorted by element tag, node tags -> node indices.
void convert(const ElementList& l, const std::unordered_map<std::int64_t, int>& index,
             const Cursor& c, IndexMatrix& elems, Tags& region, Tags& entity, Tags& physical) {
  const std::size_t n = l.tag.size();
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t(0));
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return l.tag[a] < l.tag[b]; });
  elems.resize(static_cast<Eigen::Index>(n), l.nodes_per);
  region.resize(static_cast<Eigen::Index>(n));
  entity.resize(static_cast<Eigen::Index>(n));
  physical.resize(static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t e = order[i];
    for (int k = 0; k < l.nodes_per; ++k) {
      const auto it = index.find(l.nodes[e * static_cast<std::size_t>(l.nodes_per) + static_cast<std::size_t>(k)]);
      if (it == index.end()) c.fail("element " + std::to_string(l.tag[e]) + " uses an unknown node");
      elems(static_cast<Eigen::Index>(i), k) = it->second;
    }
    const auto row = static_cast<Eigen::Index>(i);
    entity(row) = l.entity[e];
    physical(row) = l.physical[e];
    region(row) = l.physical[e] != 0 ? l.physical[e] : l.entity[e];
  }
}

}  // namespace

MshReadResult read_msh(const std::string& path) {
  const std::string data = detail::load_file(path);
  Cursor c(data, path);
  Raw raw;
  MshReadResult out;
  bool have_format = false;
  while (!c.at_end()) {
    const std::string_view section = c.token();
    if (section.size() < 2 || section[0] != '$') c.fail("expected a $Section");
    const std::string_view name = section.substr(1);
    if (name == "MeshFormat") {
      read_format(c, raw);
      have_format = true;
      continue;
    }
    if (!have_format) c.fail("missing $MeshFormat");
    const bool v4 = raw.version >= 4.0;
    if (name == "PhysicalNames") {
      read_physical_names(c, out);
    } else if (name == "Entities" && v4) {
      read_entities41(c, raw);
    } else if (name == "PartitionedEntities" && v4) {
      read_partitioned_entities41(c, raw);
    } else if (name == "Nodes") {
      v4 ? read_nodes41(c, raw) : read_nodes22(c, raw);
    } else if (name == "Elements") {
      v4 ? read_elements41(c, raw) : read_elements22(c, raw);
    } else {
      c.skip_section(name);
    }
  }
  if (!have_format) c.fail("not a Gmsh MSH file (no $MeshFormat)");
  CURVEMESH_VERIFY(raw.version < 4.0 || raw.version >= 4.1, Stage::io, ExitCode::input,
                   "cannot read " << path << ": MSH 4.0 is not supported (use 4.1 or 2.2)");

  // Nodes sorted by tag.
  const std::size_t nn = raw.node_tag.size();
  std::vector<std::size_t> order(nn);
  std::iota(order.begin(), order.end(), std::size_t(0));
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return raw.node_tag[a] < raw.node_tag[b]; });
  std::unordered_map<std::int64_t, int> index;
  index.reserve(nn * 2);
  VolumeMeshData& m = out.mesh;
  m.nodes.resize(static_cast<Eigen::Index>(nn), 3);
  const bool classified = raw.node_dim.size() == nn && nn > 0;
  if (classified) {
    m.node_dim.resize(static_cast<Eigen::Index>(nn));
    m.node_entity.resize(static_cast<Eigen::Index>(nn));
  }
  for (std::size_t i = 0; i < nn; ++i) {
    const std::size_t s = order[i];
    if (!index.emplace(raw.node_tag[s], static_cast<int>(i)).second)
      c.fail("duplicate node tag " + std::to_string(raw.node_tag[s]));
    for (int k = 0; k < 3; ++k) m.nodes(static_cast<Eigen::Index>(i), k) = raw.xyz[s * 3 + static_cast<std::size_t>(k)];
    if (classified) {
      m.node_dim(static_cast<Eigen::Index>(i)) = raw.node_dim[s];
      m.node_entity(static_cast<Eigen::Index>(i)) = raw.node_entity[s];
    }
  }

  // The order of the tets (else of the triangles); one order per file.
  auto order_present = [&](const int (&types)[kMaxOrder + 1], const char* what) {
    int found = 0;
    for (int p = 1; p <= kMaxOrder; ++p) {
      if (raw.by_type.count(types[p]) == 0) continue;
      CURVEMESH_VERIFY(found == 0, Stage::io, ExitCode::input,
                       "cannot read " << path << ": mixes " << nodes_of_type(types[found]) << "-node and "
                                      << nodes_of_type(types[p]) << "-node " << what);
      found = p;
    }
    return found;
  };
  const int tet_order = order_present(kTetType, "tetrahedra"), tri_order = order_present(kTriangleType, "triangles");
  m.order = tet_order > 0 ? tet_order : std::max(tri_order, 1);
  CURVEMESH_VERIFY(tri_order == 0 || tri_order == m.order, Stage::io, ExitCode::input,
                   "cannot read " << path << ": triangle order differs from tetrahedron order");
  const int tet_type = kTetType[m.order], tri_type = kTriangleType[m.order];
  const ElementList empty_tets{nodes_of_type(tet_type), {}, {}, {}, {}}, empty_tris{nodes_of_type(tri_type), {}, {}, {}, {}};
  const auto tets = raw.by_type.find(tet_type);
  const auto tris = raw.by_type.find(tri_type);
  convert(tets != raw.by_type.end() ? tets->second : empty_tets, index, c,
          m.tets, m.tet_region, out.tet_entity, out.tet_physical);
  convert(tris != raw.by_type.end() ? tris->second : empty_tris, index, c,
          m.triangles, m.triangle_face, out.triangle_entity, out.triangle_physical);
  for (const auto& [type, list] : raw.by_type) {
    if (type != 6 && type != 7) continue;
    Tags physical;
    MixedVolumeElements& x = out.mixed;
    convert(list, index, c, type == 6 ? x.prisms : x.pyramids, type == 6 ? x.prism_region : x.pyramid_region,
            type == 6 ? x.prism_entity : x.pyramid_entity, physical);
  }
  // Names go with the tags only when every element's tag is its physical one.
  auto all_physical = [](const Tags& physical) { return physical.size() > 0 && (physical.array() > 0).all(); };
  const bool name_regions = all_physical(out.tet_physical), name_faces = all_physical(out.triangle_physical);
  for (const MshPhysicalName& p : out.physical_names) {
    if (p.dim == 3 && name_regions) m.region_names[p.tag] = p.name;
    if (p.dim == 2 && name_faces) m.face_names[p.tag] = p.name;
  }
  out.mixed.other = raw.other_volume;
  out.ignored_elements = raw.ignored;
  out.version = raw.version;
  out.binary = raw.binary;
  return out;
}

}  // namespace curvemesh::io
