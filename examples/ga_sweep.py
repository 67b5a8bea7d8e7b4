"""Calibrate glass and alumina, then plot E and nu of the glass/alumina sweep against the
alumina fraction with the Hashin-Shtrikman bounds (the paper's Figs 11 and 16).

    PYTHONPATH=build/python python3 examples/ga_sweep.py --out ga_sweep.png

Definitions: E and nu are the lab-test means of each RVE's stiffness (E of the three uniaxial,
lateral-stress-free tests; nu of the six nu_ij = -eps_j/eps_i); the fraction is the geometric
volume fraction of the FCC inclusions; HS-/HS+ are the Hashin-Shtrikman bounds of the two
phases' target moduli at that fraction. The defaults take about a minute on two cores;
--particles 2000 --fractions 0.1,0.3,0.5 a few seconds.
"""
import argparse
import json
import os
import pathlib
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import dempc  # noqa: E402

REPO = pathlib.Path(__file__).resolve().parents[1]
# The paper's targets (data/calibrations/paper_phases.json).
PHASES = {"glass": (78.0e9, 0.206), "alumina": (340.0e9, 0.24)}
PAPER_FRACTIONS = [0.0, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45, 0.5, 0.57]


def parse_args():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--particles", type=int, default=0,
                        help="generate a packing of N spheres (default: the bundled 20k packing)")
    parser.add_argument("--fractions", default=",".join(str(f) for f in PAPER_FRACTIONS),
                        help="comma-separated alumina fractions [-]")
    parser.add_argument("--out", default="ga_sweep.png", help="PNG file to write")
    parser.add_argument("--work", default="", help="folder for the packing and the table "
                        "(default: a temporary folder)")
    parser.add_argument("--cache", default="", help="run-cache file (default: dempc's own)")
    return parser.parse_args()


def main():
    args = parse_args()
    work = pathlib.Path(args.work or tempfile.mkdtemp(prefix="dempc-ga-"))
    work.mkdir(parents=True, exist_ok=True)
    if args.particles:
        packing_file = work / ("packing_%d.json" % args.particles)
        dempc.Packing.generate(args.particles, seed=1).save(packing_file)
    else:
        packing_file = REPO / "data" / "packings" / "random_20k_seed1.json"
    cache = args.cache or True
    table = work / "table.json"

    # 1. Local parameters of both phases, merged into one table (as `dempc calibrate --table`).
    for name, (E, nu) in PHASES.items():
        phase = dempc.calibrate(name, E=E, nu=nu, packing=packing_file, gap=0.4, table=table,
                                cache=cache)
        print("%-8s E* = %.2f GPa, K* = %.3f: E = %.3f GPa, nu = %.5f" % (
            name, phase.E_star / 1e9, phase.K_star, phase.E / 1e9, phase.nu))

    # 2. The FCC RVE of the table's phases; target moduli given, so HS uses them.
    scene = dempc.Scene({
        "format": "dempc-scene", "version": 1, "units": "SI",
        "packing": {"file": str(packing_file)},
        "bonding": {"gap_ratio": 0.4},
        "materials": {name: {"calibration": str(table)} for name in PHASES},
        "matrix": "glass",
        "inclusions": {"layout": "fcc", "kind": "solid", "fraction": 0.5, "material": "alumina"},
    })
    fractions = [float(f) for f in args.fractions.split(",")]
    rows = []
    for f in fractions:
        r = dempc.homogenize(scene, fraction=f)
        hs = r.report["hashin_shtrikman"]["geometric"]
        rows.append({"fraction": r.report["fractions"]["geometric"], "E": r.E, "nu": r.nu,
                     "hs_lower": hs["lower"], "hs_upper": hs["upper"]})
        print("f = %.3f: E = %.2f GPa, nu = %.4f (HS- %.2f, HS+ %.2f GPa)" % (
            rows[-1]["fraction"], r.E / 1e9, r.nu, hs["lower"]["E"] / 1e9,
            hs["upper"]["E"] / 1e9))

    # 3. The plot.
    f = [row["fraction"] for row in rows]
    figure, (ax_E, ax_nu) = plt.subplots(1, 2, figsize=(10, 4), dpi=100)
    for ax, key, scale, label in ((ax_E, "E", 1e-9, "E [GPa]"), (ax_nu, "nu", 1.0, "nu [-]")):
        lower = [row["hs_lower"][key] * scale for row in rows]
        upper = [row["hs_upper"][key] * scale for row in rows]
        ax.fill_between(f, lower, upper, color="tab:blue", alpha=0.2, label="HS bounds")
        ax.plot(f, lower, "b--", label="HS-")
        ax.plot(f, upper, "b:", label="HS+")
        ax.plot(f, [row[key] * scale for row in rows], "ro", label="DEM (PBC)")
        ax.set_xlabel("alumina volume fraction (geometric) [-]")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        ax.legend()
    figure.suptitle("Glass / alumina FCC RVEs, %s" % (
        "%d spheres" % args.particles if args.particles else "bundled 20k packing"))
    figure.tight_layout()
    figure.savefig(args.out)
    (work / "ga_sweep.json").write_text(json.dumps(rows, indent=2))
    print("wrote %s" % os.path.abspath(args.out))


if __name__ == "__main__":
    main()
