// VTK XML (.vtu) writers for spheres and bonds.
// SPDX-License-Identifier: MIT
#include "core/io/vtk_export.hpp"

#include <sstream>
#include <stdexcept>

#include "core/elasticity/voigt.hpp"
#include "core/io/json_fields.hpp"
#include "core/statics/bond_operator.hpp"

namespace dem {
namespace {

void open_grid(std::ostringstream& os, std::size_t points, std::size_t cells) {
  os << "<?xml version=\"1.0\"?>\n"
     << "<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
     << "  <UnstructuredGrid>\n"
     << "    <Piece NumberOfPoints=\"" << points << "\" NumberOfCells=\"" << cells << "\">\n";
}

void close_grid(std::ostringstream& os) {
  os << "    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
}

void cells_block(std::ostringstream& os, std::size_t cells, int points_per_cell, int vtk_type) {
  os << "      <Cells>\n        <DataArray type=\"Int64\" Name=\"connectivity\" "
        "format=\"ascii\">\n";
  for (std::size_t c = 0; c < cells * points_per_cell; ++c) os << c << (c % 12 == 11 ? "\n" : " ");
  os << "\n        </DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" "
        "format=\"ascii\">\n";
  for (std::size_t c = 0; c < cells; ++c)
    os << (c + 1) * points_per_cell << (c % 12 == 11 ? "\n" : " ");
  os << "\n        </DataArray>\n        <DataArray type=\"UInt8\" Name=\"types\" "
        "format=\"ascii\">\n";
  for (std::size_t c = 0; c < cells; ++c) os << vtk_type << (c % 24 == 23 ? "\n" : " ");
  os << "\n        </DataArray>\n      </Cells>\n";
}

void vector_array(std::ostringstream& os, const char* name, const std::vector<Eigen::Vector3d>& v) {
  os << "        <DataArray type=\"Float64\" Name=\"" << name
     << "\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const Eigen::Vector3d& a : v) os << a.x() << " " << a.y() << " " << a.z() << "\n";
  os << "        </DataArray>\n";
}

template <typename T>
void scalar_array(std::ostringstream& os, const char* type, const char* name,
                  const std::vector<T>& v) {
  os << "        <DataArray type=\"" << type << "\" Name=\"" << name << "\" format=\"ascii\">\n";
  for (std::size_t k = 0; k < v.size(); ++k) os << v[k] << (k % 8 == 7 ? "\n" : " ");
  os << "\n        </DataArray>\n";
}

std::vector<Eigen::Vector3d> scaled(double factor, const std::vector<Eigen::Vector3d>& v) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(v.size());
  for (const Eigen::Vector3d& a : v) out.push_back(factor * a);
  return out;
}

// The force on sphere i of each input bond in the state (G, w, theta), zero for the bonds of
// unloaded clusters: BondOperator::bond_forces in input order.
std::vector<Eigen::Vector3d> forces_by_input_bond(const BondOperator& op, std::size_t bond_count,
                                                  const Eigen::Matrix3d& G,
                                                  const std::vector<Eigen::Vector3d>& w,
                                                  const std::vector<Eigen::Vector3d>& theta) {
  std::vector<Eigen::Vector3d> f, m;
  op.bond_forces(G, w, theta, f, m);
  std::vector<Eigen::Vector3d> force(bond_count, Eigen::Vector3d::Zero());
  for (std::size_t b = 0; b < f.size(); ++b) {
    const BondOperator::InputBond input = op.input_bond(b);
    force[input.index] = input.reversed ? Eigen::Vector3d(-f[b]) : f[b];
  }
  return force;
}

}  // namespace

std::vector<std::string> write_vtk(const std::string& stem, const Packing& packing,
                                   const std::vector<int>& phase, const std::vector<char>& removed,
                                   const std::vector<Bond>& bonds,
                                   const std::vector<int>& bond_class,
                                   const NetworkTopology& topology, const StaticSolution& solution,
                                   const VtkExportOptions& options) {
  const std::size_t n = packing.x.size();
  if (phase.size() != n || (!removed.empty() && removed.size() != n) ||
      topology.component.size() != n ||
      (!bond_class.empty() && bond_class.size() != bonds.size())) {
    throw std::invalid_argument("write_vtk: per-sphere or per-bond arrays differ in size");
  }
  if (options.load_case < 0 || options.load_case >= solution.cases) {
    throw std::invalid_argument("write_vtk: load case not in the solution");
  }
  // The loaded-sphere numbering of the solution's fields is the operator's.
  const BondOperator op(packing.cell, packing.x, packing.radius, bonds, topology);
  std::vector<int> dof(n, -1);
  for (std::size_t s = 0; s < op.sphere_count(); ++s) dof[op.sphere_of(s)] = static_cast<int>(s);
  const Eigen::Matrix3d G = options.strain * voigt_unit_strain(options.load_case);
  if (solution.w[options.load_case].size() != op.sphere_count()) {
    throw std::invalid_argument("write_vtk: the solution does not belong to these bonds");
  }
  // The solution is for unit strain.
  const std::vector<Eigen::Vector3d> w = scaled(options.strain, solution.w[options.load_case]);
  const std::vector<Eigen::Vector3d> theta =
      scaled(options.strain, solution.theta[options.load_case]);

  std::vector<std::size_t> shown;
  for (std::size_t p = 0; p < n; ++p)
    if (removed.empty() || !removed[p]) shown.push_back(p);
  std::vector<Eigen::Vector3d> points, displacement;
  std::vector<double> radius;
  std::vector<int> phases, loaded;
  for (std::size_t p : shown) {
    points.push_back(packing.x[p]);
    radius.push_back(packing.radius[p]);
    phases.push_back(phase[p]);
    loaded.push_back(dof[p] >= 0 ? 1 : 0);
    displacement.push_back(G * packing.x[p] + (dof[p] >= 0 ? w[dof[p]] : Eigen::Vector3d::Zero()));
  }
  std::ostringstream sp;
  sp.precision(9);
  open_grid(sp, shown.size(), shown.size());
  sp << "      <PointData Scalars=\"radius\" Vectors=\"displacement\">\n";
  scalar_array(sp, "Float64", "radius", radius);
  scalar_array(sp, "Int32", "phase", phases);
  scalar_array(sp, "Int32", "loaded", loaded);
  vector_array(sp, "displacement", displacement);
  sp << "      </PointData>\n      <Points>\n";
  vector_array(sp, "position", points);
  sp << "      </Points>\n";
  cells_block(sp, shown.size(), 1, 1);
  close_grid(sp);

  const std::vector<Eigen::Vector3d> force = forces_by_input_bond(op, bonds.size(), G, w, theta);
  std::vector<Eigen::Vector3d> ends;
  std::vector<double> normal_force;
  for (std::size_t k = 0; k < bonds.size(); ++k) {
    const Bond& b = bonds[k];
    const Eigen::Vector3d l = packing.cell.branch(packing.x[b.i], packing.x[b.j], b.image);
    ends.push_back(packing.x[b.i]);
    ends.push_back(packing.x[b.i] + l);
    const bool loaded_bond = dof[b.i] >= 0 && dof[b.j] >= 0;
    normal_force.push_back(loaded_bond ? force[k].dot(l / l.norm()) : 0.0);
  }
  std::ostringstream bo;
  bo.precision(9);
  open_grid(bo, ends.size(), bonds.size());
  bo << "      <CellData Scalars=\"normal_force\" Vectors=\"force\">\n";
  scalar_array(bo, "Float64", "normal_force", normal_force);
  vector_array(bo, "force", force);
  if (!bond_class.empty()) scalar_array(bo, "Int32", "bond_class", bond_class);
  bo << "      </CellData>\n      <Points>\n";
  vector_array(bo, "position", ends);
  bo << "      </Points>\n";
  cells_block(bo, bonds.size(), 2, 3);
  close_grid(bo);

  const std::vector<std::string> paths = {stem + "_spheres.vtu", stem + "_bonds.vtu"};
  write_file_atomically(paths[0], sp.str());
  write_file_atomically(paths[1], bo.str());
  return paths;
}

}  // namespace dem
