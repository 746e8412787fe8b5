// Every file of the real CAD corpus (skipped when the folder is absent): bad_* files are rejected
// with ExitCode::input, the others load into >= 1 solid of positive volume.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <random>

#include <BRepClass3d_SolidClassifier.hxx>

#include "cad/uv_domain.h"
#include "cad/occt_model.h"
#include "curvemesh/core/error.h"
#include "curvemesh/core/file_name.h"

using namespace curvemesh;
namespace fs = std::filesystem;

namespace {

std::vector<std::string> corpus_files() {
  std::vector<std::string> out;
  const fs::path dir(CURVEMESH_CAD_REAL_DIR);
  if (!fs::is_directory(dir)) return out;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string ext = lower_extension(entry.path().string());
    if (ext == ".step" || ext == ".stp" || ext == ".iges" || ext == ".igs")
      out.push_back(entry.path().filename().string());
  }
  std::sort(out.begin(), out.end());
  if (out.empty()) out.push_back("");  // keeps the suite instantiated
  return out;
}

// Files that close only at a looser sewing tolerance (MANIFEST.md: hammer closes at 1e-4 x diag).
double sew_tolerance_for(const std::string& name) { return name == "hammer_45f.iges" ? 1e-4 : 1e-6; }

// On every face, a point offset along the normal projects back at the offset distance (with and
// without a uv guess), and the normal points out of face_solids(face)[0]. Point classification is
// unreliable on slivers and thin features, so a face fails the normal check only on definite
// evidence (offset point inside and opposite point outside) with no sample classified correctly;
// `confirmed_share` of the faces must have their normal confirmed.
void check_queries(const CadModel& m, const std::string& name, double confirmed_share = 0.9) {
  const double eps = 1e-4 * m.info.bbox_diagonal;
  std::vector<std::unique_ptr<BRepClass3d_SolidClassifier>> classifiers;
  for (int s = 1; s <= m.info.solids; ++s)
    classifiers.push_back(std::make_unique<BRepClass3d_SolidClassifier>(m.occt->solids(s)));
  int checked = 0, normals_confirmed = 0;
  for (int f = 1; f <= m.info.faces; ++f) {
    const auto& d = m.occt->face_data[f - 1];
    std::vector<Eigen::Vector2d> samples;
    for (Eigen::Index k = 0; k < d.seed_uv.rows() && samples.size() < 3; k += std::max<Eigen::Index>(1, d.seed_uv.rows() / 3)) {
      const Eigen::Vector2d uv = d.seed_uv.row(k).transpose();
      if (d.classifier->Perform(gp_Pnt2d(uv.x(), uv.y()), Standard_False) == TopAbs_IN) samples.push_back(uv);
    }
    if (samples.empty()) continue;
    ++checked;
    const Eigen::Vector2d uv = samples[0];
    const Eigen::Vector3d x = face_point(m, f, uv), n = face_normal(m, f, uv);
    const FacePoint fp = project_to_face(m, f, x + eps * n, &uv);
    const FacePoint fp0 = project_to_face(m, f, x + eps * n);
    EXPECT_NEAR(fp.distance, eps, 1e-3 * eps) << name << " face " << f << " (with guess)";
    EXPECT_NEAR(fp0.distance, eps, 1e-3 * eps) << name << " face " << f << " (no guess)";
    bool confirmed = false, reversed = false;
    BRepClass3d_SolidClassifier& cls = *classifiers[face_solids(m, f)[0] - 1];
    for (const Eigen::Vector2d& q : samples) {
      for (double rel : {1e-6, 1e-5}) {
        if (confirmed) break;
        const Eigen::Vector3d y = face_point(m, f, q), nq = face_normal(m, f, q);
        const double h = rel * m.info.bbox_diagonal;
        const Eigen::Vector3d po = y + h * nq, pi = y - h * nq;
        cls.Perform(to_occt(po), 1e-3 * h);
        const TopAbs_State out = cls.State();
        cls.Perform(to_occt(pi), 1e-3 * h);
        const TopAbs_State in = cls.State();
        confirmed = confirmed || (out == TopAbs_OUT && in == TopAbs_IN);
        reversed = reversed || (out == TopAbs_IN && in == TopAbs_OUT);
      }
    }
    normals_confirmed += confirmed;
    EXPECT_FALSE(reversed && !confirmed) << name << " face " << f << ": normal points into solid " << face_solids(m, f)[0];
  }
  EXPECT_GT(checked, m.info.faces / 2) << name;
  EXPECT_GE(normals_confirmed, confirmed_share * checked) << name;
  // The fast uv-domain test agrees with OCCT's face classifier wherever both are decided.
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> U(-0.05, 1.05);
  int compared = 0, disagree = 0;
  for (int f = 1; f <= m.info.faces; ++f) {
    const auto& d = m.occt->face_data[f - 1];
    for (int k = 0; k < 20; ++k) {
      const Eigen::Vector2d uv(d.u0 + U(rng) * (d.u1 - d.u0), d.v0 + U(rng) * (d.v1 - d.v0));
      const cad_detail::UvState ours = cad_detail::classify_uv(*d.domain, uv);
      const TopAbs_State occt = d.classifier->Perform(gp_Pnt2d(uv.x(), uv.y()), Standard_False);
      if (ours == cad_detail::UvState::unknown || occt == TopAbs_ON) continue;
      ++compared;
      disagree += (ours == cad_detail::UvState::in) != (occt == TopAbs_IN);
    }
  }
  EXPECT_LE(disagree, compared / 1000) << name << ": " << disagree << " of " << compared << " uv classifications differ";
  std::cout << "[cad-real] " << name << ": uv test vs FClass2d: " << disagree << " of " << compared << " differ\n";
}

// Rays between the end points of two pcurves that nearly meet (a wire vertex with a gap between
// its pcurves, up to 4.5e-3 of the uv range on crankshaft_fillets) are where ray casting can slip
// through the boundary: points on them are classified as OCCT's face classifier does.
void check_uv_rays_through_wire_gaps(const CadModel& m, const std::string& name) {
  int compared = 0, disagree = 0;
  for (int f = 1; f <= m.info.faces; ++f) {
    const auto& d = m.occt->face_data[f - 1];
    std::vector<Eigen::Vector2d> ends;
    for (const auto& c : d.domain->curves)
      for (double t : {c.t0, c.t1}) ends.emplace_back(c.curve->Value(t).X(), c.curve->Value(t).Y());
    const double scale = std::max(d.u1 - d.u0, d.v1 - d.v0);
    for (size_t i = 0; i < ends.size(); ++i)
      for (size_t j = i + 1; j < ends.size(); ++j) {
        const double gap = (ends[i] - ends[j]).norm();
        if (gap < 1e-7 * scale || gap > 1e-2 * scale) continue;
        const Eigen::Vector2d mid = 0.5 * (ends[i] + ends[j]);
        for (int k = 0; k < 16; ++k)  // off the uv box, whose sides are often boundary
          for (const Eigen::Vector2d& uv : {Eigen::Vector2d(d.u0 + (d.u1 - d.u0) * (k + 0.5) / 16.0, mid.y()),
                                            Eigen::Vector2d(mid.x(), d.v0 + (d.v1 - d.v0) * (k + 0.5) / 16.0)}) {
            // Away from the boundary: on it (iso-line edges through the vertex) both answers are right.
            double clearance = std::numeric_limits<double>::infinity();
            for (const auto& seg : d.domain->segments) {
              const Eigen::Vector2d ab = seg.b - seg.a;
              const double t = ab.squaredNorm() > 0 ? std::clamp((uv - seg.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
              clearance = std::min(clearance, (seg.a + t * ab - uv).norm());
            }
            // Near the gap, or in a strip no wider than it, the answer depends on how each
            // classifier closes the gap.
            if (clearance < std::max(1e-3 * scale, gap) || (uv - mid).norm() < 10 * gap) continue;
            const cad_detail::UvState ours = cad_detail::classify_uv(*d.domain, uv);
            const TopAbs_State occt = d.classifier->Perform(gp_Pnt2d(uv.x(), uv.y()), Standard_False);
            if (ours == cad_detail::UvState::unknown || occt == TopAbs_ON) continue;
            ++compared;
            disagree += (ours == cad_detail::UvState::in) != (occt == TopAbs_IN);
          }
      }
  }
  EXPECT_EQ(disagree, 0) << name << ": " << disagree << " of " << compared << " points on rays through wire gaps";
  std::cout << "[cad-real] " << name << ": rays through wire gaps: " << disagree << " of " << compared << " differ\n";
}

// The grid of the uv domain only skips segments that cannot change the answer: it classifies
// exactly as the scan over all segments, on random points and on points next to the boundary
// (across each segment's band, and level with its end points, where rays pass through vertices).
void check_uv_grid_matches_all_segments(const CadModel& m, const std::string& name) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> U(-0.1, 1.1), S(0, 1);
  long compared = 0, differ = 0;
  auto compare = [&](const cad_detail::UvDomain& dom, const Eigen::Vector2d& uv) {
    ++compared;
    differ += cad_detail::classify_uv(dom, uv) != cad_detail::classify_uv_all_segments(dom, uv);
  };
  for (int f = 1; f <= m.info.faces; ++f) {
    const auto& d = m.occt->face_data[f - 1];
    const cad_detail::UvDomain& dom = *d.domain;
    for (int k = 0; k < 200; ++k) compare(dom, {d.u0 + U(rng) * (d.u1 - d.u0), d.v0 + U(rng) * (d.v1 - d.v0)});
    const size_t step = std::max<size_t>(1, dom.segments.size() / 100);
    for (size_t k = 0; k < dom.segments.size(); k += step) {
      const cad_detail::UvSegment& s = dom.segments[k];
      const Eigen::Vector2d along = s.b - s.a, normal(-along.y(), along.x());
      const double scale = normal.norm() > 0 ? 1 / normal.norm() : 0;
      const Eigen::Vector2d q = s.a + S(rng) * along;
      for (double off : {-2.0, -1.0, -0.5, 0.0, 0.5, 1.0, 2.0}) compare(dom, q + off * s.band * scale * normal);
      for (double dx : {-1e-3, 0.0, 1e-3}) compare(dom, {s.a.x() + dx * (d.u1 - d.u0), s.a.y()});
    }
  }
  EXPECT_EQ(differ, 0) << name << ": " << differ << " of " << compared << " uv classifications differ from the full scan";
}

// Points of every edge project back onto it at distance ~0 without a parameter guess (the nearest
// sample may lie on another turn of a helix: m6_screw_thread's threads).
void check_points_on_edges(const CadModel& m, const std::string& name) {
  const double tolerance = 1e-9 * m.info.bbox_diagonal;
  int checked = 0;
  for (int e = 1; e <= m.info.edges; ++e) {
    const Eigen::Vector2d range = edge_range(m, e);
    for (int k = 0; k < 64; ++k) {
      Eigen::Vector3d p;
      try {
        p = edge_point(m, e, range(0) + (range(1) - range(0)) * (k + 0.381966) / 64.0);  // off the samples
      } catch (const Error&) {
        break;  // degenerate edge: no curve to sample
      }
      const double d = project_to_edge(m, e, p).distance;
      EXPECT_LT(d, tolerance) << name << ": edge " << e << " sample " << k;
      ++checked;
    }
  }
  EXPECT_GT(checked, 0) << name;
}

class CadReal : public ::testing::TestWithParam<std::string> {};

TEST_P(CadReal, Loads) {
  const std::string name = GetParam();
  if (name.empty() || !fs::is_directory(CURVEMESH_CAD_REAL_DIR)) GTEST_SKIP() << "no cad-real corpus";
  const std::string path = std::string(CURVEMESH_CAD_REAL_DIR) + "/" + name;
  CadOptions options;
  options.sew_tolerance_rel = sew_tolerance_for(name);
  Stopwatch clock;
  if (name.rfind("bad_", 0) == 0 && name != "bad_t106_blade_surfaces.step") {  // t106 closes by sewing (MANIFEST)
    try {
      load_cad(path, options, silent_log());
      FAIL() << name << " should be rejected";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ExitCode::input);
      EXPECT_NE(std::string(e.what()).find("free edges"), std::string::npos) << e.what();
      std::cout << "[cad-real] " << name << ": rejected (" << clock.seconds() << " s): " << e.what() << "\n";
    }
    return;
  }
  const CadModel m = load_cad(path, options, silent_log());
  EXPECT_GE(m.info.solids, 1);
  EXPECT_GT(m.info.volume, 0);
  EXPECT_EQ(m.info.free_edges, 0);
  EXPECT_GT(m.info.min_edge_length, 0);
  const double load_seconds = clock.seconds();
  // t106 is sewn; the normal of 1 of its 8 faces is not confirmed: its samples on face 6, a side
  // wall 20 mm high, lie within the 1.6 mm tolerance that sewing gave to the wall's top edge, and
  // the solid classifier answers ON at every probe (none is reversed).
  const bool t106 = name == "bad_t106_blade_surfaces.step";
  if (t106) {
    EXPECT_TRUE(m.info.sewn);
    EXPECT_LE(m.info.sew_tolerance, 1.01 * options.max_sew_tolerance_rel * m.info.bbox_diagonal);
  }
  check_queries(m, name, t106 ? 7.0 / 8 : 0.9);
  check_points_on_edges(m, name);
  check_uv_rays_through_wire_gaps(m, name);
  check_uv_grid_matches_all_segments(m, name);
  std::cout << "[cad-real] " << name << ": " << m.info.solids << " solids, " << m.info.faces << " faces, units "
            << m.info.units << (m.info.sewn ? ", sewn" : "") << ", volume " << m.info.volume << ", load "
            << load_seconds << " s, queries " << clock.seconds() - load_seconds << " s\n";
}

INSTANTIATE_TEST_SUITE_P(Corpus, CadReal, ::testing::ValuesIn(corpus_files()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string s = info.param.empty() ? "none" : info.param;
                           for (char& c : s)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return s;
                         });

}  // namespace
