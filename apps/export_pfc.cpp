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
    throw InputError("export --to pfc: the packing's cell is not orthogonal (PFC's periodic "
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
      number(law.gap_ratio) +
      " * mean radius = " + number(gap) +
      " m.\n"
      "# Periodic uniaxial test: strain along x at a constant rate with the lateral stresses\n"
      "# servo-held at zero; E = sigma_xx / eps_xx, nu = -(eps_yy + eps_zz) / (2 eps_xx).\n"
      "import csv\n"
      "import itasca as it\n"
      "\n"
      "EMOD = " + number(law.E_star) + "  # E* [Pa]\n"
      "KRATIO = " + number(law.K_star) + "  # K* = k_n / k_s [-]\n"
      "RMUL = " + number(law.radius_factor) + "  # flat-joint radius multiplier [-]\n"
      "GAP = " + number(gap) + "  # bond gap [m]\n"
      "DENSITY = " + number(kExportDensity) + "  # [kg/m^3]; statics do not depend on it\n"
      "BOX = (" + number(h(0, 0)) + ", " + number(h(1, 1)) + ", " + number(h(2, 2)) +
      ")  # periodic cell [m]\n"
      "STRAIN = 1e-5\n"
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
      "# Uniaxial test: domain strain rate along x, lateral domain stresses servo-held at zero.\n"
      "it.command('model domain strain-rate ({} 0 0) (0 0 0) (0 0 0)'.format(STRAIN / 1000.0))\n"
      "it.command('model domain servo yy 0 zz 0')\n"
      "it.command('model cycle 1000')\n"
      "it.command('model domain strain-rate (0 0 0) (0 0 0) (0 0 0)')\n"
      "it.command('model solve ratio-average 1e-7')\n"
      "s = it.domain_stress() if hasattr(it, 'domain_stress') else None\n"
      "e = it.domain_strain() if hasattr(it, 'domain_strain') else None\n"
      "if s is not None and e is not None:\n"
      "    print('E = {} Pa, nu = {}'.format(s[0][0] / e[0][0],\n"
      "                                      -0.5 * (e[1][1] + e[2][2]) / e[0][0]))\n"
      "print('targets: E = " + number(phase.E_target) + " Pa, nu = " + number(phase.nu_target) +
      "')\n";
  return {{"balls.csv", csv}, {"uniaxial_pfc.py", script}};
}

}  // namespace dem::app
