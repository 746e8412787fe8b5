#!/usr/bin/python3
"""Does curving keep the boundary layer? (issue 13, item 3). Run with Debian's python (python3-gmsh):

    /usr/bin/python3 bench/boundary_layer.py [--cases cylinder wing] [--threads 2]
        [--out bench/RESULTS-boundary-layer.md] [--curvemesh BIN] [--check BIN] [--keep-gmsh]

For each geometry (the cylinder of cad-samples/cylinder_in_box.step, the wing of the corpus's
naca0012_wing_in_box.stp; 10 layers, growth 1.2, the README's certified settings):
  1. curvemesh --order 1 (the straight layered mesh), --order 2 (elastic curving, then the
     optimiser), --order 2 --optimize off and --order 2 --curve boundary-only, each timed as a
     whole process;
  2. the columns are found in the MSH files: the wall nodes are the nodes of the layered CAD faces'
     triangles; from each, the column follows the shortest edge of the `boundary_layer` group's tets
     that leaves the wall (then the previous node), layer by layer (the layers' aspect ratio is
     >= 100: a column edge is about 100x shorter than any other edge there);
  3. per column and layer index: the angle between the column's edge and the CAD normal at the
     wall node (Gmsh's OpenCASCADE normal at the node's parameters on its CAD face; on a CAD edge,
     the normals of its layered faces summed, in the plane of the other faces: edge_references), and the
     layer's thickness (edge length); for the curved mesh, the P2 edge's arc length (5-point Gauss)
     and the largest angle of its tangent (at its two ends: the tangent of a quadratic edge turns in
     one plane), and for layer 1 the tangent at the wall; the thickness ratio curved / straight;
     columns whose wall node is on a CAD edge (on triangles of two CAD faces) are reported apart;
  4. boundary-only curving writes no mesh (exit 5): the same curving is rebuilt here from the
     straight mesh (each boundary edge takes the curved mesh's mid-node, every other mid-node stays
     at its chord's middle; no optimiser), certified by curvemesh-check, and its invalid tets are
     placed by layer index (a tet with a negative det J at one of 35 sample points: a subset of the
     certified-invalid ones, whose count is given beside it);
  5. Gmsh: Gmsh 4.8's BoundaryLayer field is 2D only (`SurfacesList` is an unknown option), so
     bench/gmsh_boundary_layer.py puts the 2D field on the box wall's section and extrudes it
     across the box in tets (both solids are prisms from wall to wall), Mesh.ElementOrder 2 and
     Mesh.HighOrderOptimize 2 with the same threads; that mesh is certified by curvemesh-check and
     measured as in 3 against Gmsh's own order-1 mesh;
  6. curvemesh --mesh on Gmsh's order-1 layered mesh (our curving of Gmsh's layer), same threads,
     measured as in 5 (with --allow-partial when curving holds boundary nodes back: labelled so);
  7. a side-by-side table per case: validity, min S_J, boundary on the CAD, layer 1's column angle,
     thickness change, time.
Writes --out and the same name with .json; the cases not in --cases keep their rows from that .json.
Takes about 3 minutes for curvemesh on 2 cores, plus Gmsh's (2.5 to 10 minutes per case).
"""
import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_common import (CORPUS, REPO, certify, default_binary, last_line, machine_info,  # noqa: E402
                          machine_markdown, read_json, run_timed, write_results)

import gmsh  # noqa: E402

LAYERS, GROWTH = 10, 1.2
CASES = {
    "cylinder": {"cad": os.path.join(REPO, "cad-samples", "cylinder_in_box.step"), "faces": [7],
                 "options": ["--bl-first", "0.012", "--segments-per-circle", "16"],
                 "gmsh": {"wall": 5, "span_layers": 10}},
    "wing": {"cad": os.path.join(CORPUS, "naca0012_wing_in_box.stp"), "faces": [6, 7, 8],
             "options": ["--bl-first", "0.00004", "--segments-per-circle", "32"],
             "gmsh": {"wall": 5, "span_layers": 8}},
}
TET_EDGES = [(0, 1), (1, 2), (2, 0), (3, 0), (3, 2), (3, 1)]  # Gmsh's 10-node tet: nodes 4..9


def parse_args():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--cases", nargs="*", default=list(CASES), choices=list(CASES))
    p.add_argument("--threads", type=int, default=os.cpu_count() or 1)
    p.add_argument("--out", default=os.path.join("bench", "RESULTS-boundary-layer.md"))
    p.add_argument("--curvemesh", default=default_binary("curvemesh"))
    p.add_argument("--check", default=default_binary("curvemesh-check"))
    p.add_argument("--timeout", type=float, default=600.0, help="seconds per curvemesh run")
    p.add_argument("--gmsh-timeout", type=float, default=600.0, help="seconds for Gmsh's two meshes of a case")
    p.add_argument("--work", default="/tmp/curvemesh-bench-bl", help="scratch folder for meshes")
    p.add_argument("--keep-gmsh", action="store_true",
                   help="do not run Gmsh again: keep each case's Gmsh figures from --out's .json (Gmsh's side does not "
                        "depend on curvemesh; the markdown says which run measured them)")
    return p.parse_args()


def curvemesh_command(args, case, out, report, extra):
    return ([args.curvemesh, case["cad"], "-o", out, "--report", report, "-q", "--threads", str(args.threads),
             "--bl-faces", ",".join(map(str, case["faces"])), "--bl-layers", str(LAYERS),
             "--bl-growth", str(GROWTH), "--curvature-retries", "0"] + case["options"] + extra)


def read_msh(path):
    """Nodes (array indexed by tag), layer tets' edges {(a, b) sorted: mid or None}, the layer tets
    (corner tags), all tets, and the triangles' nodes per CAD face (entity tag)."""
    gmsh.open(path)
    tags, xyz, _ = gmsh.model.mesh.getNodes()
    tags = tags.astype(np.int64)
    X = np.full((tags.max() + 1, 3), np.nan)
    X[tags] = xyz.reshape(-1, 3)
    layer_group = [t for d, t in gmsh.model.getPhysicalGroups(3) if gmsh.model.getPhysicalName(3, t) == "boundary_layer"]
    # Gmsh's meshes have no layer group: every tet is then searched (the columns stay short).
    layer_entities = set(gmsh.model.getEntitiesForPhysicalGroup(3, layer_group[0]) if layer_group
                         else [t for _, t in gmsh.model.getEntities(3)])
    edges, layer_tets, all_tets = {}, [], []
    for _, entity in gmsh.model.getEntities(3):
        types, _, nodes = gmsh.model.mesh.getElements(3, entity)
        for etype, enodes in zip(types, nodes):
            width = {4: 4, 11: 10}[etype]
            tets = enodes.astype(np.int64).reshape(-1, width)
            all_tets.append(tets)
            if entity not in layer_entities:
                continue
            layer_tets.append(tets[:, :4])
            for i, j in TET_EDGES:
                mids = tets[:, 4 + TET_EDGES.index((i, j))] if width == 10 else [None] * len(tets)
                for a, b, m in zip(tets[:, i], tets[:, j], mids):
                    edges[(min(a, b), max(a, b))] = m
    # CAD face (the entity's physical tag, else its tag): its triangles' nodes (3, or 6 for P2:
    # corners, then mid-nodes 01 12 20).
    faces = {}
    for _, entity in gmsh.model.getEntities(2):
        groups = gmsh.model.getPhysicalGroupsForEntity(2, entity)
        types, _, nodes = gmsh.model.mesh.getElements(2, entity)
        for etype, enodes in zip(types, nodes):
            tris = enodes.astype(np.int64).reshape(-1, {2: 3, 9: 6}[etype])
            key = int(groups[0]) if len(groups) else entity
            faces[key] = np.vstack([faces[key], tris]) if key in faces else tris
    return X, edges, np.vstack(layer_tets), np.vstack(all_tets), faces


def find_columns(X, edges, faces, layered):
    """Columns: arrays of LAYERS + 1 node tags from the wall; and the wall nodes on a CAD edge."""
    wall = set(np.concatenate([faces[f][:, :3].ravel() for f in layered]).tolist())
    other = set(np.concatenate([faces[f][:, :3].ravel() for f in faces if f not in layered]).tolist())
    face_of = {}
    for f in layered:
        for n in faces[f][:, :3].ravel().tolist():
            face_of.setdefault(n, f)
    neighbours = {}
    for a, b in edges:
        neighbours.setdefault(a, []).append(b)
        neighbours.setdefault(b, []).append(a)
    columns, failed = [], 0
    for w in sorted(wall):
        column = [w]
        for _ in range(LAYERS):
            candidates = [n for n in neighbours.get(column[-1], []) if n not in wall and n not in column]
            if not candidates:
                break
            column.append(min(candidates, key=lambda n: np.linalg.norm(X[n] - X[column[-1]])))
        if len(column) == LAYERS + 1:
            columns.append(column)
        else:
            failed += 1
    columns = np.array(columns, dtype=np.int64)
    if len(np.unique(columns)) != columns.size:
        raise RuntimeError("two columns share a node: the column walk is not valid on this mesh")
    face_sets = [set(faces[f][:, :3].ravel().tolist()) for f in layered]
    on_edge = np.array([c[0] in other or sum(c[0] in fs for fs in face_sets) > 1 for c in columns], dtype=bool)
    return columns, on_edge, np.array([face_of[c[0]] for c in columns]), failed


def open_cad(cad, units):
    """Opens the CAD file in Gmsh in curvemesh's unit (Gmsh reads STEP in mm by default)."""
    gmsh.clear()
    gmsh.option.setString("Geometry.OCCTargetUnit", units.upper())
    gmsh.open(cad)


def cad_normals(cad, units, points, point_faces):
    """Unit CAD normal at each point's parameters on its face, and the largest distance between a
    point and the face's point at those parameters (a check that the face tags are curvemesh's)."""
    open_cad(cad, units)
    normals, gap = np.zeros_like(points), 0.0
    for f in np.unique(point_faces):
        sel = np.where(point_faces == f)[0]
        # Gmsh 4.8's getClosestPoint returns parametric coordinates 0 for a surface: use these.
        uv = gmsh.model.getParametrization(2, int(f), points[sel].ravel().tolist())
        on_face = np.array(gmsh.model.getValue(2, int(f), uv)).reshape(-1, 3)
        gap = max(gap, float(np.abs(on_face - points[sel]).max()))
        n = np.array(gmsh.model.getNormal(int(f), uv)).reshape(-1, 3)
        normals[sel] = n / np.linalg.norm(n, axis=1)[:, None]
    return normals, gap


def edge_references(cad, units, X, faces, nodes, layered, directions):
    """For wall nodes on CAD edges: the direction a column there should take, the CAD normals of
    the node's layered faces (each oriented along `directions`, the straight columns) summed, then
    put in the tangent plane of each other face of the node (a box wall the column slides on: its
    plane from the mesh's triangles there, as Gmsh's meshes tag the walls by their own surfaces)
    and normalized. At the wing's sharp trailing edge this is the bisector of the two sides'
    normals, where one face's normal is 81 degrees off the column that fans there."""
    open_cad(cad, units)
    refs = np.zeros((len(nodes), 3))
    for i, v in enumerate(nodes):
        n = np.zeros(3)
        walls = []
        for f, tris in faces.items():
            at = tris[np.any(tris[:, :3] == v, axis=1), :3]
            if not len(at):
                continue
            if f in layered:
                uv = gmsh.model.getParametrization(2, int(f), X[v].tolist())
                m = np.array(gmsh.model.getNormal(int(f), uv))
                m /= np.linalg.norm(m)
                n += m * (1 if np.dot(m, directions[i]) >= 0 else -1)
            else:
                w = np.cross(X[at[:, 1]] - X[at[:, 0]], X[at[:, 2]] - X[at[:, 0]])
                w = np.sum(w * np.sign(w @ w[0])[:, None], axis=0)
                walls.append(w / np.linalg.norm(w))
        for w in walls:
            n -= np.dot(n, w) * w
        refs[i] = n / np.linalg.norm(n)
    return refs


def angle_deg(v, n):
    cos = np.abs(np.sum(v * n, axis=-1)) / np.linalg.norm(v, axis=-1)
    return np.degrees(np.arccos(np.clip(cos, 0.0, 1.0)))


GAUSS_T, GAUSS_W = np.polynomial.legendre.leggauss(5)
GAUSS_T, GAUSS_W = (GAUSS_T + 1) / 2, GAUSS_W / 2


def column_measures(X, edges, columns, normals):
    """Per column (rows) and layer (columns): thickness, angle (largest tangent angle), chord angle,
    and for the first layer the wall tangent's angle; straight edges when edges have no mid-node."""
    a, b = X[columns[:, :-1]], X[columns[:, 1:]]
    mids = [[edges[(min(p, q), max(p, q))] for p, q in zip(c[:-1], c[1:])] for c in columns]
    n = normals[:, None, :]
    chord = angle_deg(b - a, n)
    if mids[0][0] is None:
        return {"thickness": np.linalg.norm(b - a, axis=2), "angle": chord, "chord_angle": chord,
                "wall_angle": chord[:, 0]}
    m = X[np.array(mids, dtype=np.int64)]
    length = sum(w * np.linalg.norm((4 * t - 3) * a + (4 - 8 * t) * m + (4 * t - 1) * b, axis=2)
                 for t, w in zip(GAUSS_T, GAUSS_W))
    start, end = -3 * a + 4 * m - b, a - 4 * m + 3 * b
    tangent = np.maximum(angle_deg(start, n), angle_deg(end, n))
    return {"thickness": length, "angle": tangent, "chord_angle": chord, "wall_angle": angle_deg(start, n)[:, 0]}


def distribution(values):
    values = np.asarray(values, dtype=float).ravel()
    if values.size == 0:
        return None
    return {"median": float(np.median(values)), "p95": float(np.percentile(values, 95)), "max": float(values.max())}


def per_layer(values, rows):
    return [distribution(values[rows, k]) for k in range(values.shape[1])]


def boundary_only_mesh(straight, curved, path):
    """Writes to path the straight mesh with each boundary edge's mid-node taken from the curved mesh
    (matched by the boundary vertices' coordinates, which curving does not move) and every other
    mid-node at its chord's middle: boundary-only curving without the optimiser. Returns the P2 tets
    (node tags of the written mesh = the straight mesh's, mid-nodes appended) and the node array."""
    X1, _, _, tets1, faces1 = straight
    X2, _, _, _, faces2 = curved
    key = lambda p: tuple(np.round(p, 9))
    tag2 = {key(X2[n]): n for f in faces2 for n in faces2[f][:, :3].ravel().tolist()}
    boundary_mid = {}
    for f in faces2:
        for tri in faces2[f]:
            for (i, j), m in zip([(0, 1), (1, 2), (2, 0)], tri[3:]):
                boundary_mid[frozenset((tri[i], tri[j]))] = X2[m]
    points, mids = [X1], {}
    nxt = len(X1)
    P2 = np.zeros((len(tets1), 10), dtype=np.int64)
    P2[:, :4] = tets1[:, :4]
    missing = 0
    for t, tet in enumerate(tets1[:, :4]):
        for e, (i, j) in enumerate(TET_EDGES):
            a, b = tet[i], tet[j]
            edge = (min(a, b), max(a, b))
            if edge not in mids:
                ka, kb = tag2.get(key(X1[a])), tag2.get(key(X1[b]))
                p = boundary_mid.get(frozenset((ka, kb))) if ka is not None and kb is not None else None
                if p is None:
                    p = (X1[a] + X1[b]) / 2
                points.append(p[None, :])
                mids[edge] = nxt
                nxt += 1
            P2[t, 4 + e] = mids[edge]
    X = np.vstack(points)
    gmsh.clear()
    gmsh.model.add("boundary_only")
    gmsh.model.addDiscreteEntity(3, 1)
    used = np.unique(P2)
    gmsh.model.mesh.addNodes(3, 1, used.tolist(), X[used].ravel().tolist())
    gmsh.model.mesh.addElementsByType(1, 11, [], P2.ravel().tolist())
    gmsh.option.setNumber("Mesh.MshFileVersion", 4.1)
    gmsh.write(path)
    return P2, X, len(boundary_mid)


def sample_gradients(order=4):
    """Gradients (points x 10 x 3) of the P2 shape functions (Gmsh's node order) at the points of
    an order-4 lattice of the reference tet (35 points, corners included)."""
    grads = []
    for i in range(order + 1):
        for j in range(order + 1 - i):
            for k in range(order + 1 - i - j):
                u, v, w = i / order, j / order, k / order
                L = np.array([1 - u - v - w, u, v, w])
                dL = np.array([[-1, -1, -1], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
                g = [(4 * L[c] - 1) * dL[c] for c in range(4)]
                g += [4 * (L[p] * dL[q] + L[q] * dL[p]) for p, q in TET_EDGES]
                grads.append(np.array(g))
    return np.array(grads)


def sampled_inverted(P2, X):
    """Tets with a det J of the opposite sign to their straight tet's at a sample point."""
    corners = X[P2[:, :4]]
    straight = np.sign(np.linalg.det(np.stack([corners[:, c] - corners[:, 0] for c in (1, 2, 3)], axis=2)))
    nodes = X[P2]
    bad = np.zeros(len(P2), dtype=bool)
    for g in sample_gradients():
        J = np.einsum("tnd,ne->tde", nodes, g)
        bad |= np.linalg.det(J) * straight <= 0
    return bad


def tet_layers(tets, columns):
    """1-based layer index of each tet whose corners are all column nodes (its lowest corner's level
    + 1: a layer's tets join levels k and k + 1), 0 for the others (the core)."""
    level = {n: k for c in columns for k, n in enumerate(c.tolist())}
    out = np.zeros(len(tets), dtype=np.int64)
    for t, tet in enumerate(tets[:, :4].tolist()):
        ks = [level.get(n) for n in tet]
        if None not in ks:
            out[t] = min(ks) + 1
    return out


def shown_path(args, text):
    """A command's argument as the results show it: relative to the repository, or to --work."""
    if not os.path.isabs(text):
        return text
    if text.startswith(os.path.abspath(args.work)):
        return "$WORK/" + os.path.relpath(text, args.work)
    return os.path.relpath(text, REPO)


def measure_case(args, name, case, earlier_row=None):
    work = os.path.join(args.work, name)
    os.makedirs(work, exist_ok=True)
    runs, row = {}, {"case": name, "cad": os.path.relpath(case["cad"], REPO), "faces": case["faces"]}
    for label, extra in [("straight", ["--order", "1"]), ("curved", ["--order", "2"]),
                         ("curved_no_optimize", ["--order", "2", "--optimize", "off"]),
                         ("boundary_only", ["--order", "2", "--curve", "boundary-only"])]:
        out, report = os.path.join(work, label + ".msh"), os.path.join(work, label + ".json")
        for stale in (out, report):
            if os.path.exists(stale):
                os.remove(stale)
        cmd = curvemesh_command(args, case, out, report, extra)
        run = run_timed(cmd, args.timeout)
        data = read_json(report) or {}
        runs[label] = {"rc": run["rc"], "wall_s": run["wall_s"], "command": " ".join(shown_path(args, c) for c in cmd[1:]),
            "error": None if run["rc"] == 0 else last_line(run["output"]),
            "quality": data.get("quality", {}).get("min_scaled_jacobian"),
            "invalid": data.get("quality", {}).get("certified_invalid"),
            "bl": data.get("boundary_layer"), "off_cad": data.get("curving", {}).get("relaxed_edges")}
        print("  %s: exit %s, %.1f s" % (label, run["rc"], run["wall_s"]), flush=True)
    row["runs"] = runs
    if runs["straight"]["rc"] != 0 or runs["curved"]["rc"] != 0:
        return row
    straight = read_msh(os.path.join(work, "straight.msh"))
    curved = read_msh(os.path.join(work, "curved.msh"))
    row["check_curved"] = certify(args.check, os.path.join(work, "curved.msh"))
    units = (read_json(os.path.join(work, "straight.json")) or {}).get("mesh", {}).get("units", "mm")
    measures, cols1 = layer_measures(straight, curved, case, units)
    row.update(measures)
    if runs["curved_no_optimize"]["rc"] == 0:  # the elastic curving alone, before the optimiser
        row["no_optimize"] = layer_measures(straight, read_msh(os.path.join(work, "curved_no_optimize.msh")),
                                            case, units)[0]
    # Boundary-only curving without the optimiser, rebuilt here, certified, and placed by layer.
    path = os.path.join(work, "boundary_only_rebuilt.msh")
    P2, X, boundary_edges = boundary_only_mesh(straight, curved, path)
    check = certify(args.check, path)
    bad = sampled_inverted(P2, X)
    layer = tet_layers(straight[3], cols1)
    row["boundary_only_rebuilt"] = dict(check, boundary_edges_curved=boundary_edges,
                                        sampled_inverted=int(bad.sum()),
                                        sampled_inverted_by_layer={str(k): int((bad & (layer == k)).sum())
                                                                   for k in range(LAYERS + 1)})
    if args.keep_gmsh and earlier_row and earlier_row.get("gmsh"):
        row["gmsh"] = dict(earlier_row["gmsh"], kept_from=earlier_row["gmsh"].get("kept_from", args.earlier_run))
        if os.path.exists(os.path.join(work, "gmsh_linear.msh")):
            row["ours_on_gmsh"] = curve_gmsh_layer(args, case, work, units)
        return row
    row["gmsh"] = gmsh_layer(args, case, work, units, (read_json(os.path.join(work, "straight.json")) or {}))
    if row["gmsh"]["rc"] == 0:
        row["ours_on_gmsh"] = curve_gmsh_layer(args, case, work, units)
    return row


def layer_measures(straight, curved, case, units):
    """The column figures of a straight and a curved mesh of the same layer (see the module's doc),
    and the straight mesh's columns."""
    row = {}
    cols1, edge1, face1, failed1 = find_columns(straight[0], straight[1], straight[4], case["faces"])
    cols2, edge2, face2, failed2 = find_columns(curved[0], curved[1], curved[4], case["faces"])
    # The same column in both meshes: the same wall node position (wall nodes do not move).
    index2 = {tuple(np.round(curved[0][c[0]], 9)): i for i, c in enumerate(cols2)}
    match = np.array([index2.get(tuple(np.round(straight[0][c[0]], 9)), -1) for c in cols1])
    keep = match >= 0
    cols1, edge1, face1, match = cols1[keep], edge1[keep], face1[keep], match[keep]
    cols2 = cols2[match]
    normals, gap = cad_normals(case["cad"], units, straight[0][cols1[:, 0]], face1)
    if edge1.any():  # columns on CAD edges: against the blended direction (edge_references)
        X = straight[0]
        sel = np.where(edge1)[0]
        normals[sel] = edge_references(case["cad"], units, X, straight[4], cols1[sel, 0], case["faces"],
                                       X[cols1[sel, 1]] - X[cols1[sel, 0]])
    before = column_measures(straight[0], straight[1], cols1, normals)
    after = column_measures(curved[0], curved[1], cols2, normals)
    inner = ~edge1
    ratio = after["thickness"] / before["thickness"]
    row["columns"] = {"found_straight": int(len(keep)), "found_curved": int(len(index2)), "matched": int(keep.sum()),
                      "not_found_straight": failed1, "not_found_curved": failed2, "on_cad_edges": int(edge1.sum()),
                      "max_wall_node_to_cad": gap}
    for label, rows in [("inner", inner), ("cad_edge", edge1)]:
        row[label] = {
            "straight_angle": per_layer(before["angle"], rows), "curved_tangent_angle": per_layer(after["angle"], rows),
            "curved_chord_angle": per_layer(after["chord_angle"], rows),
            "curved_wall_tangent_angle": distribution(after["wall_angle"][rows]),
            "straight_thickness": per_layer(before["thickness"], rows),
            "curved_thickness": per_layer(after["thickness"], rows),
            "thickness_change": per_layer(np.abs(ratio - 1), rows),
            "thickness_change_over_10pct": [int((np.abs(ratio[rows, k] - 1) > 0.1).sum()) for k in range(LAYERS)],
            "columns": int(rows.sum()),
            "thickness_ratio_min": float(ratio[rows].min()) if rows.any() else None}
    return row, cols1


def gmsh_layer(args, case, work, units, report):
    """Gmsh's extruded 2D boundary layer (bench/gmsh_boundary_layer.py) at curvemesh's size: time,
    certification and the same column figures."""
    g = case["gmsh"]
    out1, out2 = os.path.join(work, "gmsh_linear.msh"), os.path.join(work, "gmsh_curved.msh")
    cmd = ["/usr/bin/python3", os.path.join(REPO, "bench", "gmsh_boundary_layer.py"), case["cad"], str(g["wall"]),
           ",".join(map(str, case["faces"])), case["options"][1], str(g["span_layers"]),
           "%.6g" % report.get("mesh", {}).get("size", 0), case["options"][3], units.upper(), str(args.threads), out1, out2]
    run = run_timed(cmd, args.gmsh_timeout)
    result = {"command": " ".join(shown_path(args, c) for c in cmd[1:]), "rc": run["rc"], "wall_s": run["wall_s"],
              "curved_seconds": next((float(l.split()[1]) for l in run["output"].splitlines()
                                      if l.startswith("curved_seconds")), None),
              "gmsh_error": next((l.split(" ", 1)[1] for l in run["output"].splitlines() if l.startswith("gmsh_error")), None)}
    print("  gmsh: exit %s, %.1f s" % (run["rc"], run["wall_s"]), flush=True)
    if run["rc"] != 0:
        result["error"] = last_line(run["output"])
        return result
    result["check"] = certify(args.check, out2)
    measures, _ = layer_measures(read_msh(out1), read_msh(out2), case, units)
    result.update(measures)
    return result


def curve_gmsh_layer(args, case, work, units):
    """curvemesh --mesh on Gmsh's linear layered mesh (our curving of Gmsh's layer), same threads:
    exit, time, certification and the column figures against that linear mesh. Where curving holds
    boundary nodes back (exit 5), again with --allow-partial, measured and labelled so."""
    linear, out, report = (os.path.join(work, n) for n in ("gmsh_linear.msh", "ours_on_gmsh.msh", "ours_on_gmsh.json"))
    result = {}
    for extra in ([], ["--allow-partial"]):
        for stale in (out, report):
            if os.path.exists(stale):
                os.remove(stale)
        cmd = [args.curvemesh, case["cad"], "--mesh", linear, "-o", out, "--report", report, "-q",
               "--threads", str(args.threads)] + extra
        run = run_timed(cmd, args.timeout)
        data = read_json(report) or {}
        result = {"command": " ".join(shown_path(args, c) for c in cmd[1:]), "rc": run["rc"], "wall_s": run["wall_s"],
                  "error": None if run["rc"] == 0 else last_line(run["output"]),
                  "quality": data.get("quality", {}).get("min_scaled_jacobian"),
                  "invalid": data.get("quality", {}).get("certified_invalid"),
                  "off_cad": data.get("curving", {}).get("relaxed_edges"),
                  "node_distance_rel": data.get("geometry", {}).get("max_boundary_node_distance_rel"),
                  "partial": bool(extra), "first_error": result.get("error")}
        print("  curvemesh --mesh on Gmsh's layer%s: exit %s, %.1f s" % (" (--allow-partial)" if extra else "",
                                                                         run["rc"], run["wall_s"]), flush=True)
        if run["rc"] != 5:
            break
    if result["rc"] != 0:
        return result
    result["check"] = certify(args.check, out)
    measures, _ = layer_measures(read_msh(linear), read_msh(out), case, units)
    result.update(measures)
    return result


def layer_summary(part):
    """Inner columns over all layers: layer 1's tangent angle (median, max), the largest per-layer
    median and max of the thickness change, and the columns x layers changed by more than 10%."""
    angle = part["curved_tangent_angle"][0]
    change = [d for d in part["thickness_change"] if d]
    return {"angle_median": angle["median"] if angle else None, "angle_max": angle["max"] if angle else None,
            "change_median": max(d["median"] for d in change) if change else None,
            "change_max": max(d["max"] for d in change) if change else None,
            "changed": sum(part["thickness_change_over_10pct"]), "cells": part["columns"] * len(change)}


def side_by_side(row, threads):
    """The summary table of a case: curvemesh's own layer (curved, without the optimiser,
    boundary-only), Gmsh's layer with HighOrderOptimize 2, and curvemesh --mesh on Gmsh's layer."""
    lines = ["| mesh | tets | certified invalid | min S_J | boundary nodes on the CAD | layer 1 tangent angle med / max (deg) | "
             "thickness change, worst layer's med / max | column edges changed > 10% | time (s) |",
             "|---|---|---|---|---|---|---|---|---|"]

    def add(label, tets, invalid, min_sj, on_cad, part, seconds):
        s = layer_summary(part) if part else None
        lines.append("| %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
            label, tets, invalid, fmt({"v": min_sj}, "v") if min_sj is not None else "-", on_cad,
            "%s / %s" % (fmt({"v": s["angle_median"]}, "v"), fmt({"v": s["angle_max"]}, "v")) if s else "-",
            "%s / %s" % (fmt({"v": s["change_median"]}, "v", 2), fmt({"v": s["change_max"]}, "v", 2)) if s else "-",
            "%d of %d" % (s["changed"], s["cells"]) if s else "-", "%.1f" % seconds if seconds is not None else "-"))

    runs = row["runs"]
    if "columns" in row:
        c = row["check_curved"]
        add("curvemesh, its own layer (`--bl-faces`)", c["tets"], c["invalid"], c["min_sj"], "yes", row["inner"],
            runs["curved"]["wall_s"])
        if row.get("no_optimize"):
            r = runs["curved_no_optimize"]
            add("the same, `--optimize off`", c["tets"], r["invalid"], r["quality"], "yes", row["no_optimize"]["inner"],
                r["wall_s"])
        b = row["boundary_only_rebuilt"]
        add("the same, boundary-only curving (rebuilt, no optimiser)", b["tets"], b["invalid"], b["min_sj"], "yes", None,
            runs["boundary_only"]["wall_s"])
    g = row.get("gmsh")
    if g and g.get("rc") == 0:
        gc = g["check"]
        add("Gmsh, its layer (2D field extruded), HighOrderOptimize 2", gc["tets"], gc["invalid"], gc["min_sj"],
            "not measured", g["inner"], g["curved_seconds"])
    o = row.get("ours_on_gmsh")
    if o:
        if o["rc"] != 0:
            add("curvemesh `--mesh` on Gmsh's linear layer: exit %s" % o["rc"], "-", "-", None, "-", None, o["wall_s"])
        else:
            oc = o["check"]
            on_cad = "yes" if not o["partial"] else "no: %s held back (`--allow-partial`), up to %.2g x diagonal" % (
                o["off_cad"], o["node_distance_rel"] or 0)
            add("curvemesh `--mesh` on Gmsh's linear layer", oc["tets"], oc["invalid"], oc["min_sj"], on_cad, o["inner"],
                o["wall_s"])
    return ["Side by side (%d threads for every run; inner columns; time: curvemesh's whole process, CAD to file; "
            "Gmsh's order-2 generate(3) with its optimiser, linear meshing included):" % threads, ""] + lines


def fmt(d, key="median", digits=3):
    return "-" if not d else ("%." + str(digits) + "g") % d[key]


def layer_table(row, label):
    part = row[label]
    lines = ["| layer | straight angle med / p95 / max (deg) | curved tangent angle med / p95 / max | "
             "straight thickness med | curved thickness med | abs thickness change med / p95 / max | columns changed > 10% |",
             "|---|---|---|---|---|---|---|"]
    for k in range(LAYERS):
        sa, ca, ch = part["straight_angle"][k], part["curved_tangent_angle"][k], part["thickness_change"][k]
        if sa is None:
            continue
        lines.append("| %d | %s / %s / %s | %s / %s / %s | %s | %s | %s / %s / %s | %d of %d |" % (
            k + 1, fmt(sa, "median"), fmt(sa, "p95"), fmt(sa, "max"), fmt(ca, "median"), fmt(ca, "p95"), fmt(ca, "max"),
            fmt(part["straight_thickness"][k]), fmt(part["curved_thickness"][k]),
            fmt(ch, "median", 2), fmt(ch, "p95", 2), fmt(ch, "max", 2), part["thickness_change_over_10pct"][k],
            part["columns"]))
    return lines


def gmsh_markdown(g):
    if not g:
        return []
    lines = ["Gmsh (2D BoundaryLayer field on the wall's section, extruded across the box in tets; "
             "Mesh.ElementOrder 2, Mesh.HighOrderOptimize 2): `python3 %s`: exit %s, %.1f s in all, %s s for the "
             "curved mesh%s" % (g["command"], g["rc"], g["wall_s"], fmt({"v": g["curved_seconds"]}, "v") if g["curved_seconds"] else "-",
                                "" if g["rc"] == 0 else " (%s)" % (g.get("error") or "timeout"))]
    if g.get("note"):
        lines[0] += " (%s)" % g["note"]
    if g.get("kept_from"):
        lines[0] += " (Gmsh not run again: figures of the run %s)" % g["kept_from"]
    if g["rc"] != 0:
        return lines
    c = g["check"]
    lines[0] += "; curvemesh-check: %s tets, %s invalid, %s undecided, min S_J %s; %d columns (%d on CAD edges)" % (
        c["tets"], c["invalid"], c["undecided"], fmt({"v": c["min_sj"]}, "v"), g["columns"]["matched"], g["columns"]["on_cad_edges"])
    if g.get("gmsh_error"):
        lines[0] += "; Gmsh's optimiser: `%s` (the mesh is written as the gmsh command line does)" % g["gmsh_error"]
    return lines + ["", "Gmsh, inner columns (straight = its order-1 mesh):", ""] + layer_table(g, "inner")


def ours_on_gmsh_markdown(o):
    if not o:
        return []
    line = "curvemesh on Gmsh's linear layer: `curvemesh %s`: exit %s, %.1f s" % (o["command"], o["rc"], o["wall_s"])
    if o.get("first_error"):
        line += " (without `--allow-partial`: %s)" % o["first_error"]
    if o["rc"] != 0:
        return [line + " (%s)" % o.get("error")]
    c = o["check"]
    line += "; curvemesh-check: %s tets, %s invalid, %s undecided, min S_J %s; %d columns (%d on CAD edges)" % (
        c["tets"], c["invalid"], c["undecided"], fmt({"v": c["min_sj"]}, "v"), o["columns"]["matched"],
        o["columns"]["on_cad_edges"])
    return [line, "", "curvemesh on Gmsh's layer, inner columns (straight = Gmsh's order-1 mesh):", ""] + layer_table(o, "inner")


def markdown(info, rows, threads):
    lines = ["# Boundary layers: does curving keep them? (bench/boundary_layer.py)", "",
             machine_markdown(info), "- Threads: %d for every run" % threads, "",
             "Angles: between a column's edge and the CAD normal at its wall node (curved: the largest angle "
             "of the P2 edge's tangent, at its ends). Thickness: the column edge's length (curved: arc length). "
             "Thickness change: |curved / straight - 1| for the same column. `inner`: columns whose wall node is "
             "not on a CAD edge.", ""]
    for row in rows:
        lines += ["## %s (`%s`, layered faces %s)" % (row["case"], row["cad"], ",".join(map(str, row["faces"]))), ""]
        for label, run in row["runs"].items():
            lines.append("- %s: `curvemesh %s`: exit %s, %.1f s, certified invalid %s, min S_J %s%s" % (
                label, run["command"], run["rc"], run["wall_s"], run["invalid"], fmt({"v": run["quality"]}, "v") if run["quality"] is not None else "-",
                "" if not run["error"] else " (%s)" % run["error"]))
        if "columns" not in row:
            lines.append("")
            continue
        c, b = row["columns"], row["boundary_only_rebuilt"]
        lines += ["- curvemesh-check on the curved mesh: %s tets, %s invalid, %s undecided, min S_J %s" % (
            row["check_curved"]["tets"], row["check_curved"]["invalid"], row["check_curved"]["undecided"],
            fmt({"v": row["check_curved"]["min_sj"]}, "v")),
            "- Columns: %d matched in both meshes (%d on CAD edges), %d / %d wall nodes without a full column "
            "(straight / curved); wall nodes to their CAD face <= %.2g" % (
                c["matched"], c["on_cad_edges"], c["not_found_straight"], c["not_found_curved"], c["max_wall_node_to_cad"]),
            "- Curved first layer, tangent at the wall (inner columns): median %s, p95 %s, max %s deg" % (
                fmt(row["inner"]["curved_wall_tangent_angle"]), fmt(row["inner"]["curved_wall_tangent_angle"], "p95"),
                fmt(row["inner"]["curved_wall_tangent_angle"], "max")),
            "- Boundary-only curving rebuilt (no optimiser; %d boundary edges curved): curvemesh-check %s invalid, "
            "%s undecided of %s, min S_J %s; %d tets with a negative det J at a sample point, by layer (0 = core): %s" % (
                b["boundary_edges_curved"], b["invalid"], b["undecided"], b["tets"], fmt({"v": b["min_sj"]}, "v"),
                b["sampled_inverted"], ", ".join("%s: %d" % kv for kv in b["sampled_inverted_by_layer"].items() if kv[1])),
            ""] + side_by_side(row, threads) + ["", "Inner columns:", ""] + layer_table(row, "inner")
        if row["columns"]["on_cad_edges"]:
            lines += ["", "Columns on CAD edges:", ""] + layer_table(row, "cad_edge")
        if row.get("no_optimize"):
            lines += ["", "Inner columns, elastic curving without the optimiser (`--optimize off`):", ""] + layer_table(
                row["no_optimize"], "inner")
        lines += [""] + gmsh_markdown(row.get("gmsh")) + [""] + ours_on_gmsh_markdown(row.get("ours_on_gmsh")) + [""]
    return "\n".join(lines) + "\n"


def main():
    args = parse_args()
    gmsh.initialize(["", "-nopopup"])
    gmsh.option.setNumber("General.Terminal", 0)
    info = machine_info(args.curvemesh)
    # The cases not measured now keep the rows of an earlier run (their machine line is that run's).
    earlier = read_json(os.path.splitext(args.out)[0] + ".json") or {}
    kept = [r for r in earlier.get("rows", []) if r["case"] not in args.cases]
    if kept:
        info["resumed"] = "cases %s measured by an earlier run (%s, %s)" % (
            ", ".join(r["case"] for r in kept), earlier.get("machine", {}).get("commit", "?"),
            earlier.get("machine", {}).get("date", "?"))
    args.earlier_run = "%s, %s" % (earlier.get("machine", {}).get("commit", "?"), earlier.get("machine", {}).get("date", "?"))
    earlier_rows = {r["case"]: r for r in earlier.get("rows", [])}
    rows = []
    for name in args.cases:
        print(name, flush=True)
        rows.append(measure_case(args, name, CASES[name], earlier_rows.get(name)))
        ordered = sorted(rows + kept, key=lambda r: list(CASES).index(r["case"]))
        write_results(args.out, markdown(info, ordered, args.threads),
                      {"machine": info, "threads": args.threads, "rows": ordered})
    gmsh.finalize()


if __name__ == "__main__":
    main()
