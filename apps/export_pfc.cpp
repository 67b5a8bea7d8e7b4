// dempc export --to pfc: the balls as CSV and a PFC 7/9 Python script with the flat-joint cmat.
// SPDX-License-Identifier: MIT
#include <cstdio>

#include "apps/export_writers.hpp"
#include "core/error.hpp"
#include "core/network/bond_network.hpp"

namespace dem::app {
namespace {

std::string number(double value) {
  char text[64];
  std::snprintf(text, sizeof text, "%.17g", value);
  return text;
}

}  // namespace

ExportFiles pfc_export(const ExportPhase& phase, const Packing& packing) {
  const Eigen::Matrix3d& h = packing.cell.h();
  if (!h.isDiagonal(0.0))
    throw InputError(
        "export --to pfc: the packing's cell is not orthogonal (PFC's periodic "
        "domain is a box)");
  const FlatJointLaw& law = phase.flat_joint.value();  // law checked by export_command
  // dempc bonds where the surface gap <= gap_ratio * MEAN radius; PFC's bond gap is a length.
  const double gap = law.gap_ratio * mean_radius(packing);
  // PFC ball export CSV (id, x, y, z, radius); to be unified with the `formats` branch.
  const std::string csv = "id,x,y,z,radius\n" + sphere_rows(packing, ",", true);
  const std::string script =
      "# Written by dempc export: phase " + phase.name + " of " + phase.table +
      ", law flat_joint (elastic part), for PFC 7/9 (Python, itasca module).\n"
      "# Run inside PFC3D: program call 'uniaxial_pfc.py' (balls.csv next to it).\n"
      "# dempc's law: k_n = emod / (R1 + R2) per area, k_s = k_n / kratio, flat-joint radius\n"
      "# fj_rmul * min(R1, R2), bonds where the surface gap <= " +
      number(law.gap_ratio) + " * mean radius = " + number(gap) +
      " m.\n"
      "# Periodic uniaxial test, strain controlled. Not run or checked against PFC here (no PFC\n"
      "# licence): check the domain strain-rate, measure and solve commands and the stress sign\n"
      "# (taken tension positive) in your PFC version's manual. For each normal axis\n"
      "# the periodic domain is strained by STRAIN at a constant rate, the balls relaxed, and a\n"
      "# measurement sphere covering the cell gives the stress (tension positive); column k of\n"
      "# the normal block of C = stress / STRAIN. E_i = 1/S_ii, nu_ij = -S_ij/S_ii with S the\n"
      "# inverse of that block (dempc's definitions: lateral stresses and shear strains zero).\n"
      "import csv\n"
      "import numpy as np\n"
      "import itasca as it\n"
      "\n"
      "EMOD = " +
      number(law.E_star) +
      "  # E* [Pa]\n"
      "KRATIO = " +
      number(law.K_star) +
      "  # K* = k_n / k_s [-]\n"
      "RMUL = " +
      number(law.radius_factor) +
      "  # flat-joint radius multiplier [-]\n"
      "GAP = " +
      number(gap) +
      "  # bond gap [m]\n"
      "DENSITY = " +
      number(kExportDensity) +
      "  # [kg/m^3]; statics do not depend on it\n"
      "BOX = (" +
      number(h(0, 0)) + ", " + number(h(1, 1)) + ", " + number(h(2, 2)) +
      ")  # periodic cell [m]\n"
      "STRAIN = 1e-6  # per test [-]\n"
      "CYCLES = 1000  # cycles over which the strain is applied\n"
      "\n"
      "it.command('model new')\n"
      "it.command('model large-strain off')\n"
      "it.command('model domain extent 0 {} 0 {} 0 {} condition periodic'.format(*BOX))\n"
      "with open('balls.csv') as f:\n"
      "    for row in csv.DictReader(f):\n"
      "        it.command('ball create id {} position ({},{},{}) radius {}'.format(\n"
      "            row['id'], row['x'], row['y'], row['z'], row['radius']))\n"
      "it.command('ball attribute density {}'.format(DENSITY))\n"
      "it.command('contact cmat default model flatjoint method deformability emod {} kratio {} '\n"
      "           'property fj_rmul {} proximity {}'.format(EMOD, KRATIO, RMUL, GAP))\n"
      "it.command('model clean')\n"
      "it.command('contact method bond gap {}'.format(GAP))\n"
      "it.command('model mechanical timestep scale')\n"
      "it.command('model save \"bonded\"')\n"
      "C = np.zeros((3, 3))\n"
      "for k, axis in enumerate('xyz'):\n"
      "    it.command('model restore \"bonded\"')\n"
      "    it.command('measure create id 1 position ({} {} {}) radius {}'.format(\n"
      "        BOX[0] / 2, BOX[1] / 2, BOX[2] / 2, 0.45 * min(BOX)))\n"
      "    rate = [0.0, 0.0, 0.0]\n"
      "    rate[k] = STRAIN / (CYCLES * it.timestep())\n"
      "    it.command('model domain strain-rate ({} 0 0) (0 {} 0) (0 0 {})'.format(*rate))\n"
      "    it.command('model cycle {}'.format(CYCLES))\n"
      "    it.command('model domain strain-rate (0 0 0) (0 0 0) (0 0 0)')\n"
      "    it.command('model solve ratio-average 1e-8')\n"
      "    sigma = np.array(it.measure.find(1).stress())\n"
      "    C[:, k] = np.diag(sigma) / STRAIN\n"
      "S = np.linalg.inv(C)\n"
      "E = [1.0 / S[i, i] for i in range(3)]\n"
      "nu = [-S[i, j] / S[i, i] for i in range(3) for j in range(3) if i != j]\n"
      "print('E = {} Pa, nu = {} (means over the axes)'.format(np.mean(E), np.mean(nu)))\n"
      "print('targets: E = " +
      number(phase.E_target) + " Pa, nu = " + number(phase.nu_target) + "')\n";
  return {{"balls.csv", csv}, {"uniaxial_pfc.py", script}};
}

}  // namespace dem::app
