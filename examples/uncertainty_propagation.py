"""Propagate a +-2 % uncertainty of a phase's (E, nu) through calibration to DEM: 50 samples.

    PYTHONPATH=build/python python3 examples/uncertainty_propagation.py

Each sample draws E and nu of glass (78 GPa, 0.206) uniformly within +-2 % (seeded), turns them
into local parameters with the packing's surrogate (K* from nu at gap ratio 0.4, then
E* = E / (E/E*)), and evaluates all 50 (E*, K*) by DEM with dempc.evaluate (parallel, run
cache). Printed: mean and standard deviation of the inputs and of the DEM's E, nu and G
(lab-test means: E of the three uniaxial tests, nu of the six nu_ij = -eps_j/eps_i, G of C44,
C55, C66), and how far the DEM lands from each sample's target (the surrogate's error, plus the
packing's difference when --particles is not the surrogate's 20k packing).
"""
import argparse
import json
import pathlib

import numpy as np

import dempc

REPO = pathlib.Path(__file__).resolve().parents[1]
SURROGATE = REPO / "data" / "calibrations" / "surrogates" / "c974f6ae04547e3a.json"
GAP = 0.4  # bonding gap / MEAN sphere radius [-]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=50)
    parser.add_argument("--spread", type=float, default=0.02, help="relative half-width [-]")
    parser.add_argument("--particles", type=int, default=0,
                        help="evaluate on a generated packing of N spheres (default: the "
                             "bundled 20k packing the surrogate was trained on)")
    parser.add_argument("--cache", default="", help="run-cache file (default: dempc's own)")
    parser.add_argument("--out", default="", help="JSON file of every sample (optional)")
    args = parser.parse_args()

    rng = np.random.default_rng(2024)
    E = 78.0e9 * (1.0 + args.spread * rng.uniform(-1.0, 1.0, args.samples))    # [Pa]
    nu = 0.206 * (1.0 + args.spread * rng.uniform(-1.0, 1.0, args.samples))    # [-]

    surrogate = dempc.Surrogate.load(SURROGATE)
    K_star = np.array([surrogate.invert(nu=v, gap=GAP) for v in nu])
    E_star = E / surrogate.predict(K_star, GAP)["E_ratio"]
    params = np.column_stack([E_star, K_star])

    packing = args.particles or REPO / "data" / "packings" / "random_20k_seed1.json"
    out = dempc.evaluate(params, names=["E_star", "K_star"], packing=packing,
                         outputs=["E", "nu", "G"], cache=args.cache or True)
    E_dem, nu_dem, G_dem = out.T

    def line(name, values, scale, unit):
        print("  %-9s mean %10.5g %-4s std %9.3g (%.2f %%)" % (
            name, values.mean() * scale, unit, values.std(ddof=1) * scale,
            100.0 * values.std(ddof=1) / abs(values.mean())))

    print("%d samples, (E, nu) uniform within +-%.1f %%:" % (args.samples, 100 * args.spread))
    line("E target", E, 1e-9, "GPa")
    line("nu target", nu, 1.0, "")
    line("K*", K_star, 1.0, "")
    line("E* ", E_star, 1e-9, "GPa")
    line("E (DEM)", E_dem, 1e-9, "GPa")
    line("nu (DEM)", nu_dem, 1.0, "")
    line("G (DEM)", G_dem, 1e-9, "GPa")
    print("  DEM vs target: E within %.2e (relative), nu within %.2e (absolute)" % (
        np.max(np.abs(E_dem / E - 1.0)), np.max(np.abs(nu_dem - nu))))
    if args.out:
        rows = [dict(E_target=a, nu_target=b, E_star=c, K_star=d, E=e, nu=f, G=g)
                for a, b, c, d, e, f, g in zip(E, nu, E_star, K_star, E_dem, nu_dem, G_dem)]
        pathlib.Path(args.out).write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
