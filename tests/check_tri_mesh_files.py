#!/usr/bin/python3
"""Reads curvemesh's curved triangle meshes back with Gmsh's Python API (python3-gmsh) and meshio.
usage: check_tri_mesh_files.py REPORT.json STEM   (STEM.msh, STEM_22.msh, STEM_bin.msh, STEM_22_bin.msh
(binary MSH), STEM.vtu, STEM.mesh exist)
Checks that every reader finds the report's 6-node triangles (and, in the MSH files, its 3-node
lines on the CAD edges) at the same coordinates as the MSH 4.1 file's nodes, and with a 2D boundary
layer that Gmsh finds its physical group "boundary_layer" with the report's layer triangles in
both MSH versions. Exit 77 when a reader is not installed."""
import json
import sys

try:
    import gmsh
    import meshio
    import numpy as np
except ImportError as e:
    print("skipped:", e)
    sys.exit(77)

report = json.load(open(sys.argv[1]))
stem = sys.argv[2]
triangles, lines = report["mesh"]["triangles"], report["mesh"]["lines"]
failures = []


def expect(ok, what):
    if not ok:
        failures.append(what)


def gmsh_read(path):
    """Gmsh's elements by type, as node coordinates (#elements x nodes x 3)."""
    gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.open(path)
    tags, coords, _ = gmsh.model.mesh.getNodes()
    where = dict(zip(tags, np.asarray(coords).reshape(-1, 3)))
    out = {}
    for etype in (8, 9):
        _, nodes = gmsh.model.mesh.getElementsByType(etype)
        per = 3 if etype == 8 else 6
        out[etype] = np.array([where[n] for n in nodes]).reshape(-1, per, 3) if len(nodes) else np.zeros((0, per, 3))
    groups = gmsh.model.getPhysicalGroups()
    gmsh.finalize()
    return out, groups


reference, groups = gmsh_read(stem + ".msh")
expect(len(reference[9]) == triangles, f"gmsh: {len(reference[9])} triangles in {stem}.msh, report {triangles}")
expect(len(reference[8]) == lines, f"gmsh: {len(reference[8])} lines in {stem}.msh, report {lines}")
expect(any(d == 2 for d, _ in groups) and (lines == 0 or any(d == 1 for d, _ in groups)),
       f"gmsh: physical groups {groups}")


def same_elements(a, b):
    """The same elements, in any order, with the same nodes in the same local order."""
    if a.shape != b.shape:
        return False
    key = lambda e: tuple(np.round(e.reshape(-1), 9))
    return sorted(map(key, a)) == sorted(map(key, b))


def layer_triangles(path):
    """Triangles in Gmsh's physical group named boundary_layer (dim 2) of `path`, None without it."""
    gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.open(path)
    count = None
    for dim, tag in gmsh.model.getPhysicalGroups(2):
        if gmsh.model.getPhysicalName(dim, tag) != "boundary_layer":
            continue
        count = 0
        for entity in gmsh.model.getEntitiesForPhysicalGroup(dim, tag):
            types, elements, _ = gmsh.model.mesh.getElements(dim, entity)
            count += sum(len(e) for t, e in zip(types, elements) if t == 9)
    gmsh.finalize()
    return count


if "boundary_layer" in report:
    for path in (stem + ".msh", stem + "_22.msh", stem + "_bin.msh", stem + "_22_bin.msh"):
        found = layer_triangles(path)
        expect(found == report["boundary_layer"]["layer_triangles"],
               f"gmsh: group boundary_layer of {path} has {found} triangles, report {report['boundary_layer']['layer_triangles']}")

for path in (stem + "_22.msh", stem + "_bin.msh", stem + "_22_bin.msh", stem + ".mesh"):
    other, _ = gmsh_read(path)
    expect(same_elements(other[9], reference[9]), f"gmsh: the triangles of {path} differ from {stem}.msh's")
    if path.endswith(".msh"):
        expect(same_elements(other[8], reference[8]), f"gmsh: the lines of {path} differ from {stem}.msh's")

for path in (stem + ".msh", stem + "_22.msh", stem + "_bin.msh", stem + "_22_bin.msh", stem + ".vtu"):
    m = meshio.read(path)
    tri6 = [c.data for c in m.cells if c.type == "triangle6"]
    data = np.concatenate(tri6) if tri6 else np.zeros((0, 6), int)
    expect(len(data) == triangles, f"meshio: {len(data)} triangle6 in {path}, report {triangles}")
    expect(same_elements(m.points[data], reference[9]), f"meshio: the triangles of {path} differ from {stem}.msh's")

for f in failures:
    print("FAIL:", f)
sys.exit(1 if failures else 0)
