// An OCCT fault while meshing a face, on a worker thread, is an Error of the surface stage.
#include <gtest/gtest.h>

#include "cad/occt_model.h"
#include "curvemesh/core/error.h"
#include "curvemesh/surface/surface.h"
#include "faulty_surface.h"

namespace {

using namespace curvemesh;

TEST(SurfaceFaults, AFaceWhoseSurfaceFaultsFailsTheStageCleanly) {
  auto armed = std::make_shared<std::atomic<bool>>(false);
  TopoDS_Face top;
  CadInfo seed;
  seed.format = "test";
  seed.units = "mm";
  CadOptions co;
  co.fuse_solids = false;
  const CadModel model = make_cad_model(faulty::box_with_faulty_top(armed, &top), seed, co);
  SurfaceOptions o;
  o.size = 0.2;
  for (int threads : {1, 2}) {
    o.threads = threads;
    armed->store(false);
    EXPECT_GT(mesh_surface(model, o, silent_log()).triangles.rows(), 0);
    armed->store(true);
    try {
      mesh_surface(model, o, silent_log());
      ADD_FAILURE() << "the faulty face meshed";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ExitCode::meshing);
      EXPECT_NE(std::string(e.what()).find("SIGSEGV"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
