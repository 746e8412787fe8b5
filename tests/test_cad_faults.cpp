// OCCT faults during the queries become errors on the thread that faulted (src/cad/faults.h).
#include <gtest/gtest.h>

#include <thread>

#include "cad/occt_model.h"
#include "curvemesh/core/error.h"
#include "curvemesh/core/parallel.h"
#include "faulty_surface.h"

namespace {

using namespace curvemesh;

struct FaultyModel {
  std::shared_ptr<std::atomic<bool>> armed = std::make_shared<std::atomic<bool>>(false);
  CadModel model;
  int top = 0;
  FaultyModel() {
    TopoDS_Face face;
    const TopoDS_Shape box = faulty::box_with_faulty_top(armed, &face);
    CadInfo seed;
    seed.format = "test";
    seed.units = "mm";
    CadOptions options;
    options.fuse_solids = false;
    model = make_cad_model(box, seed, options);
    top = model.occt->faces.FindIndex(face);
  }
};

// The query's message, or "" when it returned.
std::string query_error(const CadModel& model, int face) {
  try {
    project_to_face(model, face, Eigen::Vector3d(0.5, 0.5, 1.2));
    face_point(model, face, Eigen::Vector2d(0.5, 0.5));
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::meshing);
    return e.what();
  }
  return "";
}

TEST(CadFaults, AQueryThatFaultsOnAWorkerThreadThrowsThere) {
  FaultyModel f;
  ASSERT_GT(f.top, 0);
  EXPECT_EQ(query_error(f.model, f.top), "");  // not armed: plain plane
  f.armed->store(true);
  std::string on_thread;
  std::thread worker([&] { on_thread = query_error(f.model, f.top); });
  worker.join();
  EXPECT_NE(on_thread.find("SIGSEGV"), std::string::npos) << on_thread;
  // The other faces still answer, and the faulty one again (its lock, if any, was released).
  EXPECT_EQ(query_error(f.model, f.top == 1 ? 2 : 1), "");
  EXPECT_NE(query_error(f.model, f.top).find("SIGSEGV"), std::string::npos);
}

TEST(CadFaults, FaultsOnEveryThreadOfAParallelLoopBecomeErrors) {
  FaultyModel f;
  f.armed->store(true);
  std::atomic<int> errors{0};
  parallel_for(64, 2, [&](long long begin, long long end) {
    for (long long i = begin; i < end; ++i)
      if (query_error(f.model, f.top).find("SIGSEGV") != std::string::npos) ++errors;
  }, 1);
  EXPECT_EQ(errors.load(), 64);
}

TEST(CadFaultsDeathTest, AFaultOutsideAnyGuardStillEndsByItsSignal) {
  // OSD's own handler would exit(1) with "*** Abort ***": the filter leaves it to the default.
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  FaultyModel f;
  f.armed->store(true);
  TopLoc_Location where;
  const Handle(Geom_Surface) surface = BRep_Tool::Surface(TopoDS::Face(f.model.occt->faces(f.top)), where);
  EXPECT_EXIT(std::thread([&] { surface->Value(0.5, 0.5); }).join(), testing::KilledBySignal(SIGSEGV), "");
}

}  // namespace
