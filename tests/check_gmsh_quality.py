"""Gmsh's own verdict on a mesh file, for test_check_gmsh: runs Plugin(AnalyseMeshQuality) with
JacobianDeterminant=1 and prints one JSON line {"tets": N, "negative": [positions]} where positions
are 0-based indices of the tets in increasing element-tag order (the order read_msh uses) whose
min J <= 0. The plugin's view holds minJ/maxJ per element: <= 0 means det J changes sign; > 1
means both are negative (the whole element is inverted).
Run with Debian's /usr/bin/python3 (python3-gmsh)."""
import json
import sys

import gmsh

gmsh.initialize()
gmsh.option.setNumber("General.Terminal", 0)
gmsh.option.setNumber("General.NumThreads", 1)
gmsh.open(sys.argv[1])
tags = []
for element_type in (4, 11, 29, 30):
    found, _ = gmsh.model.mesh.getElementsByType(element_type)
    tags.extend(int(t) for t in found)
tags.sort()
position = {t: i for i, t in enumerate(tags)}
gmsh.plugin.setNumber("AnalyseMeshQuality", "JacobianDeterminant", 1)
gmsh.plugin.setNumber("AnalyseMeshQuality", "IGEMeasure", 0)
gmsh.plugin.setNumber("AnalyseMeshQuality", "ICNMeasure", 0)
gmsh.plugin.setNumber("AnalyseMeshQuality", "HidingThreshold", 99)
gmsh.plugin.setNumber("AnalyseMeshQuality", "CreateView", 1)
gmsh.plugin.setNumber("AnalyseMeshQuality", "Recompute", 1)
gmsh.plugin.setNumber("AnalyseMeshQuality", "DimensionOfElements", 3)
gmsh.plugin.run("AnalyseMeshQuality")
negative = []
for view in gmsh.view.getTags():
    name = gmsh.option.getString("View[%d].Name" % gmsh.view.getIndex(view))
    if not name.startswith("minJ/maxJ"):
        continue
    _, elements, data, _, _ = gmsh.view.getModelData(view, 0)
    for tag, value in zip(elements, data):
        if int(tag) in position and (value[0] <= 0 or value[0] > 1 + 1e-9):
            negative.append(position[int(tag)])
gmsh.finalize()
print(json.dumps({"tets": len(tags), "negative": sorted(negative)}))
