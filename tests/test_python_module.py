#!/usr/bin/python3
"""The Python module on a cad-sample (run by ctest with PYTHONPATH at build/python):
curvemesh.mesh gives a certified P2 mesh as numpy arrays whose boundary nodes are on the CAD and whose
curved volume (exact quadrature of det J) is closer to the CAD volume than the straight tets'; the
same mesh for threads=1 and 2; to_meshio round-trips through a VTU file that meshio reads back, and
converts the linear (order=1) mesh too; bad input raises curvemesh.Error with the CLI's exit code.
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
