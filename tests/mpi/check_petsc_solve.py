#!/usr/bin/env python3
"""The PETSc static solve against the threaded one (ctest label mpi, MPI builds only).

For each scene: C of `dempc run` with the threaded SSOR-CG and with --solver petsc-gamg and
petsc-shell (matrix-free, SSOR per rank) on 1 and 2 ranks (and petsc-hypre on 2) agree to 1e-8
relative to max |C| at tolerance 1e-10; two runs on 2 ranks give bitwise the same C; the network
counts (rattlers, floating clusters) are the threaded path's; on 2 ranks the set-up is distributed
(each rank holds its own spheres and ghosts, fewer than the whole packing); a network that does not
span the cell is refused alike (exit 3)."""
import argparse
import json
import os
import re
import subprocess
import sys
import tempfile

TOLERANCE_AGREEMENT = 1e-8


def scene(folder, name, particles, gap, fraction=0.62, seed=1):
    path = os.path.join(folder, name + ".json")
    with open(path, "w") as f:
        json.dump({"format": "dempc-scene", "version": 1, "units": "SI",
                   "packing": {"particles": particles, "mean_radius": 1.0e-4,
                               "radius_ratio": 1.66, "packing_fraction": fraction, "seed": seed},
                   "bonding": {"gap_ratio": gap},
                   "materials": {"glass": {"E_star": 1.0e11, "K_star": 5.6}},
                   "matrix": "glass",
                   "solver": {"type": "static", "tolerance": 1e-10, "load_cases": "all"}}, f)
    return path


def run(args, command, ranks=None):
    full = ([args.mpirun, "--oversubscribe", "-n", str(ranks)] if ranks else []) + command
    env = dict(os.environ, OMP_NUM_THREADS="1", OMPI_ALLOW_RUN_AS_ROOT="1",
               OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMPI_MCA_rmaps_base_oversubscribe="1")
    return subprocess.run(full, capture_output=True, text=True, env=env, timeout=600)


def result(args, scene_path, solver, ranks=None, log=None):
    proc = run(args, [args.dempc, "run", scene_path, "--solver", solver], ranks)
    if proc.returncode != 0:
        sys.exit(f"dempc run --solver {solver} on {ranks} ranks failed:\n{proc.stderr}")
    if log is not None:
        log.append(proc.stderr)
    return json.loads(proc.stdout)


def spheres_per_rank(stderr):
    """Most spheres one rank held (own + ghosts) and the packing's, from the set-up report."""
    m = re.search(r"petsc set-up: \d+ ranks, (\d+) spheres.*own (\d+)-(\d+), ghosts (\d+)-(\d+)",
                  stderr)
    return (int(m.group(3)) + int(m.group(5)), int(m.group(1))) if m else None


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--dempc", required=True)
    parser.add_argument("--mpirun", required=True)
    args = parser.parse_args()
    failures = []
    with tempfile.TemporaryDirectory() as folder:
        # 2k spheres: dense at the default gap; loose (fraction 0.45, gap 0.01: ~540 rattlers,
        # ~200 spheres in floating clusters, coordination 2.5, ~330 threaded iterations).
        for name, fraction, gap in (("dense", 0.62, 0.4), ("sparse", 0.45, 0.01)):
            path = scene(folder, name, 2000, gap, fraction)
            threaded = result(args, path, "threaded")
            C0 = threaded["stiffness"]["voigt"]
            scale = max(abs(v) for row in C0 for v in row)
            network = threaded["network"]
            print(f"{name}: {network['rattlers']} rattlers, {network['floating_clusters']} "
                  f"floating clusters, {network['loaded_spheres']} loaded spheres")
            runs = [("petsc-gamg", 1), ("petsc-gamg", 2), ("petsc-hypre", 2),
                    ("petsc-shell", 1), ("petsc-shell", 2)]
            if name == "sparse":  # 2 x 2 sub-boxes: clusters across two axes of sub-boxes
                runs.append(("petsc-shell", 4))
            for solver, ranks in runs:
                log = []
                r = result(args, path, solver, ranks, log)
                held = spheres_per_rank(log[0])
                if held is None:
                    failures.append(f"{name} {solver} {ranks} ranks: no distributed set-up")
                elif ranks > 1 and not held[0] < held[1]:
                    failures.append(f"{name} {solver} {ranks} ranks: a rank held {held[0]} of "
                                    f"{held[1]} spheres")
                C = r["stiffness"]["voigt"]
                error = max(abs(C[i][j] - C0[i][j]) for i in range(6) for j in range(6)) / scale
                print(f"  {solver} on {ranks} ranks: max |C - C_threaded| / max |C| = {error:.2e}")
                if not error <= TOLERANCE_AGREEMENT:
                    failures.append(f"{name} {solver} {ranks} ranks: {error:.2e}")
                if r["network"] != network:
                    failures.append(f"{name} {solver} {ranks} ranks: network counts differ")
                if solver in ("petsc-gamg", "petsc-shell") and ranks == 2:
                    again = result(args, path, solver, ranks)["stiffness"]["voigt"]
                    if again != C:
                        failures.append(f"{name} {solver}: two runs on 2 ranks differ")
            if name == "sparse" and network["floating_clusters"] == 0:
                failures.append("sparse scene has no floating cluster: it tests nothing extra")
        # A cell a few bonds wide (one operator tile) is set up whole on every rank, as before.
        path = scene(folder, "tiny", 60, 0.4)
        C0 = result(args, path, "threaded")["stiffness"]["voigt"]
        scale = max(abs(v) for row in C0 for v in row)
        log = []
        C = result(args, path, "petsc-shell", 2, log)["stiffness"]["voigt"]
        error = max(abs(C[i][j] - C0[i][j]) for i in range(6) for j in range(6)) / scale
        print(f"tiny (60 spheres, set up whole): petsc-shell on 2 ranks: {error:.2e}")
        if not error <= TOLERANCE_AGREEMENT or spheres_per_rank(log[0]) is not None:
            failures.append(f"tiny cell on 2 ranks: error {error:.2e}, or set up by parts")
        # A gap too small for a spanning network: refused the same way by both paths.
        path = scene(folder, "loose", 2000, 0.002, 0.4)
        for solver, ranks in (("threaded", None), ("petsc-gamg", 2), ("petsc-shell", 2)):
            proc = run(args, [args.dempc, "run", path, "--solver", solver], ranks)
            if proc.returncode != 3 or "does not span" not in proc.stderr:
                failures.append(f"non-spanning network with {solver}: exit {proc.returncode}, "
                                f"{proc.stderr.strip()[:200]}")
    if failures:
        sys.exit("FAILED:\n" + "\n".join(failures))
    print("all agree")


if __name__ == "__main__":
    main()
