"""curvemesh: CAD (STEP/IGES) -> certified curved quadratic tetrahedral mesh whose boundary is on the CAD.

    import curvemesh
    r = curvemesh.mesh("part.step", size=5.0)      # dict of numpy arrays + "report"
    m = curvemesh.to_meshio(r)                     # meshio.Mesh (tetra10 + triangle6, groups as cell data)
    m.write("part.vtu")

The mesh is in the CAD file's unit (r["report"]["units"]). Node order: Gmsh's (corners 0..3, then the
mid-nodes of edges (0,1) (1,2) (2,0) (3,0) (3,2) (3,1)); meshio's tetra10 uses VTK's order, which
swaps the last two mid-nodes, and to_meshio does that.
"""
from ._curvemesh import Error, mesh  # noqa: F401

__all__ = ["Error", "mesh", "to_meshio"]

# Gmsh -> VTK (meshio) mid-node order for 10-node tets: VTK's edges 8, 9 are (1,3), (2,3).
_TET10_GMSH_TO_VTK = [0, 1, 2, 3, 4, 5, 6, 7, 9, 8]


def to_meshio(result):
    """A meshio.Mesh of a curvemesh.mesh() result: tetra10 (or tetra) cells with cell data
    "solid" (CAD solid id) and, when partitioned, "partition", and triangle6 (or triangle) boundary
    cells with "cad_face"."""
    import meshio
    import numpy as np

    if result["order"] > 2:  # meshio's tetra20/tetra35 node orders are not checked against Gmsh's here
        raise ValueError("to_meshio takes orders 1 and 2; write order %d with the CLI (.msh, .vtu, .mesh)"
                         % result["order"])
    if result["order"] == 2:
        tets = np.asarray(result["tets"])[:, _TET10_GMSH_TO_VTK]
        cells = [("tetra10", tets), ("triangle6", np.asarray(result["boundary_triangles"]))]
    else:
        cells = [("tetra", np.asarray(result["tets"])), ("triangle", np.asarray(result["boundary_triangles"]))]
    cell_data = {"solid": [np.asarray(result["tet_region"]), np.zeros(len(cells[1][1]), dtype=int)],
                 "cad_face": [np.zeros(len(cells[0][1]), dtype=int), np.asarray(result["boundary_face"])]}
    if "tet_partition" in result:  # mesh(..., partitions=N): triangles get 0 (not assigned)
        cell_data["partition"] = [np.asarray(result["tet_partition"]), np.zeros(len(cells[1][1]), dtype=int)]
    return meshio.Mesh(np.asarray(result["nodes"]), cells, cell_data=cell_data)
