# Run inside freecadcmd (tests/test_freecad_fem.cpp): one static analysis of a part solved by
# FreeCAD's own CalculiX workflow (femtools.ccxtools) on two meshes, the CurvedMesh macro's and
# FreeCAD's Gmsh mesh (2nd order). Fixed: the planar face at x min; force: the planar face at
# x max, along z. Material: steel; a part of two solids gets steel and aluminium, one each (with more
# than one material FreeCAD's writer looks for its own element groups in the mesh).
# Variables set before exec: STEP, MACRO, WORKDIR, SIZE_OURS, SIZE_GMSH, FORCE_N.
# Prints "#CM# KEY values" lines; exceptions propagate (freecadcmd -c exits 1).
import importlib.machinery
import importlib.util
import math
import os
import time

import FreeCAD as App
import ObjectsFem
import Part
from femmesh.gmshtools import GmshTools
from femtools import ccxtools


def report(key, *values):
    print("#CM# " + " ".join([key] + [str(v) for v in values]), flush=True)


def load_macro(path):
    """The macro as a module: its functions, without running it (it runs only as __main__)."""
    loader = importlib.machinery.SourceFileLoader("CurvedMesh", path)
    spec = importlib.util.spec_from_loader("CurvedMesh", loader)
    module = importlib.util.module_from_spec(spec)
    loader.exec_module(module)
    return module


def planar_face_at(shape, axis, value):
    """Name of the planar face lying in the plane <axis> = value (Face<k>)."""
    for i, face in enumerate(shape.Faces):
        box = face.BoundBox
        low, high = getattr(box, axis + "Min"), getattr(box, axis + "Max")
        if abs(low - value) < 1e-6 and abs(high - value) < 1e-6:
            return "Face%d" % (i + 1)
    raise RuntimeError("no planar face at %s = %g" % (axis, value))


def z_edge(shape, face_name):
    """An edge of the face that runs along z, to give the force its direction."""
    for i, edge in enumerate(shape.Edges):
        box = edge.BoundBox
        if box.XLength < 1e-9 and box.YLength < 1e-9 and box.ZLength > 0:
            if any(edge.isSame(e) for e in shape.getElement(face_name).Edges):
                return "Edge%d" % (i + 1)
    raise RuntimeError("no z edge on " + face_name)


def make_material(doc, name, young, poisson):
    material = ObjectsFem.makeMaterialSolid(doc, name)
    mat = material.Material
    mat.update({"Name": name, "YoungsModulus": young, "PoissonRatio": poisson})
    material.Material = mat
    return material


def make_analysis(doc, part, force_n):
    shape = part.Shape
    analysis = ObjectsFem.makeAnalysis(doc, "Analysis")
    fixed_face = planar_face_at(shape, "X", shape.BoundBox.XMin)
    loaded_face = planar_face_at(shape, "X", shape.BoundBox.XMax)
    fixed = ObjectsFem.makeConstraintFixed(doc, "Fixed")
    fixed.References = [(part, fixed_face)]
    force = ObjectsFem.makeConstraintForce(doc, "Force")
    force.References = [(part, loaded_face)]
    force.Force = force_n
    force.Direction = (part, [z_edge(shape, loaded_face)])
    materials = [make_material(doc, "Steel", "210000 MPa", "0.3")]
    if len(shape.Solids) > 1:
        materials.append(make_material(doc, "Aluminium", "70000 MPa", "0.33"))
        for k, material in enumerate(materials):
            material.References = [(part, "Solid%d" % (k + 1))]
    solver = ObjectsFem.makeSolverCalculixCcxTools(doc, "Solver")
    for obj in [fixed, force, solver] + materials:
        analysis.addObject(obj)
    report("FACES", fixed_face, loaded_face)
    return analysis, solver


def count_elements(femmesh):
    tens = sum(len(femmesh.getElementNodes(v)) == 10 for v in femmesh.Volumes)
    return femmesh.NodeCount, femmesh.VolumeCount, tens


def report_groups(macro, obj, faces, solids):
    """FemMesh groups (FreeCAD's writer would walk them) and the CAD groups kept beside them."""
    femmesh = obj.FemMesh
    face_ids, volume_ids = set(femmesh.Faces), set(femmesh.Volumes)
    names = sorted(obj.ElementGroups)
    on_faces = [n for n in names if n.startswith("face_")]
    in_solids = [n for n in names if n.startswith("solid_")]
    face_elements = [macro.group_elements(obj, n) for n in on_faces]
    solid_elements = [macro.group_elements(obj, n) for n in in_solids]
    report("OURS_FEMMESH_GROUPS", femmesh.GroupCount)
    report("OURS_ELEMENT_GROUPS", len(on_faces), faces, len(in_solids), solids)
    report("OURS_GROUP_TYPES", int(all(ids and set(ids) <= face_ids for ids in face_elements)),
           int(sorted(i for ids in solid_elements for i in ids) == sorted(volume_ids)))


def solve(tag, analysis, solver, workdir):
    """FreeCAD's CalculiX workflow, as its task panel runs it; the max displacement length."""
    start = time.time()
    fea = ccxtools.FemToolsCcx(analysis, solver)
    fea.purge_results()
    fea.update_objects()
    os.makedirs(workdir, exist_ok=True)
    fea.setup_working_dir(workdir)
    fea.setup_ccx()
    message = fea.check_prerequisites()
    report(tag + "_PREREQUISITES", "ok" if not message else message.replace("\n", " ").replace(" ", "_"))
    fea.write_inp_file()
    with open(fea.inp_file_name) as deck:
        text = deck.read()
    headers = [line.upper().replace(" ", "") for line in text.splitlines() if line.upper().startswith("*ELEMENT,")]
    report(tag + "_ELEMENT_BLOCKS", len(headers), sum("TYPE=C3D10," in h for h in headers))
    code = fea.ccx_run()
    out = (fea.ccx_stdout or "") + (fea.ccx_stderr or "")
    report(tag + "_CCX", code, int("Job finished" in out), int("nonpositive jacobian" in out.lower()))
    fea.load_results()
    results = [o for o in analysis.Group if o.isDerivedFrom("Fem::FemResultObject")]
    report(tag + "_RESULTS", len(results))
    if results and results[0].DisplacementLengths:
        lengths = results[0].DisplacementLengths
        report(tag + "_DISPLACEMENT", len(lengths), int(all(math.isfinite(x) for x in lengths)),
               "%.10g" % max(lengths))
    report(tag + "_SECONDS", "%.1f" % (time.time() - start))


def gmsh_mesh(doc, part, size):
    """FreeCAD's own Gmsh mesh of the part, second order, as its Gmsh task panel makes it."""
    mesh = ObjectsFem.makeMeshGmsh(doc, "GmshMesh")
    mesh.Part = part
    mesh.ElementOrder = "2nd"
    mesh.CharacteristicLengthMax = size
    mesh.CharacteristicLengthMin = 0
    doc.recompute()
    error = GmshTools(mesh).create_mesh()
    if error:
        raise RuntimeError("FreeCAD's Gmsh run failed: " + error)
    return mesh


def main():
    App.Console.SetStatus("Console", "Log", True)  # the test reads every level of FreeCAD's report
    doc = App.newDocument("Fem")
    part = doc.addObject("Part::Feature", "Part")
    shape = Part.read(STEP)
    if len(shape.Solids) > 1:  # touching solids share their faces, as in a BooleanFragments
        shape = shape.Solids[0].generalFuse(shape.Solids[1:])[0]
    part.Shape = shape
    doc.recompute()
    analysis, solver = make_analysis(doc, part, FORCE_N)
    macro = load_macro(MACRO)

    start = time.time()
    ours = macro.mesh_solid(doc, part, SIZE_OURS, 2, False)  # what the macro's main() calls
    report("OURS_MESH", *count_elements(ours.FemMesh))
    report("OURS_IN_ANALYSIS", int(ours in analysis.Group))
    report_groups(macro, ours, len(part.Shape.Faces), len(part.Shape.Solids))
    report("OURS_MESH_SECONDS", "%.1f" % (time.time() - start))
    solve("OURS", analysis, solver, os.path.join(WORKDIR, "ours"))

    analysis.removeObject(ours)
    start = time.time()
    gmsh = gmsh_mesh(doc, part, SIZE_GMSH)
    analysis.addObject(gmsh)
    report("GMSH_MESH", *count_elements(gmsh.FemMesh))
    report("GMSH_MESH_SECONDS", "%.1f" % (time.time() - start))
    solve("GMSH", analysis, solver, os.path.join(WORKDIR, "gmsh"))
    report("DONE")


main()
