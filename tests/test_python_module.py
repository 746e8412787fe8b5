#!/usr/bin/python3
"""The Python module on a cad-sample (run by ctest with PYTHONPATH at build/python):
curvemesh.mesh gives a certified P2 mesh as numpy arrays whose boundary nodes are on the CAD and whose
curved volume (exact quadrature of det J) is closer to the CAD volume than the straight tets'; the
same mesh for threads=1 and 2; to_meshio round-trips through a VTU file that meshio reads back, and
converts the linear (order=1) mesh too; boundary layers (bl_*) and a Gmsh-made linear mesh (mesh=)
come back with their named groups; bad input raises curvemesh.Error with the CLI's exit code.
    test_python_module.py SAMPLE.step
"""
import os
import sys
import tempfile

import numpy as np

import curvemesh

# Degree-3 exact rule on the reference tet (barycentric points, weights summing to 1).
_POINTS = [np.full(4, 0.25)] + [np.array(p) for p in
                                 ([0.5, 1 / 6, 1 / 6, 1 / 6], [1 / 6, 0.5, 1 / 6, 1 / 6],
                                  [1 / 6, 1 / 6, 0.5, 1 / 6], [1 / 6, 1 / 6, 1 / 6, 0.5])]
_WEIGHTS = [-0.8] + [0.45] * 4
_EDGES = [(0, 1), (1, 2), (2, 0), (3, 0), (3, 2), (3, 1)]  # Gmsh's mid-nodes 4..9


def curved_volume(nodes, tets):
    """Sum over the P2 tets of the integral of det J (det J is cubic: the rule is exact)."""
    x = nodes[tets]  # (T, 10, 3)
    total = 0.0
    for lam, w in zip(_POINTS, _WEIGHTS):
        # d x / d lambda_j, the 4 barycentrics taken independent
        d = np.stack([(4 * lam[j] - 1) * x[:, j] for j in range(4)], axis=1)
        for k, (a, b) in enumerate(_EDGES):
            d[:, a] += 4 * lam[b] * x[:, 4 + k]
            d[:, b] += 4 * lam[a] * x[:, 4 + k]
        jac = np.stack([d[:, j] - d[:, 0] for j in (1, 2, 3)], axis=2)  # (T, 3, 3)
        total += w * np.linalg.det(jac).sum()
    return total / 6


def straight_volume(nodes, tets):
    x = nodes[tets[:, :4]]
    return np.linalg.det(np.stack([x[:, j] - x[:, 0] for j in (1, 2, 3)], axis=2)).sum() / 6


def main():
    sample = sys.argv[1]
    r = curvemesh.mesh(sample, threads=2)
    nodes, tets, report = r["nodes"], r["tets"], r["report"]
    assert r["order"] == 2 and nodes.shape[1] == 3 and tets.shape[1] == 10, (nodes.shape, tets.shape)
    assert tets.min() >= 0 and tets.max() < len(nodes)
    q = report["quality"]
    assert q["certified_valid"] == len(tets) and q["certified_invalid"] == 0 and q["undecided"] == 0, q
    diagonal = report["cad"]["bbox_diagonal"]
    assert report["geometry"]["max_boundary_node_distance_rel"] <= 1e-9, report["geometry"]
    assert set(np.unique(r["node_dim"])) <= {0, 1, 2, 3}
    cad_volume = report["cad"]["volume"]
    curved, straight = curved_volume(nodes, tets), straight_volume(nodes, tets)
    print("python: %d tets, min S_J %.3f, volume curved %.6g straight %.6g CAD %.6g" %
          (len(tets), q["min_scaled_jacobian"], curved, straight, cad_volume))
    assert abs(curved - cad_volume) < abs(straight - cad_volume), (curved, straight, cad_volume)
    assert abs(curved - cad_volume) < 1e-3 * cad_volume

    one = curvemesh.mesh(sample, threads=1)
    assert np.array_equal(one["nodes"], nodes) and np.array_equal(one["tets"], tets), "threads changed the mesh"

    import meshio
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "part.vtu")
        curvemesh.to_meshio(r).write(path)
        back = meshio.read(path)
        tet10 = [c.data for c in back.cells if c.type == "tetra10"]
        assert len(tet10) == 1 and len(tet10[0]) == len(tets), [c.type for c in back.cells]
        assert np.allclose(back.points, nodes)
        # meshio's (VTK's) order back to Gmsh's: the same elements
        assert np.array_equal(tet10[0][:, [0, 1, 2, 3, 4, 5, 6, 7, 9, 8]], tets)

    linear = curvemesh.mesh(sample, order=1)
    assert linear["order"] == 1 and linear["tets"].shape[1] == 4
    assert [c.type for c in curvemesh.to_meshio(linear).cells] == ["tetra", "triangle"]

    # Boundary layers, as the CLI's --bl-*: the layer's tets are their own named group.
    layered = curvemesh.mesh(sample, threads=2, bl_faces="all", bl_layers=3, bl_thickness=0.5)
    bl = layered["report"]["boundary_layer"]
    group = bl["volume_group"]
    assert layered["region_names"] == {group: "boundary_layer"}, layered["region_names"]
    assert np.count_nonzero(layered["tet_region"] == group) == bl["layer_tetrahedra"] > 0, bl
    assert layered["report"]["quality"]["certified_invalid"] == 0
    assert layered["report"]["geometry"]["max_boundary_node_distance_rel"] <= 1e-9

    # A linear mesh made by Gmsh (mesh=, as --mesh): curved on the CAD, its physical names kept.
    import gmsh
    with tempfile.TemporaryDirectory() as tmp:
        linear_msh = os.path.join(tmp, "linear.msh")
        gmsh.initialize(["gmsh", "-nt", "1"])
        try:
            gmsh.option.setNumber("General.Terminal", 0)
            gmsh.open(sample)
            gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 16)  # fine enough to curve onto the CAD
            gmsh.model.addPhysicalGroup(3, [t for _, t in gmsh.model.getEntities(3)], 7)
            gmsh.model.setPhysicalName(3, 7, "ring")
            gmsh.model.addPhysicalGroup(2, [t for _, t in gmsh.model.getEntities(2)], 8)
            gmsh.model.setPhysicalName(2, 8, "skin")
            gmsh.model.mesh.generate(3)
            gmsh_tets = len(gmsh.model.mesh.getElementsByType(4)[0])
            gmsh.write(linear_msh)
        finally:
            gmsh.finalize()
        curved = curvemesh.mesh(sample, mesh=linear_msh, threads=2)
    assert len(curved["tets"]) == gmsh_tets, (len(curved["tets"]), gmsh_tets)
    assert curved["region_names"] == {7: "ring"} and set(np.unique(curved["tet_region"])) == {7}, curved["region_names"]
    assert curved["face_names"] == {8: "skin"} and set(np.unique(curved["boundary_face"])) == {8}
    assert curved["report"]["quality"]["certified_invalid"] == 0
    assert curved["report"]["geometry"]["max_boundary_node_distance_rel"] <= 1e-9
    print("python: boundary layer %d tets; Gmsh's %d tets curved, groups %s / %s" %
          (bl["layer_tetrahedra"], gmsh_tets, curved["region_names"], curved["face_names"]))

    try:
        curvemesh.mesh(os.path.join(tmp, "missing.step"))
    except curvemesh.Error as e:
        assert e.exit_code == 3 and e.stage == "cad", (e.exit_code, e.stage, str(e))
        assert "missing.step" in str(e)
    else:
        raise AssertionError("a missing file did not raise curvemesh.Error")
    print("python: ok")


if __name__ == "__main__":
    main()
