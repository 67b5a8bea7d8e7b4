# ctest apps_export_files: dempc export --to lammps and --to pfc write well-formed inputs that
# carry the table's numbers exactly, on the packing they were given (neither code runs here:
# LAMMPS needs >= 4 May 2022 with BPM, PFC a licence).
# SPDX-License-Identifier: MIT
#
#   python3 check_export_files.py DEMPC DATA WORKDIR
import json
import os
import shutil
import subprocess
import sys

from cli_check import expect, run


def export(dempc, table, phase, target, out, packing=None, expect_ok=True):
    command = [dempc, "export", table, phase, "--to", target, "--out", out]
    if packing:
        command += ["--packing", packing]
    return run(command, expect_ok)


def packing_of(dempc, work):
    """A 2000-sphere packing of the tables' spec, as dempc pack writes it."""
    path = os.path.join(work, "p2k.json")
    subprocess.run([dempc, "pack", "--particles", "2000", "--seed", "1", "--out", path],
                   check=True, capture_output=True)
    return json.load(open(path))


def check_lammps(dempc, data, work, packing):
    law = json.load(open(os.path.join(data, "lammps_bpm_2k.json")))["phases"][0]["law"]
    p = law["parameters"]
    out = os.path.join(work, "lammps")
    export(dempc, os.path.join(data, "lammps_bpm_2k.json"), "glass_lammps", "lammps", out)
    lines = open(os.path.join(out, "packing.data")).read().split("\n")
    n = len(packing["spheres"]["radius"])
    expect("%d atoms" % n in lines, "data file: atom count line")
    edge = packing["cell"]["edges"][0][0]
    expect(float(next(l for l in lines if l.endswith("xlo xhi")).split()[1]) == edge,
           "data file: box edge equals the cell's, bit for bit")
    atoms = lines[lines.index("Atoms # bpm/sphere") + 2:][:n]
    for row, x, r in zip(atoms, packing["spheres"]["x"], packing["spheres"]["radius"]):
        v = row.split()
        expect(len(v) == 8, "atom row has id mol type diameter density x y z: " + row)
        expect(float(v[3]) == 2 * r and [float(c) for c in v[5:8]] == x,
               "atom row carries the packing's diameter and centre exactly: " + row)
    script = open(os.path.join(out, "in.uniaxial")).read().split("\n")
    coeff = next(l for l in script if l.startswith("bond_coeff")).split()
    expect([float(c) for c in coeff[2:6]] == [p["Kr"], p["Ks"], p["Kt"], p["Kb"]],
           "bond_coeff 1 Kr Ks Kt Kb equal the table's")
    style = next(l for l in script if l.startswith("bond_style")).split()
    expect(style[1] == "bpm/rotational" and ("normalize" in style) == p["normalize"],
           "bond_style bpm/rotational with normalize as the table says")
    bonds = next(l for l in script if l.startswith("create_bonds")).split()
    expect(bonds[1:5] == ["many", "all", "all", "1"] and
           [float(c) for c in bonds[5:7]] == [p["rmin"], p["rmax"]],
           "create_bonds many all all 1 rmin rmax")
    expect(any(l.startswith("fix") and " deform " in l for l in script), "fix deform present")
    expect(any("4 May 2022" in l for l in script), "the LAMMPS version needed is stated")


def check_pfc(dempc, work, packing, packing_path):
    table = os.path.join(work, "table.json")
    shutil.copy(os.path.join(os.path.dirname(__file__), "..", "..", "data", "calibrations",
                             "paper.json"), table)
    local = json.load(open(table))["phases"][0]["local"]
    out = os.path.join(work, "pfc")
    export(dempc, table, "glass", "pfc", out, packing=packing_path)
    rows = open(os.path.join(out, "balls.csv")).read().strip().split("\n")
    expect(rows[0] == "id,x,y,z,radius", "balls.csv header")
    expect(len(rows) == 1 + len(packing["spheres"]["radius"]), "one ball per sphere")
    first = [float(v) for v in rows[1].split(",")]
    expect(first[1:4] == packing["spheres"]["x"][0] and first[4] == packing["spheres"]["radius"][0],
           "ball 1 carries sphere 0 exactly")
    script = open(os.path.join(out, "uniaxial_pfc.py")).read()
    values = dict(l.split(" = ")[0:2] for l in script.split("\n")
                  if " = " in l and l.split(" = ")[0].isupper())
    number = lambda key: float(values[key].split()[0])
    radii = packing["spheres"]["radius"]
    mean = sum(radii) / len(radii)
    expect(number("EMOD") == local["E_star"], "emod = E*")
    expect(number("KRATIO") == local["K_star"], "kratio = K*")
    expect(number("RMUL") == local["radius_factor"], "fj_rmul = radius factor")
    expect(abs(number("GAP") - local["gap_ratio"] * mean) <= 1e-15 * mean,
           "bond gap = gap ratio * MEAN radius")
    for command in ("contact cmat default model flatjoint method deformability emod",
                    "kratio", "property fj_rmul", "contact method bond gap"):
        expect(command in script, "script holds '%s'" % command)


def check_refusals(dempc, data, work):
    yade_table = os.path.join(data, "yade_cohfrict_2k.json")
    paper = os.path.join(os.path.dirname(__file__), "..", "..", "data", "calibrations",
                         "paper.json")
    cases = [(yade_table, "glass_yade", "pfc", "was calibrated with law yade_cohfrict"),
             (paper, "glass", "yade", "yade takes a yade_cohfrict calibration"),
             (paper, "glass", "lammps", "lammps takes a lammps_bpm_rotational calibration"),
             (paper, "quartz", "yade", "no phase named \"quartz\"")]
    bad = os.path.join(work, "bad.json")
    doc = json.load(open(yade_table))
    doc["phases"][0]["law"]["parameters"]["interactionDetectionFactor"] = 0.5
    json.dump(doc, open(bad, "w"))
    cases.append((bad, "glass_yade", "yade", "law.parameters.interactionDetectionFactor"))
    doc["phases"][0]["law"] = {"name": "hertz", "parameters": {}}
    bad2 = os.path.join(work, "bad2.json")
    json.dump(doc, open(bad2, "w"))
    cases.append((bad2, "glass_yade", "yade", "law.name: unknown contact law \"hertz\""))
    # A table whose packing file is not the one it was calibrated on, or is gone.
    paper_doc = json.load(open(paper))
    paper_doc["phases"][0]["packing"] = {"origin": "file", "file": "p2k.json",
                                         "content_hash": "0123456789abcdef"}
    changed = os.path.join(work, "changed.json")
    json.dump(paper_doc, open(changed, "w"))
    cases.append((changed, "glass", "pfc", "is not the one phase glass was calibrated on"))
    paper_doc["phases"][0]["packing"]["file"] = "gone.json"
    gone = os.path.join(work, "gone.json.table")
    json.dump(paper_doc, open(gone, "w"))
    cases.append((gone, "glass", "pfc", "was calibrated on gone.json, which is not there"))
    for table, phase, target, message in cases:
        out = os.path.join(work, "refused")
        err = export(dempc, table, phase, target, out, expect_ok=False)
        expect(message in err, "refusal names '%s'; got: %s" % (message, err))
        expect(not os.path.exists(out), "nothing written for a refused export")


def check_yade_prediction(dempc, data, work, packing_path):
    """dempc_prediction.json comes with either kinematics and names the one it solved; the
    script sets the table's."""
    table = os.path.join(data, "yade_cohfrict_2k.json")
    out = os.path.join(work, "yade")
    export(dempc, table, "glass_yade", "yade", out, packing=packing_path)
    prediction = json.load(open(os.path.join(out, "dempc_prediction.json")))
    expect(prediction["format"] == "dempc-export-prediction" and prediction["bonds"] > 0 and
           prediction["law"].endswith("avoidGranularRatcheting=False)"),
           "prediction written for avoidGranularRatcheting=False")
    doc = json.load(open(table))
    doc["phases"][0]["law"]["parameters"]["avoidGranularRatcheting"] = True
    ratcheting = os.path.join(work, "ratcheting.json")
    json.dump(doc, open(ratcheting, "w"))
    export(dempc, ratcheting, "glass_yade", "yade", out, packing=packing_path)
    with_true = json.load(open(os.path.join(out, "dempc_prediction.json")))
    expect(with_true["law"].endswith("avoidGranularRatcheting=True)") and
           with_true["bonds"] == prediction["bonds"] and
           with_true["E_mean_Pa"] < prediction["E_mean_Pa"],
           "prediction for True: the same bonds, softer (translation scaled by (Ra+Rb)/d < 1)")
    script = open(os.path.join(out, "uniaxial_yade.py")).read()
    expect('"avoidGranularRatcheting": true' in script, "the script sets the table's kinematics")


def main():
    dempc, data, work = sys.argv[1:4]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    packing = packing_of(dempc, work)
    check_lammps(dempc, data, work, packing)
    check_pfc(dempc, work, packing, os.path.join(work, "p2k.json"))
    check_yade_prediction(dempc, data, work, os.path.join(work, "p2k.json"))
    check_refusals(dempc, data, work)
    print("export files: LAMMPS and PFC inputs carry the table's numbers; refusals named")


if __name__ == "__main__":
    main()
