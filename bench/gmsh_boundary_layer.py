#!/usr/bin/python3
"""Gmsh's own boundary layer on a CAD solid that is a prism along one axis (a cylinder or a wing
from wall to wall of a box), for bench/boundary_layer.py. Run with Debian's python (python3-gmsh):

    /usr/bin/python3 bench/gmsh_boundary_layer.py CAD WALL FACES FIRST SPAN_LAYERS SIZE PER_CIRCLE \
        UNIT THREADS OUT_LINEAR OUT_CURVED

Gmsh 4.8's BoundaryLayer field is 2D only, so the layer is made in 2D and extruded: the CAD face
WALL (a box wall the layered faces go through) is copied; its curves shared with the layered FACES
get a 2D BoundaryLayer field (first height FIRST, ratio 1.2, 10 layers' thickness, triangles); the
face is meshed (Mesh.MeshSizeMax SIZE, Mesh.MeshSizeFromCurvature PER_CIRCLE) and extruded across
the box with SPAN_LAYERS layers of tets (no recombination: each prism is split into 3 tets).
OUT_LINEAR is that mesh at order 1; OUT_CURVED (`-`: none, the linear mesh only) the same with Mesh.ElementOrder 2 and
Mesh.HighOrderOptimize 2, timed (printed as `curved_seconds S`), written even when the optimiser
reports an error (printed as `gmsh_error MESSAGE`), as the gmsh command line does. The extruded surfaces get the
physical tag of the layered CAD face they match (by bounding box), the others 1000 + their tag, the
volume tag 1.
"""
import sys
import time

import gmsh

LAYERS, RATIO = 10, 1.2


def close(a, b, tol):
    return max(abs(x - y) for x, y in zip(a, b)) < tol


def build(cad, wall, faces, first, span_layers, size, per_circle, unit):
    gmsh.model.add("layer")
    gmsh.option.setString("Geometry.OCCTargetUnit", unit)
    shapes = gmsh.model.occ.importShapes(cad)
    gmsh.model.occ.synchronize()
    solid = gmsh.model.getBoundingBox(3, [t for d, t in shapes if d == 3][0])
    tol = 1e-6 * max(solid[3] - solid[0], solid[4] - solid[1], solid[5] - solid[2])
    layered_curves = {c for f in faces for _, c in gmsh.model.getBoundary([(2, f)], oriented=False)}
    curve_boxes = [gmsh.model.getBoundingBox(1, c) for _, c in gmsh.model.getBoundary([(2, wall)], oriented=False)
                   if c in layered_curves]
    face_boxes = {f: gmsh.model.getBoundingBox(2, f) for f in faces}
    box = gmsh.model.getBoundingBox(2, wall)
    axis = [i for i in range(3) if box[i + 3] - box[i] < tol][0]
    span = (solid[axis + 3] - solid[axis]) * (1 if abs(box[axis] - solid[axis]) < tol else -1)
    copy = gmsh.model.occ.copy([(2, wall)])
    gmsh.model.occ.remove(shapes, recursive=True)
    gmsh.model.occ.synchronize()
    curves = [c for _, c in gmsh.model.getBoundary(copy, oriented=False)
              if any(close(gmsh.model.getBoundingBox(1, c), b, tol) for b in curve_boxes)]
    field = gmsh.model.mesh.field.add("BoundaryLayer")
    gmsh.model.mesh.field.setNumbers(field, "CurvesList", curves)
    gmsh.model.mesh.field.setNumber(field, "Size", first)
    gmsh.model.mesh.field.setNumber(field, "Ratio", RATIO)
    gmsh.model.mesh.field.setNumber(field, "Thickness", first * (RATIO ** LAYERS - 1) / (RATIO - 1) * 1.0001)
    gmsh.model.mesh.field.setNumber(field, "SizeFar", size)
    gmsh.model.mesh.field.setNumber(field, "Quads", 0)
    gmsh.model.mesh.field.setAsBoundaryLayer(field)
    gmsh.option.setNumber("Mesh.MeshSizeMax", size)
    gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", per_circle)
    d = [0.0, 0.0, 0.0]
    d[axis] = span
    gmsh.model.occ.extrude(copy, d[0], d[1], d[2], numElements=[span_layers], recombine=False)
    gmsh.model.occ.synchronize()
    for _, s in gmsh.model.getEntities(2):
        b = gmsh.model.getBoundingBox(2, s)
        match = [f for f, fb in face_boxes.items() if close(b, fb, tol)]
        # Other surfaces get tags above the CAD's faces (Gmsh saves only the physical groups).
        gmsh.model.addPhysicalGroup(2, [s], match[0] if match else 1000 + s)
    gmsh.model.addPhysicalGroup(3, [t for _, t in gmsh.model.getEntities(3)], 1)


def main():
    cad, wall, faces, first, span_layers, size, per_circle, unit, threads, out1, out2 = sys.argv[1:12]
    gmsh.initialize(["", "-nopopup"])
    gmsh.option.setNumber("General.Terminal", 1)
    gmsh.option.setNumber("General.NumThreads", int(threads))
    args = (cad, int(wall), [int(f) for f in faces.split(",")], float(first), int(span_layers), float(size),
            float(per_circle), unit)
    build(*args)
    gmsh.model.mesh.generate(3)
    gmsh.write(out1)
    if out2 == "-":
        gmsh.finalize()
        return
    gmsh.clear()
    build(*args)
    gmsh.option.setNumber("Mesh.ElementOrder", 2)
    gmsh.option.setNumber("Mesh.HighOrderOptimize", 2)
    start = time.perf_counter()
    try:
        gmsh.model.mesh.generate(3)
    except Exception as error:  # the API raises where the gmsh CLI logs the error and writes the mesh
        print("gmsh_error %s" % error)
    print("curved_seconds %.3f" % (time.perf_counter() - start))
    gmsh.write(out2)
    gmsh.finalize()


if __name__ == "__main__":
    main()
