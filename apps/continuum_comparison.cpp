// SPDX-License-Identifier: MIT
#include "apps/continuum_comparison.hpp"

#include <cmath>
#include <sstream>

#include "core/elasticity/elastic_tensor.hpp"
#include "core/elasticity/hashin_shtrikman.hpp"

namespace dem::app {
namespace {

bool same_moduli(const IsotropicModuli& a, const IsotropicModuli& b) {
  const auto close = [](double x, double y) {
    return std::abs(x - y) <= 1e-6 * std::max(std::abs(x), std::abs(y));
  };
  return close(a.E, b.E) && close(a.nu, b.nu);
}

// C11, C12, C44, lab-test E and nu of a tensor.
Eigen::Matrix<double, 5, 1> measures(const Matrix6d& C) {
  const Eigen::Vector3d c = cubic_means(C);
  const IsotropicModuli lab = lab_average(lab_tests(C));
  Eigen::Matrix<double, 5, 1> m;
  m << c[0], c[1], c[2], lab.E, lab.nu;
  return m;
}

}  // namespace

std::string compare_with_continuum(const ContinuumSeries& continuum,
                                   const std::vector<RveResult>& results, const RvePhases& phases,
                                   nlohmann::json& json) {
  std::ostringstream os;
  const bool pores = continuum.kind == "pore";
  if (!same_moduli(continuum.matrix, phases.matrix_moduli) ||
      (!pores && !same_moduli(continuum.inclusion, phases.inclusion_moduli))) {
    os << "  (the continuum table was made for other phase moduli: not compared)\n";
    json = {{"compared", false}};
    return os.str();
  }
  const char* names[5] = {"C11", "C12", "C44", "E", "nu"};
  os << "  DEM vs continuum (FFT " << continuum.scheme << ", extrapolated from "
     << continuum.resolutions.front() << "^3.." << continuum.resolutions.back()
     << "^3) at the geometric fraction: DEM / continuum - 1 (E, nu: lab tests of each C)\n";
  os << "    f        C11      C12      C44        E       nu\n";
  Eigen::Matrix<double, 5, 1> worst = Eigen::Matrix<double, 5, 1>::Zero(),
                              sum = Eigen::Matrix<double, 5, 1>::Zero();
  std::size_t count = 0;
  std::vector<double> bound_E, bound_nu;  // the continuum's own deviations from the bound
  nlohmann::json rows = nlohmann::json::array();
  char line[256];
  for (const RveResult& r : results) {
    const ContinuumPoint* p = continuum.at(r.spec.fraction);
    if (r.periodic.solution.cases != 6) {
      std::snprintf(line, sizeof line, "    %.3f  (normal load cases only: not compared)\n",
                    r.spec.fraction);
      os << line;
      continue;
    }
    if (!p) {
      std::snprintf(line, sizeof line, "    %.3f  (no continuum value at this fraction)\n",
                    r.spec.fraction);
      os << line;
      continue;
    }
    const Eigen::Matrix<double, 5, 1> d =
        measures(r.periodic.solution.C).cwiseQuotient(measures(p->C)).array() - 1.0;
    std::snprintf(line, sizeof line, "    %.3f  %+6.2f%%  %+6.2f%%  %+6.2f%%  %+6.2f%%  %+6.2f%%\n",
                  r.spec.fraction, 100 * d[0], 100 * d[1], 100 * d[2], 100 * d[3], 100 * d[4]);
    os << line;
    nlohmann::json row = {{"fraction", r.spec.fraction}};
    for (int k = 0; k < 5; ++k) row[names[k]] = d[k];
    rows.push_back(row);
    const HashinShtrikmanBounds& b = r.comparisons[0].bounds;
    const IsotropicModuli& bound = r.reference_is_upper ? b.upper : b.lower;
    const IsotropicModuli exact = lab_average(lab_tests(p->C));
    bound_E.push_back(relative_deviation(exact.E, bound.E));
    bound_nu.push_back(relative_deviation(exact.nu, bound.nu));
    worst = worst.cwiseMax(d.cwiseAbs());
    sum += d;
    ++count;
  }
  if (count > 0) {
    const Eigen::Matrix<double, 5, 1> mean = sum / static_cast<double>(count);
    std::snprintf(line, sizeof line,
                  "    max |.|%6.2f%%  %6.2f%%  %6.2f%%  %6.2f%%  %6.2f%%\n"
                  "    mean   %+6.2f%%  %+6.2f%%  %+6.2f%%  %+6.2f%%  %+6.2f%%\n",
                  100 * worst[0], 100 * worst[1], 100 * worst[2], 100 * worst[3], 100 * worst[4],
                  100 * mean[0], 100 * mean[1], 100 * mean[2], 100 * mean[3], 100 * mean[4]);
    os << line;
    for (int k = 0; k < 5; ++k) {
      json["max_abs"][names[k]] = worst[k];
      json["mean"][names[k]] = mean[k];
    }
    // What the exact answer itself scores on the paper's measure (Eq. 5-6): a DEM that matches
    // the continuum cannot deviate less from the bound than this.
    const DeviationSummary e = summarise(bound_E), n = summarise(bound_nu);
    const bool upper = results.front().reference_is_upper;
    std::snprintf(line, sizeof line,
                  "  continuum itself vs HS%s (lab tests, f geometric): E min / max / mean "
                  "%.2f / %.2f / %.2f %%, nu %.2f / %.2f / %.2f %%\n",
                  upper ? "+" : "-", 100 * e.min, 100 * e.max, 100 * e.mean, 100 * n.min,
                  100 * n.max, 100 * n.mean);
    os << line;
    json["continuum_vs_bound"] = {{"E", {{"min", e.min}, {"max", e.max}, {"mean", e.mean}}},
                                  {"nu", {{"min", n.min}, {"max", n.max}, {"mean", n.mean}}}};
  }
  json["compared"] = true;
  json["rows"] = rows;
  return os.str();
}

}  // namespace dem::app
