#!/usr/bin/python3
"""--partitions N, read back by Gmsh (its Python API) and checked against the mesh and report.

For each CAD file: the partitioned MSH 4.1 file, read by Gmsh, has N partitions whose tet counts are
the report's, together the mesh's tets; its nodes, its elements (tags and nodes) and its physical
groups are those of the same run without --partitions; every boundary triangle is in the partition
of a tet it is a face of; the faces between partitions are the report's interface_faces; METIS's
balance holds (5%) and, for a connected mesh, every partition is connected; --threads 1 and 2 give
the same bytes. With --samples also: binary 4.1 and 2.2 read by Gmsh with the same partitions, the
VTU 'partition' cell array equal to Gmsh's, the Python module's tet_partition, and the errors
(N < 1, N above the tets, a format without partitions: exit 2, one line, no file).
    test_partitions.py --bin curvemesh FILE... [--python-path DIR] [--samples]
Exit 77 (skipped) when Gmsh's Python module is missing or no FILE exists (corpus absent).
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
from collections import defaultdict

import numpy as np

PARTS = 4
TET10, TRI6 = 11, 9


def run(binary, cad, out, *extra, check=True):
    cmd = [binary, cad, "-o", out, "-q", *extra]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    if check and p.returncode != 0:
        raise AssertionError("%s -> %d: %s" % (" ".join(cmd), p.returncode, p.stderr))
    return p


class GmshMesh:
    """What Gmsh reads from a .msh file: nodes, tets and triangles by element tag with their
    partition (0 when not partitioned), physical groups and the partitioned entities' parents."""

    def __init__(self, gmsh, path, topology=False):
        gmsh.clear()
        # From MSH 2.2 partition tags Gmsh rebuilds the partitions' boundaries (new triangles
        # between partitions) unless told not to; MSH 4.1 files are read as written.
        gmsh.option.setNumber("Mesh.PartitionCreateTopology", 1 if topology else 0)
        gmsh.open(path)
        tags, coords, _ = gmsh.model.mesh.getNodes()
        order = np.argsort(tags)
        self.node_tags, self.coords = tags[order], coords.reshape(-1, 3)[order]
        self.elements = {}   # type -> (tags, nodes) sorted by tag
        self.partition = {}  # element tag -> partition
        self.parents = {}    # (dim, tag) -> parent (dim, tag) of each entity holding elements
        for dim in (2, 3):
            for _, tag in gmsh.model.getEntities(dim):
                parts = list(gmsh.model.getPartitions(dim, tag))
                types, etags, _ = gmsh.model.mesh.getElements(dim, tag)
                if sum(len(t) for t in etags) == 0 or (topology and len(parts) > 1):
                    continue
                assert len(parts) <= 1, (dim, tag, parts)
                self.parents[(dim, tag)] = gmsh.model.getParent(dim, tag)
                for t in etags:
                    for e in t:
                        self.partition[int(e)] = parts[0] if parts else 0
        for etype, width in ((TET10, 10), (TRI6, 6)):
            t, n = gmsh.model.mesh.getElementsByType(etype)
            order = np.argsort(t)
            self.elements[etype] = (t[order], n.reshape(-1, width)[order])
        self.physicals = {}
        for dim, tag in gmsh.model.getPhysicalGroups():
            entities = gmsh.model.getEntitiesForPhysicalGroup(dim, tag)
            count = sum(len(t) for e in entities for t in gmsh.model.mesh.getElements(dim, e)[1])
            self.physicals[(dim, tag)] = (gmsh.model.getPhysicalName(dim, tag), count)

    def parts_of(self, etype):
        return np.array([self.partition[int(e)] for e in self.elements[etype][0]])


def tet_faces(tets):
    """(sorted corner triple) -> tets having it as a face."""
    faces = defaultdict(list)
    for t, row in enumerate(tets[:, :4]):
        for skip in range(4):
            faces[tuple(sorted(np.delete(row, skip)))].append(t)
    return faces


def connected(members, neighbours):
    members = set(members)
    start = next(iter(members))
    seen, stack = {start}, [start]
    while stack:
        for n in neighbours[stack.pop()]:
            if n in members and n not in seen:
                seen.add(n)
                stack.append(n)
    return len(seen) == len(members)


def check_file(gmsh, binary, cad, work):
    name = os.path.basename(cad)
    plain, parted = os.path.join(work, name + ".msh"), os.path.join(work, name + ".p.msh")
    report = os.path.join(work, name + ".json")
    run(binary, cad, plain, "--threads", "2")
    run(binary, cad, parted, "--threads", "2", "--partitions", str(PARTS), "--report", report)
    rep = json.load(open(report))
    p = rep["partitions"]
    tets = rep["mesh"]["tetrahedra"]
    assert p["count"] == PARTS and len(p["elements"]) == PARTS and sum(p["elements"]) == tets, p
    a, b = GmshMesh(gmsh, plain), GmshMesh(gmsh, parted)
    assert np.array_equal(a.node_tags, b.node_tags) and np.array_equal(a.coords, b.coords), "nodes differ"
    for etype in (TET10, TRI6):
        assert np.array_equal(a.elements[etype][0], b.elements[etype][0]), "element tags differ"
        assert np.array_equal(a.elements[etype][1], b.elements[etype][1]), "element nodes differ"
    assert a.physicals == b.physicals, "physical groups differ"
    assert all(part == 0 for part in a.partition.values())
    tet_part, tri_part = b.parts_of(TET10), b.parts_of(TRI6)
    counts = [int((tet_part == k).sum()) for k in range(1, PARTS + 1)]
    assert counts == p["elements"], (counts, p["elements"])
    assert len(tet_part) == tets and set(np.unique(tri_part)) <= set(range(1, PARTS + 1))
    assert max(counts) <= 1.05 * tets / PARTS, counts
    for entity, parent in b.parents.items():
        assert parent[0] == entity[0] and (parent in a.parents), (entity, parent)
    # Connectivity in node tags: the triangles' partitions and the interfaces.
    tet_nodes = b.elements[TET10][1]
    faces = tet_faces(tet_nodes)
    for f, row in enumerate(b.elements[TRI6][1]):
        owners = faces[tuple(sorted(row[:3]))]
        assert owners and tri_part[f] in {tet_part[t] for t in owners}, (f, owners)
    neighbours = defaultdict(list)
    cut = 0
    for owners in faces.values():
        if len(owners) == 2:
            s, t = owners
            neighbours[s].append(t)
            neighbours[t].append(s)
            cut += tet_part[s] != tet_part[t]
    assert cut == p["interface_faces"], (cut, p["interface_faces"])
    if p["contiguous"]:
        for k in range(1, PARTS + 1):
            assert connected(np.nonzero(tet_part == k)[0], neighbours), "partition %d is not connected" % k
    one = os.path.join(work, name + ".t1.msh")
    run(binary, cad, one, "--threads", "1", "--partitions", str(PARTS))
    assert open(one, "rb").read() == open(parted, "rb").read(), "--threads 1 and 2 differ"
    print("%s: %d tets in %s, %d interface faces, contiguous %s; Gmsh reads the same; same bytes for "
          "--threads 1 and 2" % (name, tets, counts, cut, p["contiguous"]))
    return parted, rep, b


def read_vtu_partition(path):
    """The 'partition' cell array of our VTU (raw appended data, UInt64 headers) via meshio."""
    import meshio
    m = meshio.read(path)
    return np.concatenate([np.asarray(a).ravel() for a in m.cell_data["partition"]])


def check_sample_extras(gmsh, binary, cad, work, parted, rep, gm, python_path):
    name = os.path.basename(cad)
    tet_part, tri_part = gm.parts_of(TET10), gm.parts_of(TRI6)
    for extra in (["--binary"], ["--msh-version", "2.2"], ["--msh-version", "2.2", "--binary"]):
        out = os.path.join(work, name + "".join(extra) + ".msh")
        run(binary, cad, out, "--partitions", str(PARTS), *extra)
        other = GmshMesh(gmsh, out)
        assert np.array_equal(other.parts_of(TET10), tet_part), extra
        assert np.array_equal(other.parts_of(TRI6), tri_part), extra
        if extra == ["--msh-version", "2.2"]:  # the boundaries Gmsh builds: one triangle per interface face
            rebuilt = GmshMesh(gmsh, out, topology=True)
            added = len(rebuilt.elements[TRI6][0]) - len(tri_part)
            assert added == rep["partitions"]["interface_faces"], (added, rep["partitions"])
    vtu = os.path.join(work, name + ".vtu")
    run(binary, cad, vtu, "--partitions", str(PARTS))
    # VTU cells: tets in order, then triangles; Gmsh's element tags: triangles 1..F, then tets.
    assert np.array_equal(read_vtu_partition(vtu), np.concatenate([tet_part, tri_part])), "VTU partitions differ"
    tets = rep["mesh"]["tetrahedra"]
    for n in ("0", "-2", str(tets + 1)):
        out = os.path.join(work, "bad.msh")
        r = run(binary, cad, out, "--partitions", n, check=False)
        assert r.returncode == 2 and r.stderr.count("\n") == 1 and "curvemesh: error" in r.stderr, (n, r.stderr)
        assert not os.path.exists(out), n
    for ext in (".inp", ".unv", ".mesh"):
        out = os.path.join(work, "bad" + ext)
        r = run(binary, cad, out, "--partitions", str(PARTS), check=False)
        assert r.returncode == 2 and "--partitions needs .msh or .vtu" in r.stderr, (ext, r.stderr)
        assert not os.path.exists(out), ext
    print("%s: binary and 2.2 files and the VTU array agree (Gmsh builds %d "
          "interface triangles from 2.2); errors exit 2" % (name, rep["partitions"]["interface_faces"]))
    if python_path:
        sys.path.insert(0, python_path)
        import curvemesh
        r = curvemesh.mesh(cad, partitions=PARTS, threads=2)
        assert np.array_equal(np.asarray(r["tet_partition"]), tet_part), "the Python module's partitions differ"
        assert r["report"]["partitions"]["elements"] == rep["partitions"]["elements"]
        print("%s: curvemesh.mesh(partitions=%d) gives the CLI's partitions" % (name, PARTS))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--python-path", default="")
    ap.add_argument("--samples", action="store_true", help="also the determinism, format and error checks")
    ap.add_argument("files", nargs="+")
    args = ap.parse_args()
    try:
        import gmsh
    except ImportError:
        print("skipped: Gmsh's Python module (python3-gmsh) is not installed")
        return 77
    files = [f for f in args.files if os.path.exists(f)]
    if not files:
        print("skipped: none of %s exists (corpus absent)" % args.files)
        return 77
    assert files == args.files, "missing: %s" % sorted(set(args.files) - set(files))
    gmsh.initialize(readConfigFiles=False)
    gmsh.option.setNumber("General.Terminal", 0)
    try:
        with tempfile.TemporaryDirectory() as work:
            for cad in files:
                parted, rep, gm = check_file(gmsh, args.bin, cad, work)
                if args.samples:
                    check_sample_extras(gmsh, args.bin, cad, work, parted, rep, gm, args.python_path)
    finally:
        gmsh.finalize()
    return 0


if __name__ == "__main__":
    sys.exit(main())
