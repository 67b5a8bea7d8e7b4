// dempc export --to lammps: a BPM data file and an input running a periodic uniaxial test.
// SPDX-License-Identifier: MIT
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "apps/export_writers.hpp"
#include "core/error.hpp"

namespace dem::app {
namespace {

std::string format(const char* pattern, double a, double b = 0.0, double c = 0.0) {
  char text[256];
  std::snprintf(text, sizeof text, pattern, a, b, c);
  return text;
}

// LAMMPS data file, atom_style bpm/sphere ("atom-ID molecule-ID atom-type diameter density x y
// z"); to be unified with the `formats` branch's LAMMPS writer (atom_style sphere) at merge.
std::string data_file(const ExportPhase& phase, const Packing& packing) {
  const Eigen::Matrix3d& h = packing.cell.h();
  std::string out = "LAMMPS data file written by dempc export: phase " + phase.name +
                    ", atom_style bpm/sphere, units si\n\n";
  out += std::to_string(packing.x.size()) + " atoms\n1 atom types\n1 bond types\n\n";
  out += format("0 %.17g xlo xhi\n", h(0, 0));
  out += format("0 %.17g ylo yhi\n", h(1, 1));
  out += format("0 %.17g zlo zhi\n", h(2, 2));
  if (!h.isDiagonal(0.0)) out += format("%.17g %.17g %.17g xy xz yz\n", h(0, 1), h(0, 2), h(1, 2));
  out += "\nAtoms # bpm/sphere\n\n";
  char line[200];
  for (std::size_t p = 0; p < packing.x.size(); ++p) {
    std::snprintf(line, sizeof line, "%zu 1 1 %.17g %.17g %.17g %.17g %.17g\n", p + 1,
                  2.0 * packing.radius[p], kExportDensity, packing.x[p][0], packing.x[p][1],
                  packing.x[p][2]);
    out += line;
  }
  return out;
}

}  // namespace

ExportFiles lammps_export(const ExportPhase& phase, const Packing& packing) {
  const Eigen::Matrix3d& h = packing.cell.h();
  if (h(1, 0) != 0.0 || h(2, 0) != 0.0 || h(2, 1) != 0.0)
    throw InputError(
        "export --to lammps: the cell is not upper triangular (LAMMPS' triclinic box has edge a "
        "along x and edge b in the xy plane)");
  const LawPhase& lammps = phase.lammps_bpm.value();  // law checked by export_command
  const LammpsBondCoeff coeff = lammps_bond_coeff(lammps.law, lammps.material);
  const bool normalize = lammps.law.normalize;
  const double rmin = lammps.law.r_min, rmax = lammps.law.r_max;
  const double r_min = *std::min_element(packing.radius.begin(), packing.radius.end());
  const double r_max = *std::max_element(packing.radius.begin(), packing.radius.end());
  // Critical step of the stiffest bond on the lightest sphere, with 12 bonds: dt = 0.1 of
  // sqrt(m / (12 k)); with normalize the force is Kr (r - r0) / r0, stiffness Kr / r0.
  const double mass = kExportDensity * 4.0 / 3.0 * M_PI * std::pow(r_min, 3);
  const double stiffness = normalize ? coeff.Kr / std::max(rmin, 2.0 * r_min) : coeff.Kr;
  const double dt = 0.1 * std::sqrt(mass / (12.0 * stiffness));
  const double strain = 1e-6;
  std::string in =
      "# Written by dempc export: phase " + phase.name + " of " + phase.table +
      ", law lammps_bpm_rotational, on packing.data.\n"
      "# Needs LAMMPS >= 4 May 2022 built with the BPM package (atom_style bpm/sphere, bond_style\n"
      "# bpm/rotational, fix nve/bpm/sphere); Debian 12's LAMMPS (January 2022) predates it.\n"
      "# Run: lmp -in in.uniaxial. Periodic uniaxial test: strain " +
      format("%.3g", strain) +
      " along x by fix deform, lateral stresses held at zero\n"
      "# by fix press/berendsen, then E = sigma_xx / eps_xx and nu = -(eps_yy + eps_zz) / (2 "
      "eps_xx),\n# stress tension positive (sigma = -pressure, bond virial only).\n"
      "units           si\n"
      "dimension       3\n"
      "boundary        p p p\n"
      "atom_style      bpm/sphere\n"
      "special_bonds   lj 0.0 1.0 1.0 coul 0.0 1.0 1.0\n"
      "newton          on off\n" +
      format("comm_modify     vel yes cutoff %.17g\n", 1.2 * std::max(rmax, 2.0 * r_max)) +
      "read_data       packing.data extra/bond/per/atom 32 extra/special/per/atom 128\n" +
      format("neighbor        %.17g bin\n", 0.1 * r_min) +
      format("pair_style      zero %.17g\n", rmax) +
      "pair_coeff      * *\n"
      "bond_style      bpm/rotational" +
      (normalize ? " normalize yes" : "") +
      "\n"
      "# bond_coeff 1 Kr Ks Kt Kb, then breaking thresholds Fcr Fcs Tct Tcb never reached and\n"
      "# no bond damping (gnorm gslide groll gtwist): the relaxation is damped by fix viscous.\n" +
      format("bond_coeff      1 %.17g %.17g %.17g", coeff.Kr, coeff.Ks, coeff.Kt) +
      format(" %.17g 1e300 1e300 1e300 1e300 0 0 0 0\n", coeff.Kb) +
      format("create_bonds    many all all 1 %.17g %.17g\n", rmin, rmax) +
      "fix             integrate all nve/bpm/sphere\n" +
      format("fix             damping all viscous %.17g\n", 2.0 * std::sqrt(stiffness * mass)) +
      format("timestep        %.17g\n", dt) +
      "compute         p all pressure NULL virial\n"
      "variable        lx0 equal $(lx)\n"
      "variable        ly0 equal $(ly)\n"
      "variable        lz0 equal $(lz)\n"
      "variable        exx equal (lx-v_lx0)/v_lx0\n"
      "variable        eyy equal (ly-v_ly0)/v_ly0\n"
      "variable        ezz equal (lz-v_lz0)/v_lz0\n"
      "variable        sxx equal -c_p[1]\n"
      "thermo_style    custom step v_exx v_eyy v_ezz v_sxx c_p[2] c_p[3]\n"
      "thermo          1000\n" +
      format("fix             load all deform 1 x scale %.17g remap x\n", 1.0 + strain) +
      "# modulus: Berendsen's bulk-modulus estimate (its default 10 is for LJ units).\n"
      "fix             lateral all press/berendsen y 0.0 0.0 $(1000*dt) z 0.0 0.0 $(1000*dt) "
      "couple none dilate all" +
      format(" modulus %.17g\n", phase.E_target) +
      "run             20000\n"
      "unfix           load\n"
      "run             20000\n"
      "variable        E equal v_sxx/v_exx\n"
      "variable        nu equal -0.5*(v_eyy+v_ezz)/v_exx\n"
      "print           \"E = ${E} Pa, nu = ${nu} (phase " +
      phase.name + format(", targets E %.6g Pa, nu %.6f)\"\n", phase.E_target, phase.nu_target);
  return {{"packing.data", data_file(phase, packing)}, {"in.uniaxial", in}};
}

}  // namespace dem::app
