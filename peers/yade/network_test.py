# Yade side of `dempc bench --peer yade`: one bonded network, strained in one step, relaxed
# by NewtonIntegrator until its Love-Weber stress settles; per column of C the stress history.
# SPDX-License-Identifier: MIT
#
# Run as `yade -n -x -j THREADS network_test.py JOB.json` (written by apps/peer_yade.cpp).
# The job names the network file (layout in apps/peer_network.hpp), the columns and the
# settings; the result JSON (per column: at-rest check, stress history, wall time of every step)
# goes to job["result"]. The driver, not this script, compares with any reference.
#
# Kinematics and law (Yade 2023.02a): Ig2_Sphere_Sphere_ScGeom6D builds the geometry, with the
# contact point mid-gap (lever r + g/2, as dempc); Law2_ScGeom6D_CohFrictPhys_CohesionMoment gives
# Fn = kn (un - unp), incremental shear ks dus, bending kr and twist ktw on the total relative
# rotation. Every bond's kn, ks, kr, ktw is set from the file; adhesion is unlimited and the bond
# is not fragile, so the law stays linear elastic.
import json
import os
import struct
import sys
import time
import traceback

import numpy as np
from yade import utils

# Adhesions no test can reach: the law never enters its plastic branch.
UNLIMITED = 1e300


def read_network(path):
    raw = open(path, "rb").read()
    if raw[:8] != b"DEMPCNET":
        raise ValueError(path + ": not a dempc peer network (magic)")
    version, _, n, b = struct.unpack("<IIQQ", raw[8:32])
    if version != 1:
        raise ValueError("%s: network version %d, this script reads 1" % (path, version))
    offset = 32
    h = np.frombuffer(raw, "<f8", 9, offset).reshape(3, 3)
    offset += 72
    spheres = np.frombuffer(raw, "<f8", 4 * n, offset).reshape(n, 4)
    offset += 32 * n
    bonds = np.frombuffer(raw, "<f8", 9 * b, offset).reshape(b, 9)
    return h, spheres, bonds


def diagonal_stiffness(h, spheres, bonds):
    """Per sphere and axis, the diagonal of the bond stiffness (what GlobalStiffnessTimeStepper
    sums): translation kn n_k^2 + ks (1 - n_k^2); rotation (a^2 ks + kr)(1 - n_k^2) + ktw n_k^2,
    a = r + g/2 the lever of the sphere."""
    i = bonds[:, 0].astype(np.int64)
    j = bonds[:, 1].astype(np.int64)
    branch = spheres[j, :3] + bonds[:, 2:5] @ h.T - spheres[i, :3]
    length = np.linalg.norm(branch, axis=1)
    n2 = (branch / length[:, None]) ** 2
    half_gap = 0.5 * (length - spheres[i, 3] - spheres[j, 3])
    kn, ks, kr, ktw = bonds[:, 5], bonds[:, 6], bonds[:, 7], bonds[:, 8]
    count = len(spheres)
    trans = np.zeros((count, 3))
    rot = np.zeros((count, 3))
    for end, lever in ((i, spheres[i, 3] + half_gap), (j, spheres[j, 3] + half_gap)):
        for k in range(3):
            trans[:, k] += np.bincount(end, kn * n2[:, k] + ks * (1 - n2[:, k]), count)
            rot[:, k] += np.bincount(
                end, (lever**2 * ks + kr) * (1 - n2[:, k]) + ktw * n2[:, k], count)
    return trans, rot


def build_scene(job, h, spheres, bonds):
    O.periodic = True
    O.cell.hSize = Matrix3(*h.flatten())
    material = O.materials.append(CohFrictMat(young=1e9, poisson=0.25, density=job["density"],
                                              isCohesive=True, momentRotationLaw=True))
    ids = O.bodies.append([utils.sphere(tuple(s[:3]), s[3], material=material) for s in spheres])
    O.engines = [
        ForceResetter(),
        InteractionLoop(
            [Ig2_Sphere_Sphere_ScGeom6D(interactionDetectionFactor=job["detection_factor"],
                                        avoidGranularRatcheting=job["avoid_granular_ratcheting"])],
            [Ip2_CohFrictMat_CohFrictMat_CohFrictPhys()],
            [Law2_ScGeom6D_CohFrictPhys_CohesionMoment()]),
        NewtonIntegrator(damping=job["damping"], gravity=(0, 0, 0), label="newton"),
    ]
    trans, rot = diagonal_stiffness(h, spheres, bonds)
    masses = np.array([b.state.mass for b in O.bodies])
    inertia = np.array([b.state.inertia[0] for b in O.bodies])
    if job["density_scaling"]:
        # Yade's density scaling (GlobalStiffnessTimeStepper.densityScaling): every sphere gets
        # the same critical step; dt = safety * that step. Statics do not depend on masses.
        reference_dt = float(np.sqrt(np.min(masses / trans.max(axis=1))))
        masses = trans.max(axis=1) * reference_dt**2
        inertia = rot.max(axis=1) * reference_dt**2
        for b, m, i in zip(O.bodies, masses, inertia):
            b.state.mass = float(m)
            b.state.inertia = Vector3(i, i, i)
    critical = np.sqrt(np.minimum(masses / trans.max(axis=1), inertia / rot.max(axis=1)))
    O.dt = job["timestep_safety"] * float(critical.min())
    start = time.perf_counter()
    interactions = []
    for row in bonds:
        i, j = int(row[0]), int(row[1])
        inter = utils.createInteraction(ids[i], ids[j])
        expected = Vector3i(*[int(v) for v in row[2:5]])
        if inter.id1 != ids[i]:
            expected = -expected
        if inter.cellDist != expected:
            # createInteraction picks an image of its own, not always the nearest one; the bond's
            # image is dempc's. rest_state() recomputes the geometry with it before any force.
            inter.cellDist = expected
        interactions.append(inter)
        p = inter.phys
        p.normalAdhesion = p.shearAdhesion = UNLIMITED
        p.fragile = False
        p.unpMax = -1.0
        p.cohesionBroken = False
        p.initCohesion = False
        p.momentRotationLaw = True
        p.maxRollPl = p.maxTwistPl = -1.0  # negative: elastic moments (0 would be rigid-plastic)
    return time.perf_counter() - start, interactions


def set_stiffness(interactions, bonds, scale):
    for inter, row in zip(interactions, bonds):
        p = inter.phys
        p.kn, p.ks = scale * float(row[5]), scale * float(row[6])
        p.kr, p.ktw = scale * float(row[7]), scale * float(row[8])


def zero_forces(interactions):
    for inter in interactions:
        inter.phys.shearForce = inter.phys.normalForce = Vector3.Zero
        inter.phys.moment_bending = inter.phys.moment_twist = Vector3.Zero


def rest_state(h0, x0, interactions, bonds):
    """Cell and spheres back in their reference configuration at rest, and every bond's reference
    state set to it: unp = un (a bond across a gap starts at zero force, not in tension), zero
    shear force and moments; rotations are measured from the identity orientation the spheres
    were created with (ScGeom6D.initialOrientation1/2)."""
    O.cell.velGrad = Matrix3.Zero
    O.cell.hSize = h0
    for b, x in zip(O.bodies, x0):
        b.state.pos = x
        b.state.vel = b.state.angVel = Vector3.Zero
        b.state.ori = Quaternion.Identity
    # One live step with every stiffness zero recomputes the geometry at rest and produces no
    # force. (A step with the integrator dead would not do: in Yade 2023 NewtonIntegrator resets
    # the force container, so forces of a dead step stay and kick the first live one.)
    # The shear force is incremental (stored), so it is zeroed before that step too.
    set_stiffness(interactions, bonds, 0.0)
    zero_forces(interactions)
    O.step()
    set_stiffness(interactions, bonds, 1.0)
    zero_forces(interactions)
    for inter in interactions:
        inter.phys.unp = inter.geom.penetrationDepth
    # Check it: a live step at zero strain must leave every force, moment and velocity zero.
    O.step()
    force = max(O.forces.f(b.id).norm() for b in O.bodies)
    torque = max(O.forces.t(b.id).norm() for b in O.bodies)
    speed = max(b.state.vel.norm() + b.state.angVel.norm() for b in O.bodies)
    return {"max_force_N": force, "max_torque_Nm": torque, "max_speed": speed}


# Voigt order 11, 22, 33, 23, 13, 12; shear columns are engineering strains (gamma = 2 e_ij).
VOIGT = [(0, 0), (1, 1), (2, 2), (1, 2), (0, 2), (0, 1)]


def strain_matrix(column, strain):
    e = np.zeros((3, 3))
    a, b = VOIGT[column]
    if a == b:
        e[a, a] = strain
    else:
        e[a, b] = e[b, a] = 0.5 * strain
    return e


def column_of_stress(s, strain):
    sym = 0.5 * (s + s.transpose())
    return [sym[a, b] / strain for a, b in VOIGT]


def run_column(job, column, h0, x0, interactions, bonds):
    check = rest_state(h0, x0, interactions, bonds)
    strain = job["strain"]
    band = job["band"]
    e = strain_matrix(column, strain)
    # The strain in one step: velGrad = e/dt for one step (deferred by Yade to that step's
    # Newton, which moves positions and velocities homothetically), then zero.
    O.cell.velGrad = Matrix3(*(e / O.dt).flatten())
    history, step_s = [], []
    window = job["settle_steps"]
    for step in range(job["max_steps"]):
        start = time.perf_counter()
        O.step()
        step_s.append(time.perf_counter() - start)
        if step == 0:
            O.cell.velGrad = Matrix3.Zero
        c = column_of_stress(np.array(utils.getStress()), strain)
        if not np.all(np.isfinite(c)):
            raise RuntimeError("column %d diverged at step %d: the time step is beyond the "
                               "critical one (lower the timestep safety)" % (column + 1, step + 1))
        history.append(c)
        # Converged by Yade's own measure (not the reference): over the last `window` steps the
        # column moved by less than settle_fraction * band of its largest entry.
        if len(history) > window:
            recent = np.array(history[-window - 1:])
            spread = np.abs(recent - recent[-1]).max() / np.abs(recent[-1]).max()
            if spread < job["settle_fraction"] * band:
                break
    return {"column": column, "check": check, "history": history, "step_s": step_s}


def main():
    job = json.load(open(sys.argv[1]))
    t0 = time.perf_counter()
    h, spheres, bonds = read_network(job["network"])
    t_read = time.perf_counter() - t0
    interactions_s, interactions = build_scene(job, h, spheres, bonds)
    h0 = Matrix3(O.cell.hSize)
    x0 = [Vector3(b.state.pos) for b in O.bodies]
    setup_s = time.perf_counter() - t0
    columns = [run_column(job, k, h0, x0, interactions, bonds) for k in job["columns"]]
    result = {"format": "dempc-peer-yade-run", "version": 1, "yade": yade_version(),
              "spheres": len(spheres), "interactions": len(O.interactions), "dt": O.dt,
              "read_s": t_read, "interactions_s": interactions_s, "setup_s": setup_s,
              "columns": columns, "total_s": time.perf_counter() - t0}
    return result


def yade_version():
    import yade.config
    return str(getattr(yade.config, "version", "unknown"))


def write_result(path, doc):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(doc, f, allow_nan=False)
    os.replace(tmp, path)


if __name__ == "__main__" or True:  # yade -x runs the script with its own __name__
    result_path = json.load(open(sys.argv[1]))["result"]
    try:
        write_result(result_path, main())
        code = 0
    except Exception as error:  # report any failure to the driver in the result file
        traceback.print_exc()
        write_result(result_path, {"format": "dempc-peer-yade-run", "version": 1,
                                   "error": "%s: %s" % (type(error).__name__, error)})
        code = 1
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)
