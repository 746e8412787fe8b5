// mesh_surface: edges once, faces independently (in parallel, deterministic), then glue by ids.
#include <Standard_Failure.hxx>
#include <TopoDS.hxx>

#include <exception>
#include <unordered_map>

#include "curvemesh/core/error.h"
#include "curvemesh/core/parallel.h"
#include "surface/surface_internal.h"

namespace curvemesh {
namespace sd = surface_detail;
namespace {

struct FaceResult {
  sd::FaceMesh mesh;
  bool flip = false;
  std::exception_ptr error;
  std::vector<int> crossing;  // edges to refine (CrossingEdges)
};

// +1 when counter-clockwise uv triangles already point along face_normal, else flip.
bool needs_flip(const CadModel& model, int face, const sd::FaceMesh& m) {
  double vote = 0;
  const size_t step = std::max<size_t>(1, m.tris.size() / 16);
  for (size_t t = 0; t < m.tris.size(); t += step) {
    const auto& T = m.tris[t];
    const Eigen::Vector3d n = (m.x[T[1]] - m.x[T[0]]).cross(m.x[T[2]] - m.x[T[0]]);
    if (!(n.norm() > 0)) continue;
    const Eigen::Vector2d uv = (m.uv[T[0]] + m.uv[T[1]] + m.uv[T[2]]) / 3;
    vote += n.normalized().dot(face_normal(model, face, uv));
  }
  return vote < 0;
}

void mesh_one_face(const CadModel& model, int f, const sd::SizeParams& p, const SurfaceOptions& o,
                   const std::vector<sd::EdgeMesh>& edges, const sd::GlobalVertices& g,
                   const sd::SegmentSet& segments, FaceResult& r) {
  try {
    // A fault of OCCT in this face's task, on whichever thread runs it, ends up in the catch of
    // Standard_Failure below (src/cad/faults.h; the model holds the handlers).
    OCC_CATCH_SIGNALS
    const OcctModel& m = *model.occt;
    sd::FaceGeometry geom(TopoDS::Face(m.faces(f)));
    sd::FaceSize size(geom, p);
    r.mesh = sd::face_start_mesh(m, f, geom, edges, g, size);
    if (o.remesh) sd::remesh_face(r.mesh, geom, size, segments, o.remesh_iterations);
    r.flip = needs_flip(model, f, r.mesh);
  } catch (const sd::CrossingEdges& c) {
    r.crossing = c.edges;
    r.error = std::make_exception_ptr(Error(Stage::surface, ExitCode::meshing,
        "face " + std::to_string(f) + ": edge polylines intersect in the (u,v) domain"));
  } catch (const Error&) {
    r.error = std::current_exception();
  } catch (const Standard_Failure& e) {
    r.error = std::make_exception_ptr(Error(Stage::surface, ExitCode::meshing,
        "face " + std::to_string(f) + ": OpenCASCADE failed (" + e.DynamicType()->Name() + "): " + e.GetMessageString()));
  } catch (const std::exception& e) {
    r.error = std::make_exception_ptr(
        Error(Stage::surface, ExitCode::meshing, "face " + std::to_string(f) + ": " + e.what()));
  } catch (...) {
    r.error = std::current_exception();
  }
}

// Every solid's boundary (its faces, interfaces flipped for the second solid) must be a closed
// 2-manifold with consistent orientation: each directed edge exactly once, never its twin twice.
void check_closed(const SurfaceMesh& s, const OcctModel& m) {
  const int ns = m.solids.Extent();
  const std::vector<std::vector<int>> solid_tris = sd::solid_shells(s, m);
  for (int solid = 1; solid <= ns; ++solid) {
    std::unordered_map<std::uint64_t, int> directed;  // (a,b) ordered key -> count
    directed.reserve(solid_tris[solid].size() * 4);
    for (int st : solid_tris[solid]) {
      const int t = std::abs(st) - 1;
      for (int i = 0; i < 3; ++i) {
        int a = s.triangles(t, i), b = s.triangles(t, (i + 1) % 3);
        if (st < 0) std::swap(a, b);
        ++directed[(std::uint64_t(std::uint32_t(a)) << 32) | std::uint32_t(b)];
      }
    }
    for (const auto& [key, n] : directed) {
      const std::uint64_t twin = (key << 32) | (key >> 32);
      auto it = directed.find(twin);
      if (n == 1 && it != directed.end() && it->second == 1) continue;
      const int a = int(key >> 32), b = int(key & 0xffffffffu);
      int face = 0;
      for (int st : solid_tris[solid]) {
        const int t = std::abs(st) - 1;
        for (int i = 0; i < 3; ++i)
          if (sd::segment_key(s.triangles(t, i), s.triangles(t, (i + 1) % 3)) == sd::segment_key(a, b))
            face = s.triangle_face(t);
      }
      throw Error(Stage::surface, ExitCode::meshing,
                  "face " + std::to_string(face) + ": the boundary of solid " + std::to_string(solid) +
                      " is not a closed oriented manifold at mesh edge (" + std::to_string(a) + "," +
                      std::to_string(b) + "): used " + std::to_string(n) + " time(s), twin " +
                      std::to_string(it == directed.end() ? 0 : it->second) + "; vertices on dim/entity " +
                      std::to_string(s.vertex_on.dim(a)) + "/" + std::to_string(s.vertex_on.entity(a)) + ", " +
                      std::to_string(s.vertex_on.dim(b)) + "/" + std::to_string(s.vertex_on.entity(b)));
    }
  }
}

}  // namespace

std::vector<std::vector<int>> sd::solid_shells(const SurfaceMesh& s, const OcctModel& m) {
  std::vector<std::vector<int>> shells(m.solids.Extent() + 1);
  for (int t = 0; t < s.triangles.rows(); ++t) {
    const auto& fs = m.face_solids[s.triangle_face(t) - 1];
    for (size_t k = 0; k < fs.size(); ++k) shells[fs[k]].push_back(k == 0 ? t + 1 : -(t + 1));
  }
  return shells;
}

SurfaceMesh mesh_surface(const CadModel& model, const SurfaceOptions& options, const Log& log) {
  CURVEMESH_VERIFY(options.size > 0, Stage::surface, ExitCode::usage, "surface size must be > 0, got " << options.size);
  CURVEMESH_VERIFY(model.occt, Stage::surface, ExitCode::meshing, "the CAD model is empty");
  const OcctModel& m = *model.occt;
  const sd::SizeParams p = sd::resolve_size_params(options);
  Stopwatch clock;

  // Edges whose polylines cross in some face are refined (halved) and everything is meshed again.
  const int nf = m.faces.Extent();
  std::vector<double> factors(m.edges.Extent(), 1.0);
  sd::GlobalVertices g;
  std::vector<sd::EdgeMesh> edges;
  std::vector<FaceResult> results;
  for (int attempt = 0;; ++attempt) {
    g = sd::GlobalVertices();
    edges = sd::discretise_edges(m, p, g, nullptr, &factors);
    for (int pass = 0; pass < 2; ++pass) {  // narrow faces: edges as fine as the faces are wide
      const sd::EdgeCaps caps = sd::thin_face_caps(m, edges, g, p);
      if (caps.empty()) break;
      g = sd::GlobalVertices();
      edges = sd::discretise_edges(m, p, g, &caps, &factors);
    }
    sd::SegmentSet segments;
    for (const auto& em : edges)
      if (!em.degenerated)
        for (size_t k = 1; k < em.global.size(); ++k) segments.insert(sd::segment_key(em.global[k - 1], em.global[k]));
    log.verbose("surface: " + std::to_string(edges.size()) + " edges, " + std::to_string(g.x.size()) +
                " boundary nodes in " + std::to_string(clock.seconds()) + " s");

    results.assign(nf, FaceResult());
    parallel_for(nf, options.threads, [&](long long begin, long long end) {
      for (long long f = begin + 1; f <= end; ++f) mesh_one_face(model, static_cast<int>(f), p, options, edges, g, segments, results[f - 1]);
    }, 1);
    bool refine = false;
    for (const FaceResult& r : results)
      for (int e : r.crossing) factors[e - 1] *= 0.5, refine = true;
    if (!refine || attempt == 4) break;
    log.verbose("surface: edge polylines cross in some face; refining those edges");
  }
  for (const FaceResult& r : results)
    if (r.error) std::rethrow_exception(r.error);

  // Glue: face-interior vertices get global ids after the boundary nodes, in face order.
  size_t ntri = 0;
  for (const FaceResult& r : results) ntri += r.mesh.tris.size();
  std::vector<std::array<int, 3>> tris;
  std::vector<int> tri_face;
  tris.reserve(ntri);
  tri_face.reserve(ntri);
  for (int f = 1; f <= nf; ++f) {
    const sd::FaceMesh& fm = results[f - 1].mesh;
    std::vector<int> gid(fm.uv.size());
    for (size_t v = 0; v < fm.uv.size(); ++v)
      gid[v] = fm.global[v] >= 0 ? fm.global[v] : g.add(fm.x[v], 2, f, fm.uv[v]);
    for (const auto& T : fm.tris) {
      std::array<int, 3> G = {gid[T[0]], gid[T[1]], gid[T[2]]};
      if (G[0] == G[1] || G[1] == G[2] || G[2] == G[0]) continue;  // pole triangle
      if (results[f - 1].flip) std::swap(G[1], G[2]);
      tris.push_back(G);
      tri_face.push_back(f);
    }
  }

  SurfaceMesh s;
  const int nv = int(g.x.size());
  s.vertices.resize(nv, 3);
  s.vertex_on.dim.resize(nv);
  s.vertex_on.entity.resize(nv);
  s.vertex_on.param.resize(nv, 2);
  for (int v = 0; v < nv; ++v) {
    s.vertices.row(v) = g.x[v].transpose();
    s.vertex_on.dim(v) = g.dim[v];
    s.vertex_on.entity(v) = g.entity[v];
    s.vertex_on.param.row(v) = g.param[v].transpose();
  }
  s.triangles.resize(Eigen::Index(tris.size()), 3);
  s.triangle_face.resize(Eigen::Index(tris.size()));
  for (size_t t = 0; t < tris.size(); ++t) {
    s.triangles.row(t) << tris[t][0], tris[t][1], tris[t][2];
    s.triangle_face(t) = tri_face[t];
  }
  std::vector<std::array<int, 3>> segs;
  for (size_t e = 0; e < edges.size(); ++e)
    if (!edges[e].degenerated)
      for (size_t k = 1; k < edges[e].global.size(); ++k) segs.push_back({edges[e].global[k - 1], edges[e].global[k], int(e) + 1});
  s.curve_segments.resize(Eigen::Index(segs.size()), 2);
  s.segment_curve.resize(Eigen::Index(segs.size()));
  for (size_t i = 0; i < segs.size(); ++i) {
    s.curve_segments.row(i) << segs[i][0], segs[i][1];
    s.segment_curve(i) = segs[i][2];
  }
  check_closed(s, m);
  log.info("surface: " + std::to_string(s.triangles.rows()) + " triangles, " + std::to_string(nv) +
           " vertices, " + std::to_string(nf) + " faces in " + std::to_string(clock.seconds()) + " s");
  return s;
}

}  // namespace curvemesh
