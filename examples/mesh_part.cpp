// mesh_part: uses the curvemesh library to load a CAD file, mesh it, curve the mesh onto the CAD,
// certify it and write it; then reads the file back and certifies it again.
//   mesh_part part.step part.msh [size]
// Exit codes, curvemesh's (curvemesh/core/error.h): 0 certified mesh written, 2 usage, 3 input,
// 4 meshing, 5 curving failed or not certified.
#include <cstdio>
#include <cstdlib>
#include <string>

#include <curvemesh/core/error.h>
#include <curvemesh/io/msh.h>
#include <curvemesh/io/write_mesh.h>
#include <curvemesh/pipeline/pipeline.h>
#include <curvemesh/quality/certify.h>

namespace cm = curvemesh;

int main(int argc, char** argv) {
  if (argc < 3 || argc > 4) {
    std::fprintf(stderr, "usage: mesh_part part.step part.msh [size]\n");
    return static_cast<int>(cm::ExitCode::usage);
  }
  cm::PipelineOptions options;
  options.input = argv[1];
  if (argc == 4) options.size = std::atof(argv[3]);
#ifdef CURVEMESH_TETGEN
  options.volume.tetgen_helper = CURVEMESH_TETGEN;
#endif
  const std::string output = argv[2];
  cm::Log log;  // progress of each stage on stderr
  try {
    // cad -> surface -> volume -> curving -> optimize -> quality; throws unless the curved mesh is
    // certified valid.
    const cm::PipelineResult result = cm::run_pipeline(options, log);
    cm::io::write_mesh(output, result.curving->mesh);

    const cm::io::MshReadResult back = cm::io::read_msh(output);
    const cm::Tets10 tets = back.mesh.tets;
    const cm::CertificationResult check = cm::certify(back.mesh.nodes, tets);
    std::printf("%s: %ld curved tets, read back: %d certified valid, %d invalid, %d undecided; "
                "min scaled Jacobian %.3f; boundary nodes at most %.2g from the CAD\n",
                output.c_str(), static_cast<long>(tets.rows()), check.valid, check.invalid, check.undecided,
                result.quality->min_scaled_jacobian, result.fidelity->max_node_distance);
    return check.valid == tets.rows() ? 0 : static_cast<int>(cm::ExitCode::curving);
  } catch (const cm::Error& e) {
    std::fprintf(stderr, "mesh_part: error [%s]: %s\n", cm::stage_name(e.stage()), e.what());
    return static_cast<int>(e.code());
  }
}
