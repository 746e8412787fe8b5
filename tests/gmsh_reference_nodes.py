"""Gmsh's reference node coordinates of one element type, for test_bezier_order_p: prints one line
"<order> x y z ..." with every node's reference coordinates (dim of them per node) times the order,
rounded to integers (the equispaced lattice). Run with Debian's /usr/bin/python3 (python3-gmsh)."""
import sys

import gmsh

gmsh.initialize()
gmsh.option.setNumber("General.Terminal", 0)
_, dim, order, count, coords, _ = gmsh.model.mesh.getElementProperties(int(sys.argv[1]))
gmsh.finalize()
print(order, dim, count, " ".join(str(int(round(c * order))) for c in coords))
