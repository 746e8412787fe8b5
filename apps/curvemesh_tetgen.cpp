// curvemesh-tetgen: the helper process in which the volume stage runs TetGen 1.5
// (src/volume/tetgen_process.cpp starts it with posix_spawn: fork() of the multi-threaded
// curvemesh would allow the child only async-signal-safe calls). Not meant to be run by hand.
// Reads the PLC from stdin, writes the result to fd 3 (src/volume/tetgen_protocol.h); TetGen's
// printing goes to stdout, unbuffered, so that its last words survive a crash.
#include <cstdio>
#include <new>
#include <string>
#include <vector>

#define TETLIBRARY
#include <tetgen.h>

#include "volume/tetgen_protocol.h"

namespace tp = curvemesh::tetgen_protocol;

namespace {

bool read_input(tetgenio& in, tp::InputHeader& h, std::string& switches) {
  off_t at = 0;
  const tp::InputHeader expect;
  if (!tp::read_all(0, &h, sizeof h, at) || h.magic != expect.magic || h.points < 0 || h.triangles < 0 ||
      h.switches_length < 0 || h.points > (1LL << 30) || h.triangles > (1LL << 30) || h.switches_length > 4096)
    return false;
  switches.assign(static_cast<size_t>(h.switches_length), '\0');
  std::vector<int> tris(3 * h.triangles);
  in.firstnumber = 0;
  in.numberofpoints = static_cast<int>(h.points);
  in.pointlist = new REAL[3 * h.points];
  if ((h.switches_length > 0 && !tp::read_all(0, &switches[0], switches.size(), at)) ||
      !tp::read_all(0, in.pointlist, sizeof(REAL) * 3 * h.points, at) ||
      !tp::read_all(0, tris.data(), sizeof(int) * tris.size(), at))
    return false;
  for (int v : tris)
    if (v < 0 || v >= h.points) return false;
  in.numberoffacets = static_cast<int>(h.triangles);
  in.facetlist = new tetgenio::facet[in.numberoffacets];
  in.facetmarkerlist = new int[in.numberoffacets];
  for (int t = 0; t < in.numberoffacets; ++t) {
    tetgenio::facet& f = in.facetlist[t];
    f.numberofholes = 0;
    f.holelist = nullptr;
    f.numberofpolygons = 1;
    f.polygonlist = new tetgenio::polygon[1];
    f.polygonlist[0].numberofvertices = 3;
    f.polygonlist[0].vertexlist = new int[3];
    for (int j = 0; j < 3; ++j) f.polygonlist[0].vertexlist[j] = tris[3 * t + j];
    in.facetmarkerlist[t] = t + 1;  // distinct markers: TetGen never merges two triangles
  }
  return true;
}

bool write_result(const tp::ResultHeader& h, const tetgenio& out) {
  if (!tp::write_all(tp::kResultFd, &h, sizeof h)) return false;
  if (h.status != 0) return true;
  const int na = out.numberoftetrahedronattributes;
  std::vector<double> attr(h.tets);
  for (std::int64_t t = 0; t < h.tets; ++t) attr[t] = out.tetrahedronattributelist[na * t];
  return tp::write_all(tp::kResultFd, out.pointlist, sizeof(REAL) * 3 * h.points) &&
         tp::write_all(tp::kResultFd, out.tetrahedronlist, sizeof(int) * 4 * h.tets) &&
         tp::write_all(tp::kResultFd, out.neighborlist, sizeof(int) * 4 * h.tets) &&
         tp::write_all(tp::kResultFd, attr.data(), sizeof(double) * attr.size());
}

}  // namespace

int main() {
  std::setvbuf(stdout, nullptr, _IONBF, 0);
  tetgenio in, out;
  tp::InputHeader input;
  std::string switches;
  if (!read_input(in, input, switches)) {
    std::fprintf(stderr, "curvemesh-tetgen: unreadable input (run by curvemesh only)\n");
    return tp::kExitBadInput;
  }
  tp::ResultHeader h;
  try {
    tetgenbehavior b;
    std::vector<char> buf(switches.begin(), switches.end());
    buf.push_back('\0');
    if (!b.parse_commandline(buf.data())) throw 10;
    if (input.max_volume > 0) b.maxvolume = input.max_volume;
    if (input.radius_edge_ratio > 0) b.minratio = input.radius_edge_ratio;
    if (input.min_dihedral_deg > 0) b.mindihedral = input.min_dihedral_deg;
    b.optlevel = static_cast<int>(input.optimisation_level);
    tetrahedralize(&b, &in, &out);
    if (out.numberofcorners != 4 || out.numberoftetrahedronattributes < 1 ||
        (out.numberoftetrahedra > 0 && (!out.tetrahedronlist || !out.neighborlist ||
                                        !out.tetrahedronattributelist)))
      throw 2;
    h.points = out.numberofpoints;
    h.tets = out.numberoftetrahedra;
  } catch (int code) {
    h.status = code == 0 ? tp::kOtherException : code;
  } catch (const std::bad_alloc&) {
    h.status = 1;
  } catch (...) {
    h.status = tp::kOtherException;
  }
  return write_result(h, out) ? 0 : tp::kExitWriteFailed;
}
