# ctest peer_yade_export: Yade 2023.02a as the judge of dempc's yade_cohfrict network, both ways.
# SPDX-License-Identifier: MIT
#
#   python3 peer_yade_export.py DEMPC TABLE PHASE WORKDIR
#
# Forward: `dempc export TABLE PHASE --to yade` on the table's 2k packing; the generated script
# runs headless (yade -n -x); Yade's converged C, E and nu must match dempc's prediction of the
# same network (dempc_prediction.json, written by the export). Run twice: with the table's
# avoidGranularRatcheting (False), and with Yade's default True (dempc's non-symmetric solver,
# core/statics/ratcheting_solver.hpp).
# Reverse: Yade makes its own periodic packing (pack.randomPeriPack, saved by SpherePack.save)
# and runs the same law on it; dempc reads that file and Yade's law and must reproduce Yade's C.
# The SpherePack text -> dempc packing conversion below stands in for `dempc pack convert
# --from yade` (the `formats` branch) until it is merged.
#
# Also: the generated script's at-rest check stops a run whose bonds start in tension.
# Tolerance: 1e-4 relative on E, nu, C11, C12, C44 (cubic means) and on each of the 36 entries
# relative to the largest diagonal entry. Both codes run the same linear network, so the
# difference is Yade's residual (settled to 1e-5 over 100 steps) plus the O(strain) = 1e-6
# nonlinearity of its finite strain step; the target is 2e-3. Exit 77 where Yade is
# absent.
import json
import os
import shutil
import subprocess
import sys
import time

TOLERANCE = 1e-4


def yade_executable():
    """$DEMPC_YADE if set (None if it does not exist, as apps/peer_yade.cpp), else PATH's."""
    if "DEMPC_YADE" in os.environ:
        given = os.environ["DEMPC_YADE"]
        return given if os.path.exists(given) else None
    return shutil.which("yade")


def run(command, log, timeout=900):
    start = time.time()
    with open(log, "w") as out:
        code = subprocess.call(command, stdout=out, stderr=subprocess.STDOUT, timeout=timeout)
    if code != 0:
        sys.stdout.write(open(log).read()[-3000:])
        raise SystemExit("failed (exit %d): %s" % (code, " ".join(command)))
    return time.time() - start


def cubic_means(C):
    c11 = (C[0][0] + C[1][1] + C[2][2]) / 3
    c12 = (C[0][1] + C[0][2] + C[1][2] + C[1][0] + C[2][0] + C[2][1]) / 6
    c44 = (C[3][3] + C[4][4] + C[5][5]) / 3
    return c11, c12, c44


def compare(direction, yade, dempc):
    """Prints the agreement per quantity and returns the worst relative difference."""
    if yade["interactions"] != dempc["bonds"]:
        raise SystemExit("%s: yade holds %d bonds, dempc %d: not the same network" % (
            direction, yade["interactions"], dempc["bonds"]))
    Cy, Cd = yade["C_Pa"], dempc["C_Pa"]
    rows = [("E", yade["E_mean_Pa"], dempc["E_mean_Pa"]), ("nu", yade["nu_mean"], dempc["nu_mean"])]
    rows += [(name, a, b) for name, a, b in zip(("C11", "C12", "C44"), cubic_means(Cy),
                                                 cubic_means(Cd))]
    print("%s: %d spheres, %d bonds; (yade - dempc) / dempc:" % (
        direction, yade["spheres"], yade["interactions"]))
    worst = 0.0
    for name, a, b in rows:
        d = (a - b) / b
        worst = max(worst, abs(d))
        print("  %-4s yade %.9g  dempc %.9g  %+.2e" % (name, a, b, d))
    scale = max(Cd[k][k] for k in range(6))
    entry = max(abs(Cy[r][c] - Cd[r][c]) / scale for r in range(6) for c in range(6))
    print("  every C_ij: max |yade - dempc| / max diag C = %.2e" % entry)
    for r in range(6):
        print("   " + " ".join("%+.1e" % ((Cy[r][c] - Cd[r][c]) / scale) for c in range(6)))
    print("  per entry (yade - dempc) / |dempc| where |dempc| > 1e-3 max diag C:")
    for r in range(6):
        print("   " + " ".join(("%+.1e" % ((Cy[r][c] - Cd[r][c]) / abs(Cd[r][c])))
                               if abs(Cd[r][c]) > 1e-3 * scale else "    .   " for c in range(6)))
    print("  yade wall time of the six converged tests %.1f s (set-up %.1f s), dempc %.2f s" % (
        sum(c["seconds"] for c in yade["columns"]), yade["setup_s"], dempc["seconds"]))
    return max(worst, entry)


def spherepack_to_dempc(text_path, json_path):
    """Yade SpherePack text ('##PERIODIC:: a b c', then 'x y z r [clump]') as a dempc packing."""
    lines = open(text_path).read().split("\n")
    if not lines[0].startswith("##PERIODIC::"):
        raise SystemExit(text_path + ": no periodic cell line")
    a, b, c = (float(v) for v in lines[0].split()[1:4])
    rows = [[float(v) for v in line.split()[:4]] for line in lines[1:] if line.strip()]
    radii = [r[3] for r in rows]
    mean = sum(radii) / len(radii)
    volume = sum(4.0 / 3.0 * 3.141592653589793 * r**3 for r in radii)
    doc = {"format": "dempc-packing", "version": 1, "units": "SI",
           "spec": {"particles": len(rows), "mean_radius": mean,
                    "radius_ratio": max(radii) / min(radii),
                    "packing_fraction": volume / (a * b * c), "seed": 0},
           "cell": {"edges": [[a, 0, 0], [0, b, 0], [0, 0, c]]},
           "spheres": {"x": [r[:3] for r in rows], "radius": radii}}
    json.dump(doc, open(json_path, "w"))


MAKE_PACKING = """
import os
from yade import pack
sp = pack.randomPeriPack(radius=1e-4, initSize=Vector3(2.6e-3, 2.6e-3, 2.6e-3), rRelFuzz=0.25,
                         seed=3, noPrint=True)
sp.save(%r)
os._exit(0)
"""

# The reverse direction's law: Yade's own CohFrictMat defaults for the moment stiffnesses
# (alphaKr = alphaKtw = 2), poisson 0.5, bonds to 1.3 (Ra + Rb).
YADE_LAW = {"young": 5e10, "poisson": 0.5, "alphaKr": 2.0, "alphaKtw": 2.0,
            "interactionDetectionFactor": 1.3, "avoidGranularRatcheting": False}


def main():
    dempc, table, phase, work = sys.argv[1:5]
    yade = yade_executable()
    if not yade:
        print("peer_yade_export: skipped: yade is not installed (not on PATH, no $DEMPC_YADE); "
              "install it with .ci/install --peers (Debian 12 package yade 2023.02a)")
        return 77
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)

    forward = os.path.join(work, "forward")
    run([dempc, "export", table, phase, "--to", "yade", "--out", forward],
        os.path.join(work, "export_forward.log"))
    process_s = run([yade, "-n", "-x", "-j", "1", os.path.join(forward, "uniaxial_yade.py")],
                    os.path.join(work, "yade_forward.log"))
    load = lambda d, f: json.load(open(os.path.join(d, f)))
    worst_forward = compare("forward (dempc export -> yade)", load(forward, "yade_result.json"),
                            load(forward, "dempc_prediction.json"))
    print("  yade process %.1f s" % process_s)

    # Yade's default kinematics, avoidGranularRatcheting=True, on the same table and packing.
    default = os.path.join(work, "forward_default")
    default_table = os.path.join(work, "table_default_kinematics.json")
    doc = json.load(open(table))
    for p in doc["phases"]:
        p["law"]["parameters"]["avoidGranularRatcheting"] = True
    json.dump(doc, open(default_table, "w"))
    run([dempc, "export", default_table, phase, "--to", "yade", "--out", default],
        os.path.join(work, "export_default.log"))
    run([yade, "-n", "-x", "-j", "1", os.path.join(default, "uniaxial_yade.py")],
        os.path.join(work, "yade_default.log"))
    worst_default = compare("forward, Yade's default avoidGranularRatcheting=True",
                            load(default, "yade_result.json"),
                            load(default, "dempc_prediction.json"))

    # The at-rest check can fail: the same script with unp left at 0 (bonds across a gap in
    # tension, the kick the reset prevents) must stop before its first test.
    kick = os.path.join(work, "kick")
    shutil.copytree(forward, kick)
    script_path = os.path.join(kick, "uniaxial_yade.py")
    reset_line = "i.phys.unp = i.geom.penetrationDepth"
    text = open(script_path).read()
    if reset_line not in text:
        raise SystemExit("the generated script has no unp reset line")
    open(script_path, "w").write(text.replace(reset_line, "pass"))
    log = os.path.join(work, "yade_kick.log")
    with open(log, "w") as out:
        code = subprocess.call([yade, "-n", "-x", "-j", "1", script_path], stdout=out,
                               stderr=subprocess.STDOUT, timeout=900)
    if code == 0 or "not at rest before the strain step" not in open(log).read():
        raise SystemExit("FAILED: a script without the unp reset was not stopped by its check")
    print("kick check: without the unp reset the script stops before its first test")

    reverse = os.path.join(work, "reverse")
    os.makedirs(reverse)
    yade_packing = os.path.join(reverse, "yade_packing.txt")
    script = os.path.join(reverse, "make_packing.py")
    open(script, "w").write(MAKE_PACKING % yade_packing)
    run([yade, "-n", "-x", "-j", "1", script], os.path.join(work, "yade_packing.log"))
    packing_json = os.path.join(reverse, "yade_packing.json")
    spherepack_to_dempc(yade_packing, packing_json)
    yade_table = os.path.join(reverse, "yade_law.json")
    json.dump({"format": "dempc-calibration", "version": 1, "units": "SI", "phases": [
        {"name": "yade_user", "targets": {"E": 1.0, "nu": 0.0},
         "law": {"name": "yade_cohfrict", "parameters": YADE_LAW}}]}, open(yade_table, "w"))
    run([dempc, "export", yade_table, "yade_user", "--to", "yade", "--packing", packing_json,
         "--out", reverse], os.path.join(work, "export_reverse.log"))
    shutil.copy(yade_packing, os.path.join(reverse, "packing.txt"))  # Yade runs its own file
    run([yade, "-n", "-x", "-j", "1", os.path.join(reverse, "uniaxial_yade.py")],
        os.path.join(work, "yade_reverse.log"))
    worst_reverse = compare("reverse (yade packing and law -> dempc)",
                            load(reverse, "yade_result.json"),
                            load(reverse, "dempc_prediction.json"))
    worst = max(worst_forward, worst_default, worst_reverse)
    if not worst <= TOLERANCE:
        print("FAILED: worst difference forward %.2e, forward True %.2e, reverse %.2e > %.0e" % (
            worst_forward, worst_default, worst_reverse, TOLERANCE))
        return 1
    print("agreement within %.0e (forward %.2e, forward True %.2e, reverse %.2e)" % (
        TOLERANCE, worst_forward, worst_default, worst_reverse))
    return 0


if __name__ == "__main__":
    sys.exit(main())
