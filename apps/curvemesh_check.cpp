// curvemesh-check: certifies every tetrahedron of an existing .msh file (ours or Gmsh's) with
// Bézier bounds of det J, and optionally measures its boundary against a CAD model.
//
// Sample runs:
//   curvemesh-check part.msh
//   curvemesh-check gmsh_p2.msh --cad part.step --report check.json --plot hist.svg
//
// Input: MSH 4.1 or 2.2, ASCII or binary, with 10-node tets (P2), 20- or 35-node tets (P3, P4:
// Gmsh types 29, 30) or 4-node tets (straight: det J is constant per tet, so certification is the
// sign of its volume). --cad takes P1 and P2 meshes only.
// --cad: the mesh's own entity tags are ignored (a Gmsh file numbers the CAD its own way); every
// boundary-triangle node and triangle sample is measured against the nearest CAD face.
//
// Exit codes: 0 every tet certified valid, 1 some tet invalid or undecided, 2 usage (bad option,
// --plot with an unknown extension, PNG without rsvg-convert, or --cad with a P3/P4 mesh), 3 mesh or CAD file missing or
// unreadable, or an output not writable.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include "curvemesh/cad/cad.h"
#include "curvemesh/core/error.h"
#include "curvemesh/core/geometry.h"
#include "curvemesh/io/atomic_file.h"
#include "curvemesh/io/msh.h"
#include "curvemesh/pipeline/report.h"
#include "curvemesh/pipeline/version.h"
#include "curvemesh/quality/certify.h"
#include "app_support.h"
#include "curvemesh/quality/histogram_svg.h"
#include "curvemesh/quality/nearest_face.h"
#include "curvemesh/quality/report.h"

extern char** environ;

namespace cm = curvemesh;

namespace {

constexpr int kExitNotValid = 1;

struct Arguments {
  std::string mesh, cad, report, plot;
  int threads = 0;
  bool quiet = false;
};

// A straight P2 mesh from 4-node tets: one mid-edge node per distinct edge.
cm::Tets10 straight_p2(const cm::io::IndexMatrix& tets4, cm::Points& nodes) {
  const Eigen::Index nt = tets4.rows();
  std::map<std::pair<int, int>, int> mid;
  std::vector<Eigen::RowVector3d> extra;
  cm::Tets10 tets(nt, 10);
  for (Eigen::Index t = 0; t < nt; ++t) {
    for (int k = 0; k < 4; ++k) tets(t, k) = tets4(t, k);
    for (int e = 0; e < 6; ++e) {
      const int a = tets4(t, cm::kTetEdge[e][0]), b = tets4(t, cm::kTetEdge[e][1]);
      const auto key = std::minmax(a, b);
      auto [it, fresh] = mid.emplace(key, static_cast<int>(nodes.rows() + extra.size()));
      if (fresh) extra.push_back(0.5 * (nodes.row(a) + nodes.row(b)));
      tets(t, 4 + e) = it->second;
    }
  }
  const Eigen::Index n0 = nodes.rows();
  nodes.conservativeResize(n0 + static_cast<Eigen::Index>(extra.size()), 3);
  for (std::size_t i = 0; i < extra.size(); ++i) nodes.row(n0 + static_cast<Eigen::Index>(i)) = extra[i];
  return tets;
}

// Tet faces that belong to one tet only (used when the file carries no triangles).
cm::TriangleNodes boundary_of(const cm::io::IndexMatrix& tets, int order) {
  static constexpr int kFace[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
  std::map<std::array<int, 3>, std::pair<int, std::array<int, 6>>> faces;
  for (Eigen::Index t = 0; t < tets.rows(); ++t)
    for (const auto& f : kFace) {
      std::array<int, 6> row{};
      for (int k = 0; k < 3; ++k) row[k] = tets(t, f[k]);
      if (order == 2)
        for (int k = 0; k < 3; ++k) row[3 + k] = tets(t, cm::tet_edge_node(f[cm::kTriEdge[k][0]], f[cm::kTriEdge[k][1]]));
      std::array<int, 3> key{row[0], row[1], row[2]};
      std::sort(key.begin(), key.end());
      auto& entry = faces[key];
      ++entry.first;
      entry.second = row;
    }
  std::vector<std::array<int, 6>> once;
  for (const auto& [key, entry] : faces)
    if (entry.first == 1) once.push_back(entry.second);
  const int cols = order == 2 ? 6 : 3;
  cm::TriangleNodes out(static_cast<Eigen::Index>(once.size()), cols);
  for (std::size_t f = 0; f < once.size(); ++f)
    for (int k = 0; k < cols; ++k) out(static_cast<Eigen::Index>(f), k) = once[f][k];
  return out;
}

std::vector<long> elements_with(const cm::CertificationResult& c, cm::ElementStatus status) {
  std::vector<long> out;
  for (std::size_t t = 0; t < c.status.size(); ++t)
    if (c.status[t] == status) out.push_back(static_cast<long>(t));
  return out;
}

int run(int argc, char** argv) {
  CLI::App app{"curvemesh-check: certify the tetrahedra of a .msh file (Bezier bounds of det J)"};
  app.set_version_flag("--version", std::string("curvemesh-check ") + cm::kVersion);
  Arguments a;
  app.add_option("mesh", a.mesh, "MSH 4.1/2.2 file (ASCII or binary) with 4-, 10-, 20- or 35-node tets")->required();
  app.add_option("--cad", a.cad, "STEP/IGES model: also measure the boundary against its nearest faces");
  app.add_option("--report", a.report, "write a JSON report (same quality/geometry keys as curvemesh)");
  app.add_option("--threads", a.threads, "worker threads (0 = all cores); results do not depend on it")
      ->check(CLI::Range(0, 1024));
  app.add_option("--plot", a.plot, "scaled-Jacobian histogram: .svg, or .png (needs rsvg-convert)");
  app.add_flag("-q,--quiet", a.quiet, "print only the summary line");
  app.footer("Exit codes: 0 all tets certified valid, 1 some invalid or undecided, 2 usage, "
             "3 unreadable input or unwritable output.");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : static_cast<int>(cm::ExitCode::usage);
  }

  std::string converter;
  if (!a.plot.empty()) {
    converter = cm::app::check_plot_path(a.plot);
    cm::app::check_writable(a.plot, "plot");
  }
  if (!a.report.empty()) cm::app::check_writable(a.report, "report");

  cm::Log log;
  log.level = a.quiet ? cm::LogLevel::quiet : cm::LogLevel::info;
  cm::Stopwatch total;
  cm::Stopwatch watch;
  const cm::io::MshReadResult file = cm::io::read_msh(a.mesh);
  const cm::io::VolumeMeshData& mesh = file.mesh;
  const double t_read = watch.seconds();
  if (mesh.tets.rows() == 0)
    throw cm::Error(cm::Stage::io, cm::ExitCode::input, "'" + a.mesh + "' holds no tetrahedra");
  char buffer[256];
  std::snprintf(buffer, sizeof buffer, "%s: MSH %.1f %s, %ld nodes, %ld %d-node tets, %ld triangles", a.mesh.c_str(),
                file.version, file.binary ? "binary" : "ASCII", static_cast<long>(mesh.nodes.rows()),
                static_cast<long>(mesh.tets.rows()), mesh.nodes_per_tet(), static_cast<long>(mesh.triangles.rows()));
  log.info(buffer);

  if (!a.cad.empty() && mesh.order > 2)
    throw cm::Error(cm::Stage::cli, cm::ExitCode::usage,
                    "--cad measures P1 and P2 meshes only ('" + a.mesh + "' is of order " + std::to_string(mesh.order) + ")");
  cm::Points nodes = mesh.nodes;
  cm::Tets10 tets;
  if (mesh.order == 2) {
    tets = mesh.tets;
  } else if (mesh.order == 1) {
    log.info("linear mesh (4-node tets): every element is straight, det J is constant; "
             "certification is the sign of each tet's volume");
    tets = straight_p2(mesh.tets, nodes);
  }

  watch = cm::Stopwatch();
  cm::CertifyOptions certify_options;
  certify_options.threads = a.threads;
  const cm::CertificationResult certified =
      mesh.order <= 2 ? cm::certify(nodes, tets, certify_options)
                      : cm::certify(nodes, mesh.tets, cm::make_tet_basis(mesh.order), certify_options);
  const cm::QualityReport quality = cm::quality_report(certified);
  const double t_certify = watch.seconds();
  std::printf("%s\n", cm::summary_line(quality).c_str());
  const auto invalid = elements_with(certified, cm::ElementStatus::invalid);
  const auto undecided = elements_with(certified, cm::ElementStatus::undecided);
  if (!invalid.empty()) {
    std::string list;
    for (std::size_t i = 0; i < std::min<std::size_t>(invalid.size(), 10); ++i)
      list += (i ? " " : "") + std::to_string(invalid[i] + 1);
    log.info("invalid tets (1-based position among the file's tets, first 10): " + list);
  }

  std::optional<cm::FidelityReport> fidelity;
  double t_geometry = 0;
  if (!a.cad.empty()) {
    watch = cm::Stopwatch();
    const cm::CadModel model = cm::load_cad(a.cad, cm::CadOptions{}, cm::silent_log());
    const cm::TriangleNodes triangles =
        mesh.triangles.rows() > 0 ? cm::TriangleNodes(mesh.triangles) : boundary_of(mesh.tets, mesh.order);
    cm::FidelityOptions fidelity_options;
    fidelity_options.threads = a.threads;
    fidelity = cm::nearest_face_fidelity(model, mesh.nodes, triangles, fidelity_options);
    t_geometry = watch.seconds();
    const double mesh_diag = cm::bbox_diagonal(mesh.nodes);
    if (model.info.bbox_diagonal > 0 && std::abs(std::log(mesh_diag / model.info.bbox_diagonal)) > std::log(1.5))
      log.info("warning: the mesh's size (diagonal " + std::to_string(mesh_diag) + ") differs from the CAD's (" +
               std::to_string(model.info.bbox_diagonal) + " " + model.info.units + "): different length units?");
    std::snprintf(buffer, sizeof buffer,
                  "geometry (nearest CAD face): %ld boundary nodes, max distance %.3g (%.3g of diagonal); "
                  "%ld triangles, max deviation curved %.3g, straight %.3g (of diagonal)",
                  fidelity->nodes_checked, fidelity->max_node_distance, fidelity->max_node_distance_rel,
                  fidelity->triangles_checked, fidelity->max_curved_deviation_rel,
                  fidelity->max_straight_deviation_rel);
    if (a.quiet) std::printf("%s\n", buffer); else log.info(buffer);
  }

  if (!a.plot.empty()) {
    const std::string svg =
        cm::histogram_svg(quality.histogram, "Scaled Jacobian: " + std::filesystem::path(a.mesh).filename().string());
    cm::app::write_plot(a.plot, svg, converter);
    log.info("plot: " + a.plot);
  }

  if (!a.report.empty()) {
    nlohmann::json report;
    report["input"] = a.mesh;
    report["version"] = cm::kVersion;
    report["mesh"] = {{"nodes", mesh.nodes.rows()},
                      {"tetrahedra", mesh.tets.rows()},
                      {"boundary_triangles", mesh.triangles.rows()},
                      {"order", mesh.order},
                      {"msh_version", file.version},
                      {"binary", file.binary}};
    report["quality"] = cm::quality_json(quality);
    report["invalid_elements"] = invalid;      // 0-based positions among the file's tets (by element tag)
    report["undecided_elements"] = undecided;
    if (fidelity) {
      report["cad"] = a.cad;
      report["geometry"] = cm::geometry_json(*fidelity);
      report["geometry"]["method"] = "nearest_face";
      report["geometry"]["worst_node"] = fidelity->worst_node;          // 0-based, in node-tag order
      report["geometry"]["worst_triangle"] = fidelity->worst_triangle;  // 0-based, in element-tag order
    }
    report["timings_s"] = {{"read", t_read}, {"certify", t_certify}, {"geometry", t_geometry},
                           {"total", total.seconds()}};
    cm::write_report(a.report, report);
    log.info("report: " + a.report);
  }
  return quality.certified_invalid == 0 && quality.undecided == 0 ? 0 : kExitNotValid;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const cm::Error& e) {
    std::fprintf(stderr, "curvemesh-check: error [%s]: %s\n", cm::stage_name(e.stage()), e.what());
    const auto code = e.code();
    return code == cm::ExitCode::usage ? 2 : 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "curvemesh-check: error: %s\n", e.what());
    return 3;
  }
}
