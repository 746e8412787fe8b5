// Test fixtures for the volume module: box-shaped surface meshes built by hand (no OCCT).
// Points live on an integer lattice scaled by `scale`; faces are k-by-k grids of quads split in
// two triangles, oriented by the requested normal direction.
#pragma once

#include <array>
#include <map>
#include <tuple>
#include <vector>

#include "curvemesh/core/mesh.h"

namespace curvemesh::test {

class BoxSurfaceBuilder {
 public:
  explicit BoxSurfaceBuilder(double scale) : scale_(scale) {}

  /// Adds face `face_id` lying on plane x[axis] = c (lattice units), covering the lattice
  /// rectangle [u0,u1] x [v0,v1] in the two other axes (cyclic order axis+1, axis+2), one quad
  /// per lattice cell; `normal_sign` (+1/-1) is the direction of the triangle normals along axis.
  /// `offset` shifts every coordinate of this face's points (to build non-merged overlaps).
  void add_face(int axis, int c, int u0, int u1, int v0, int v1, int normal_sign, int face_id,
                double offset = 0) {
    for (int u = u0; u < u1; ++u)
      for (int v = v0; v < v1; ++v) {
        int q[4] = {point(axis, c, u, v, face_id, offset), point(axis, c, u + 1, v, face_id, offset),
                    point(axis, c, u + 1, v + 1, face_id, offset),
                    point(axis, c, u, v + 1, face_id, offset)};
        // (u,v,axis) is right-handed, so q is counter-clockwise around +axis.
        if (normal_sign > 0) {
          tris_.push_back({q[0], q[1], q[2], face_id});
          tris_.push_back({q[0], q[2], q[3], face_id});
        } else {
          tris_.push_back({q[0], q[2], q[1], face_id});
          tris_.push_back({q[0], q[3], q[2], face_id});
        }
      }
  }

  /// The six faces of the lattice box [lo, hi] (k cells per lattice unit already applied by the
  /// caller), normals pointing out of the box if `outward`, into it otherwise. Face ids
  /// first_id .. first_id+5 in the order -x, +x, -y, +y, -z, +z.
  void add_box(const int lo[3], const int hi[3], bool outward, int first_id, double offset = 0) {
    for (int axis = 0; axis < 3; ++axis) {
      const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
      for (int side = 0; side < 2; ++side) {
        const int sign = (side == 0 ? -1 : 1) * (outward ? 1 : -1);
        add_face(axis, side == 0 ? lo[axis] : hi[axis], lo[a1], hi[a1], lo[a2], hi[a2], sign,
                 first_id + 2 * axis + side, offset);
      }
    }
  }

  SurfaceMesh build() const {
    SurfaceMesh s;
    const int nv = static_cast<int>(points_.size());
    s.vertices.resize(nv, 3);
    s.vertex_on.dim = Tags::Constant(nv, 2);
    s.vertex_on.entity.resize(nv);
    s.vertex_on.param = Params::Zero(nv, 2);
    for (int i = 0; i < nv; ++i) {
      for (int j = 0; j < 3; ++j) s.vertices(i, j) = points_[i].x[j];
      s.vertex_on.entity(i) = points_[i].face;
      s.vertex_on.param(i, 0) = 0.5 * i;  // arbitrary, to check it is copied
    }
    s.triangles.resize(tris_.size(), 3);
    s.triangle_face.resize(tris_.size());
    for (size_t t = 0; t < tris_.size(); ++t) {
      for (int j = 0; j < 3; ++j) s.triangles(t, j) = tris_[t][j];
      s.triangle_face(t) = tris_[t][3];
    }
    s.curve_segments.resize(1, 2);
    s.curve_segments << 0, 1;
    s.segment_curve = Tags::Constant(1, 7);
    return s;
  }

 private:
  struct P {
    double x[3];
    int face;
  };
  int point(int axis, int c, int u, int v, int face_id, double offset) {
    int ijk[3];
    ijk[axis] = c;
    ijk[(axis + 1) % 3] = u;
    ijk[(axis + 2) % 3] = v;
    auto key = std::make_tuple(ijk[0], ijk[1], ijk[2], offset);
    auto it = index_.find(key);
    if (it != index_.end()) return it->second;
    P p{{ijk[0] * scale_ + offset, ijk[1] * scale_ + offset, ijk[2] * scale_ + offset}, face_id};
    points_.push_back(p);
    return index_[key] = static_cast<int>(points_.size()) - 1;
  }

  double scale_;
  std::vector<P> points_;
  std::vector<std::array<int, 4>> tris_;
  std::map<std::tuple<int, int, int, double>, int> index_;
};

/// Unit cube [0,1]^3 with each face a k-by-k grid; one solid, face ids 1..6.
inline SurfaceMesh unit_cube(int k) {
  BoxSurfaceBuilder b(1.0 / k);
  const int lo[3] = {0, 0, 0}, hi[3] = {k, k, k};
  b.add_box(lo, hi, true, 1);
  return b.build();
}

}  // namespace curvemesh::test
