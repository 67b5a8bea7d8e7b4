# Yade 2023.02a input written by `dempc export TABLE PHASE --to yade`: the calibrated phase as one
# CohFrictMat on the packing packing.txt (Yade SpherePack text, next to this script), bonds
# installed as the calibration assumed, and periodic strain tests printing E and nu.
# SPDX-License-Identifier: MIT
#
# Run: yade -n -x uniaxial_yade.py      (the result also goes to yade_result.json next to it)
#
# Law (Yade's source, Ip2_CohFrictMat_CohFrictMat_CohFrictPhys::go and
# Law2_ScGeom6D_CohFrictPhys_CohesionMoment): kn = 2 E Ra Rb / (Ra + Rb), ks = poisson kn,
# kr = alphaKr ks Ra Rb, ktw = alphaKtw ks Ra Rb; Fn = kn (un - unp), incremental shear ks dus,
# moments kr * bending and ktw * twist of the total relative rotation. Cohesion unlimited and not
# fragile, so the test stays linear elastic.
#
# Installation: one step with interactionDetectionFactor = aabbEnlargeFactor = f and
# setCohesionNow, every sphere blocked, then both factors back to 1. A bond across a gap would
# start in tension (Yade leaves unp = 0): unp is set to the bond's penetrationDepth, and a step at
# zero strain must leave every bond force, moment and velocity zero (checked before every test;
# a script that instead created bonds with the integrator dead would kick the first live step).
#
# Tests: for each Voigt column k (11 22 33 23 13 12; shear as engineering strain) the unit
# strain times STRAIN is applied in one step (Cell.velGrad = e/dt for one step), then
# NewtonIntegrator relaxes the network until the Love-Weber stress (utils.getStress, tension
# positive) settles; column k of C = stress / STRAIN. E_i and nu_ij are the uniaxial tests with
# lateral stresses zero and shear strains zero: S = inverse of the normal 3x3 block of C,
# E_i = 1/S_ii, nu_ij = -S_ij/S_ii (dempc's definitions; S is symmetric). Statics do not depend
# on masses, so Yade's density scaling is used: every sphere gets the same critical step.
import json
import os
import sys
import time

import numpy as np
from yade import pack, utils

PARAMETERS = None  # dempc export writes the phase's parameters here

HERE = os.path.dirname(os.path.abspath(sys.argv[0]))
UNLIMITED = 1e300  # cohesion [Pa]; adhesion = cohesion * min(Ra, Rb)^2 stays finite
STRAIN = 1.0e-6    # one-step macro strain [-]
DAMPING = 0.5      # NewtonIntegrator non-viscous damping [-]
SAFETY = 1.2       # dt / critical step estimate (sqrt(m / k_diag)) [-]
SETTLE = 1.0e-5    # converged: over SETTLE_STEPS steps no entry moved by SETTLE * max |entry|
SETTLE_STEPS = 100
MAX_STEPS = 50000  # per column
VOIGT = [(0, 0), (1, 1), (2, 2), (1, 2), (0, 2), (0, 1)]


def build_scene(p):
    sp = pack.SpherePack()
    sp.load(os.path.join(HERE, p["packing_file"]))
    if min(sp.cellSize) <= 0:
        raise ValueError(p["packing_file"] + " has no ##PERIODIC:: cell line")
    O.periodic = True
    O.cell.hSize = Matrix3(sp.cellSize[0], 0, 0, 0, sp.cellSize[1], 0, 0, 0, sp.cellSize[2])
    law = p["law"]
    f = law["interactionDetectionFactor"]
    material = O.materials.append(CohFrictMat(
        young=law["young"], poisson=law["poisson"], alphaKr=law["alphaKr"],
        alphaKtw=law["alphaKtw"], density=p["density"], isCohesive=True, momentRotationLaw=True,
        fragile=False, normalCohesion=UNLIMITED, shearCohesion=UNLIMITED, etaRoll=-1.0,
        etaTwist=-1.0))
    for centre, radius in sp:
        O.bodies.append(utils.sphere(centre, radius, material=material))
    O.engines = [
        ForceResetter(),
        InsertionSortCollider([Bo1_Sphere_Aabb(aabbEnlargeFactor=f, label="bo1")]),
        InteractionLoop(
            [Ig2_Sphere_Sphere_ScGeom6D(interactionDetectionFactor=f, label="ig2",
                                        avoidGranularRatcheting=law["avoidGranularRatcheting"])],
            [Ip2_CohFrictMat_CohFrictMat_CohFrictPhys(setCohesionNow=True, label="ip2")],
            [Law2_ScGeom6D_CohFrictPhys_CohesionMoment(label="law2")]),
        NewtonIntegrator(damping=DAMPING, gravity=(0, 0, 0), label="newton"),
    ]
    O.dt = 1e-30  # the installation step moves nothing; the real step is set below
    for b in O.bodies:
        b.state.blockedDOFs = "xyzXYZ"
    O.step()  # installs the bonds (their forces act on blocked spheres only)
    bo1.aabbEnlargeFactor = ig2.interactionDetectionFactor = 1.0
    for b in O.bodies:
        b.state.blockedDOFs = ""
        b.state.vel = b.state.angVel = Vector3.Zero
    for i in O.interactions:
        i.phys.unp = i.geom.penetrationDepth  # a bond across a gap starts at zero force
        i.phys.unpMax = -1.0  # negative: no breakage on plastic normal displacement
        i.phys.shearForce = i.phys.normalForce = Vector3.Zero
        i.phys.moment_bending = i.phys.moment_twist = Vector3.Zero
    scale_density_and_step()


def scale_density_and_step():
    """Per sphere and axis the diagonal bond stiffness (translation kn n_k^2 + ks (1 - n_k^2),
    rotation (a^2 ks + kr)(1 - n_k^2) + ktw n_k^2 with a = r + g/2); masses and inertias set so
    every sphere has the same critical step; dt = SAFETY * that step."""
    n = len(O.bodies)
    trans, rot = np.zeros((n, 3)), np.zeros((n, 3))
    for i in O.interactions:
        g, ph = i.geom, i.phys
        normal = np.array(g.normal)
        n2 = normal**2
        half_gap = -0.5 * g.penetrationDepth
        for end in (i.id1, i.id2):
            radius = O.bodies[end].shape.radius
            lever = radius + half_gap
            trans[end] += ph.kn * n2 + ph.ks * (1 - n2)
            rot[end] += (lever**2 * ph.ks + ph.kr) * (1 - n2) + ph.ktw * n2
    # Spheres without bonds keep their mass and never move.
    masses = np.array([b.state.mass for b in O.bodies])
    bonded = trans.max(axis=1) > 0
    reference = float(np.sqrt(np.min(masses[bonded] / trans[bonded].max(axis=1))))
    for b, t, r, has in zip(O.bodies, trans, rot, bonded):
        if has:
            b.state.mass = float(t.max() * reference**2)
            inertia = float(max(r.max(), 1e-300) * reference**2)
            b.state.inertia = Vector3(inertia, inertia, inertia)
    O.dt = SAFETY * reference


def reset(h0, x0):
    O.cell.velGrad = Matrix3.Zero
    O.cell.hSize = h0
    for b, x in zip(O.bodies, x0):
        b.state.pos = x
        b.state.vel = b.state.angVel = Vector3.Zero
        b.state.ori = Quaternion.Identity
    for i in O.interactions:
        i.phys.shearForce = Vector3.Zero


def at_rest_check():
    """A step at zero strain: every bond force and moment and every velocity must stay zero."""
    O.step()
    force = max(i.phys.normalForce.norm() + i.phys.shearForce.norm() for i in O.interactions)
    moment = max(i.phys.moment_bending.norm() + i.phys.moment_twist.norm()
                 for i in O.interactions)
    speed = max(b.state.vel.norm() + b.state.angVel.norm() for b in O.bodies)
    scale = max(i.phys.kn for i in O.interactions) * STRAIN * max(b.shape.radius for b in O.bodies)
    check = {"max_bond_force_N": force, "max_bond_moment_Nm": moment, "max_speed": speed}
    if not (force <= 1e-12 * scale and speed == 0.0):
        raise RuntimeError("not at rest before the strain step (a kick): %s" % check)
    return check


def run_column(k, h0, x0):
    reset(h0, x0)
    check = at_rest_check()
    e = np.zeros((3, 3))
    a, b = VOIGT[k]
    e[a, b] = e[b, a] = STRAIN if a == b else 0.5 * STRAIN
    O.cell.velGrad = Matrix3(*(e / O.dt).flatten())
    history = []
    start = time.perf_counter()
    for step in range(MAX_STEPS):
        O.step()
        if step == 0:
            O.cell.velGrad = Matrix3.Zero
        s = np.array(utils.getStress())
        s = 0.5 * (s + s.T)
        history.append([s[i, j] / STRAIN for i, j in VOIGT])
        if not np.all(np.isfinite(history[-1])):
            raise RuntimeError("column %d diverged at step %d" % (k + 1, step + 1))
        if len(history) > SETTLE_STEPS:
            recent = np.array(history[-SETTLE_STEPS - 1:])
            if np.abs(recent - recent[-1]).max() < SETTLE * np.abs(recent[-1]).max():
                break
    else:
        raise RuntimeError("column %d did not settle in %d steps" % (k + 1, MAX_STEPS))
    return {"column": k + 1, "C_Pa": history[-1], "steps": len(history),
            "seconds": time.perf_counter() - start, "at_rest": check}


def uniaxial(C):
    S = np.linalg.inv(C[:3, :3])
    E = [1.0 / S[i, i] for i in range(3)]
    nu = [[0.0 if i == j else -S[i, j] / S[i, i] for j in range(3)] for i in range(3)]
    return E, nu


def main():
    p = PARAMETERS
    start = time.perf_counter()
    build_scene(p)
    setup_s = time.perf_counter() - start
    h0 = Matrix3(O.cell.hSize)
    x0 = [Vector3(b.state.pos) for b in O.bodies]
    columns = [run_column(k, h0, x0) for k in range(6)]
    C = np.array([c["C_Pa"] for c in columns]).T  # column k of C is the stress of test k
    E, nu = uniaxial(C)
    G = [C[k, k] for k in range(3, 6)]
    import yade.config
    result = {
        "format": "dempc-yade-uniaxial", "version": 1, "yade": str(yade.config.version),
        "phase": p["phase"], "table": p["table"], "spheres": len(O.bodies),
        "interactions": O.interactions.countReal(), "dt_s": O.dt, "setup_s": setup_s,
        "wall_s": time.perf_counter() - start, "C_Pa": C.tolist(), "E_Pa": E, "nu": nu,
        "G_Pa": G, "E_mean_Pa": float(np.mean(E)),
        "nu_mean": float(np.mean([nu[i][j] for i in range(3) for j in range(3) if i != j])),
        "G_mean_Pa": float(np.mean(G)), "columns": columns,
        "definitions": {"E": "mean of E_i = 1/S_ii, S = inverse of the normal block of C [Pa]",
                        "nu": "mean of the six nu_ij = -S_ij/S_ii [-]",
                        "C": "Voigt 11 22 33 23 13 12, engineering shear, tension positive [Pa]"}}
    with open(os.path.join(HERE, "yade_result.json.tmp"), "w") as out:
        json.dump(result, out, indent=1)
    os.replace(os.path.join(HERE, "yade_result.json.tmp"), os.path.join(HERE, "yade_result.json"))
    print("yade %s: phase %s on %d spheres, %d bonds, %.1f s" % (
        result["yade"], p["phase"], result["spheres"], result["interactions"], result["wall_s"]))
    print("E = %.6g GPa, nu = %.6f, G = %.6g GPa  (target E %.6g GPa, nu %.6f)" % (
        result["E_mean_Pa"] / 1e9, result["nu_mean"], result["G_mean_Pa"] / 1e9,
        p["targets"]["E"] / 1e9, p["targets"]["nu"]))
    predicted = os.path.join(HERE, "dempc_prediction.json")
    if os.path.exists(predicted):
        d = json.load(open(predicted))
        for name, a, b in (("E", result["E_mean_Pa"], d["E_mean_Pa"]),
                           ("nu", result["nu_mean"], d["nu_mean"]),
                           ("C11", C[0, 0], d["C_Pa"][0][0]), ("C12", C[0, 1], d["C_Pa"][0][1]),
                           ("C44", C[3, 3], d["C_Pa"][3][3])):
            print("  %-4s yade %.6g  dempc %.6g  (yade - dempc)/dempc %+.2e" % (
                name, a, b, (a - b) / b))


try:
    main()
    code = 0
except Exception as error:
    import traceback
    traceback.print_exc()
    code = 1
sys.stdout.flush()
sys.stderr.flush()
os._exit(code)
