// Inverse use of a surrogate: inputs in the box that make chosen outputs hit target values.
// SPDX-License-Identifier: MIT
#include "surrogate/model_inversion.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <set>
#include <stdexcept>
#include <string>

namespace dem::surrogate {

namespace {

constexpr double kStopCost = 1e-12;  // 0.5 |r|^2 in tolerance units: far inside convergence

/// The free inputs of a problem and the scaled coordinates of the fixed ones.
struct FreeInputs {
  std::vector<Eigen::Index> free;  // indices of the inputs solved for
  Eigen::VectorXd z_base;          // full z, fixed entries set, free entries 0

  Eigen::Index size() const { return static_cast<Eigen::Index>(free.size()); }

  Eigen::VectorXd full(const Eigen::VectorXd& u) const {
    Eigen::VectorXd z = z_base;
    for (Eigen::Index j = 0; j < size(); ++j) z[free[static_cast<std::size_t>(j)]] = u[j];
    return z;
  }
};

FreeInputs make_free_inputs(const PolynomialModel& model,
                            const std::vector<std::pair<std::size_t, double>>& fixed_inputs) {
  const InputSpace& space = model.inputs();
  const std::size_t d = space.size();
  FreeInputs result;
  result.z_base = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(d));
  std::vector<bool> is_fixed(d, false);
  for (const auto& [index, value] : fixed_inputs) {
    if (index >= d) {
      throw std::invalid_argument("invert: fixed input index " + std::to_string(index) +
                                  " but the model has " + std::to_string(d) + " inputs");
    }
    if (is_fixed[index]) {
      throw std::invalid_argument("invert: input " + std::to_string(index) + " ('" +
                                  space[index].name + "') is fixed twice");
    }
    is_fixed[index] = true;
    const double z = space.scaled(index, value);
    constexpr double kLimit = 1.0 + 2.0 * InputSpace::kTolerance;
    if (!(z >= -kLimit && z <= kLimit)) {
      throw OutOfDomain(index, space[index].name, value, space[index].lower, space[index].upper);
    }
    result.z_base[static_cast<Eigen::Index>(index)] = std::clamp(z, -1.0, 1.0);
  }
  for (std::size_t i = 0; i < d; ++i) {
    if (!is_fixed[i]) result.free.push_back(static_cast<Eigen::Index>(i));
  }
  return result;
}

Eigen::VectorXd clamp_to_box(const Eigen::VectorXd& u) { return u.cwiseMax(-1.0).cwiseMin(1.0); }

// Every point of an n^m grid with the given 1-D coordinates, in lexicographic order.
std::vector<Eigen::VectorXd> grid_points(Eigen::Index m, const std::vector<double>& coordinates) {
  std::vector<Eigen::VectorXd> points;
  std::vector<std::size_t> counter(static_cast<std::size_t>(m), 0);
  while (true) {
    Eigen::VectorXd u(m);
    for (Eigen::Index j = 0; j < m; ++j) u[j] = coordinates[counter[static_cast<std::size_t>(j)]];
    points.push_back(u);
    Eigen::Index j = m - 1;
    while (j >= 0 && ++counter[static_cast<std::size_t>(j)] == coordinates.size()) {
      counter[static_cast<std::size_t>(j)] = 0;
      --j;
    }
    if (j < 0) break;
  }
  return points;
}

/// Weighted residual r = w .* (f_targets(z(u)) - t) and its Jacobian with respect to u.
class Residual {
 public:
  Residual(const PolynomialModel& model, const FreeInputs& free,
           const std::vector<std::size_t>& outputs, const Eigen::VectorXd& targets,
           const Eigen::VectorXd& weights)
      : model_(model), free_(free), outputs_(outputs), targets_(targets), weights_(weights) {}

  void evaluate(const Eigen::VectorXd& u, Eigen::VectorXd* r, Eigen::MatrixXd* jacobian) const {
    Eigen::VectorXd value;
    Eigen::MatrixXd jz;
    model_.evaluate_scaled(free_.full(u), &value, jacobian ? &jz : nullptr);
    const auto q = static_cast<Eigen::Index>(outputs_.size());
    r->resize(q);
    if (jacobian) jacobian->resize(q, free_.size());
    for (Eigen::Index k = 0; k < q; ++k) {
      const auto o = static_cast<Eigen::Index>(outputs_[static_cast<std::size_t>(k)]);
      (*r)[k] = weights_[k] * (value[o] - targets_[k]);
      if (jacobian) {
        for (Eigen::Index j = 0; j < free_.size(); ++j) {
          (*jacobian)(k, j) = weights_[k] * jz(o, free_.free[static_cast<std::size_t>(j)]);
        }
      }
    }
  }

  double cost(const Eigen::VectorXd& u) const {
    Eigen::VectorXd r;
    evaluate(u, &r, nullptr);
    return 0.5 * r.squaredNorm();
  }

 private:
  const PolynomialModel& model_;
  const FreeInputs& free_;
  const std::vector<std::size_t>& outputs_;
  const Eigen::VectorXd& targets_;
  const Eigen::VectorXd& weights_;
};

struct LocalResult {
  Eigen::VectorXd u;
  double cost = 0.0;
  int iterations = 0;
};

// Bounded Levenberg-Marquardt on 0.5 |r(u)|^2 over u in [-1, 1]^m.
LocalResult levenberg_marquardt(const Residual& residual, Eigen::VectorXd u, int max_iterations) {
  const Eigen::Index m = u.size();
  Eigen::VectorXd r;
  Eigen::MatrixXd jacobian;
  residual.evaluate(u, &r, &jacobian);
  double cost = 0.5 * r.squaredNorm();
  double lambda = 1e-3;
  int iteration = 0;
  for (; iteration < max_iterations && cost > kStopCost; ++iteration) {
    const Eigen::VectorXd gradient = jacobian.transpose() * r;
    // Hold inputs that sit on a bound and would be pushed through it.
    std::vector<Eigen::Index> active;
    for (Eigen::Index j = 0; j < m; ++j) {
      const bool is_blocked =
          (u[j] <= -1.0 && gradient[j] > 0.0) || (u[j] >= 1.0 && gradient[j] < 0.0);
      if (!is_blocked) active.push_back(j);
    }
    if (active.empty()) break;  // a corner that is a constrained minimum
    const auto a = static_cast<Eigen::Index>(active.size());
    Eigen::MatrixXd j_active(jacobian.rows(), a);
    Eigen::VectorXd g_active(a);
    for (Eigen::Index c = 0; c < a; ++c) {
      j_active.col(c) = jacobian.col(active[static_cast<std::size_t>(c)]);
      g_active[c] = gradient[active[static_cast<std::size_t>(c)]];
    }
    if (g_active.cwiseAbs().maxCoeff() <= 1e-15 * (1.0 + cost)) break;  // stationary
    const Eigen::MatrixXd normal = j_active.transpose() * j_active;
    // Levenberg damping lambda * max_j H_jj * I. The unknowns are already scaled to [-1, 1], and
    // Marquardt's diag(H) would leave an input near a stationary line of f (H_jj -> 0) undamped:
    // its steps overshoot, lambda grows and the other inputs freeze.
    const double scaling = std::max(normal.diagonal().maxCoeff(), 1e-300);

    bool is_accepted = false;
    Eigen::VectorXd u_trial, r_trial;
    Eigen::MatrixXd jacobian_trial;
    double cost_trial = cost;
    while (lambda <= 1e16) {
      Eigen::MatrixXd damped = normal;
      damped.diagonal().array() += lambda * scaling;
      const Eigen::VectorXd step = damped.ldlt().solve(-g_active);
      u_trial = u;
      for (Eigen::Index c = 0; c < a; ++c) u_trial[active[static_cast<std::size_t>(c)]] += step[c];
      u_trial = clamp_to_box(u_trial);
      residual.evaluate(u_trial, &r_trial, &jacobian_trial);
      cost_trial = 0.5 * r_trial.squaredNorm();
      if (cost_trial < cost) {
        is_accepted = true;
        lambda = std::max(lambda * 0.3, 1e-12);
        break;
      }
      lambda *= 10.0;
    }
    if (!is_accepted) break;  // no descent at any damping: a (constrained) local minimum
    const double decrease = cost - cost_trial;
    const double step_size = (u_trial - u).cwiseAbs().maxCoeff();
    u = u_trial;
    r = r_trial;
    jacobian = jacobian_trial;
    cost = cost_trial;
    if (decrease <= 1e-15 * cost && step_size <= 1e-13) break;
  }
  return {u, cost, iteration};
}

// Minimises sign * f_output over u in [-1, 1]^m by projected gradient descent with
// Barzilai-Borwein steps and Armijo backtracking along the projection arc.
Eigen::VectorXd projected_descent(const PolynomialModel& model, const FreeInputs& free,
                                  std::size_t output, double sign, Eigen::VectorXd u) {
  const auto o = static_cast<Eigen::Index>(output);
  auto objective = [&](const Eigen::VectorXd& v, Eigen::VectorXd* gradient) {
    Eigen::VectorXd value;
    Eigen::MatrixXd jz;
    model.evaluate_scaled(free.full(v), &value, gradient ? &jz : nullptr);
    if (gradient) {
      gradient->resize(free.size());
      for (Eigen::Index j = 0; j < free.size(); ++j) {
        (*gradient)[j] = sign * jz(o, free.free[static_cast<std::size_t>(j)]);
      }
    }
    return sign * value[o];
  };
  Eigen::VectorXd gradient;
  double f = objective(u, &gradient);
  double alpha = 0.1 / std::max(gradient.cwiseAbs().maxCoeff(), 1e-300);
  for (int iteration = 0; iteration < 500; ++iteration) {
    if ((clamp_to_box(u - gradient) - u).cwiseAbs().maxCoeff() <= 1e-13) break;  // KKT point
    bool is_accepted = false;
    Eigen::VectorXd u_new, gradient_new;
    double f_new = f;
    for (int halving = 0; halving < 60; ++halving, alpha *= 0.5) {
      u_new = clamp_to_box(u - alpha * gradient);
      f_new = objective(u_new, nullptr);
      if (f_new <= f + 1e-4 * gradient.dot(u_new - u) && f_new < f) {
        is_accepted = true;
        break;
      }
    }
    if (!is_accepted) break;
    objective(u_new, &gradient_new);
    const Eigen::VectorXd s = u_new - u, y = gradient_new - gradient;
    alpha = s.dot(y) > 0.0 ? s.squaredNorm() / s.dot(y)
                           : 0.1 / std::max(gradient_new.cwiseAbs().maxCoeff(), 1e-300);
    u = u_new;
    gradient = gradient_new;
    f = f_new;
  }
  return u;
}

void check_output_index(const PolynomialModel& model, std::size_t output) {
  if (output >= model.output_count()) {
    throw std::invalid_argument("invert: output index " + std::to_string(output) +
                                " but the model has " + std::to_string(model.output_count()) +
                                " outputs");
  }
}

OutputRange range_over_box(const PolynomialModel& model, const FreeInputs& free, std::size_t output,
                           int grid_points_total) {
  const Eigen::Index m = free.size();
  const auto o = static_cast<Eigen::Index>(output);
  OutputRange range;
  range.output = output;
  auto value_at = [&](const Eigen::VectorXd& u) {
    Eigen::VectorXd value;
    model.evaluate_scaled(free.full(u), &value, nullptr);
    return value[o];
  };
  Eigen::VectorXd u_min = Eigen::VectorXd::Zero(m), u_max = Eigen::VectorXd::Zero(m);
  if (m == 0) {
    range.min = range.max = value_at(u_min);
  } else {
    const double per_axis =
        std::pow(static_cast<double>(grid_points_total), 1.0 / static_cast<double>(m));
    const int n = std::clamp(static_cast<int>(std::floor(per_axis + 1e-9)), 3, 101);
    std::vector<double> coordinates(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) coordinates[static_cast<std::size_t>(i)] = -1.0 + 2.0 * i / (n - 1);
    range.min = std::numeric_limits<double>::infinity();
    range.max = -std::numeric_limits<double>::infinity();
    for (const Eigen::VectorXd& u : grid_points(m, coordinates)) {
      const double v = value_at(u);
      if (v < range.min) range.min = v, u_min = u;
      if (v > range.max) range.max = v, u_max = u;
    }
    u_min = projected_descent(model, free, output, 1.0, u_min);
    u_max = projected_descent(model, free, output, -1.0, u_max);
    range.min = std::min(range.min, value_at(u_min));
    range.max = std::max(range.max, value_at(u_max));
  }
  range.argmin = model.inputs().from_scaled(free.full(u_min));
  range.argmax = model.inputs().from_scaled(free.full(u_max));
  return range;
}

}  // namespace

OutputRange reachable_range(const PolynomialModel& model, std::size_t output,
                            const std::vector<std::pair<std::size_t, double>>& fixed_inputs,
                            int grid_points) {
  check_output_index(model, output);
  if (grid_points < 1) throw std::invalid_argument("reachable_range: grid_points must be >= 1");
  return range_over_box(model, make_free_inputs(model, fixed_inputs), output, grid_points);
}

InversionResult invert(const PolynomialModel& model, const InversionTarget& target,
                       const InversionOptions& options) {
  const auto q = static_cast<Eigen::Index>(target.outputs.size());
  if (q == 0) throw std::invalid_argument("invert: no target outputs");
  if (target.values.size() != q) {
    throw std::invalid_argument("invert: " + std::to_string(q) + " target outputs but " +
                                std::to_string(target.values.size()) + " target values");
  }
  std::set<std::size_t> seen;
  for (std::size_t output : target.outputs) {
    check_output_index(model, output);
    if (!seen.insert(output).second) {
      throw std::invalid_argument("invert: output " + std::to_string(output) + " targeted twice");
    }
  }
  if (!target.values.allFinite()) {
    throw std::invalid_argument("invert: a target value is NaN or inf");
  }
  if (!(options.relative_tolerance > 0.0) || !std::isfinite(options.relative_tolerance) ||
      options.starts_per_dimension < 1 || options.max_iterations < 0 ||
      options.range_grid_points < 1) {
    throw std::invalid_argument(
        "invert: options need relative_tolerance > 0, starts_per_dimension >= 1, "
        "max_iterations >= 0 and range_grid_points >= 1");
  }
  const FreeInputs free = make_free_inputs(model, target.fixed_inputs);

  Eigen::VectorXd weights(q);
  for (Eigen::Index k = 0; k < q; ++k) {
    const OutputReport& report =
        model.report().outputs[target.outputs[static_cast<std::size_t>(k)]];
    double scale = std::max(std::abs(target.values[k]), report.training_max - report.training_min);
    if (!(scale > 0.0)) scale = 1.0;  // constant output 0 and target 0: any unit will do
    weights[k] = 1.0 / (options.relative_tolerance * scale);
  }
  const Residual residual(model, free, target.outputs, target.values, weights);

  // Start grid, nearest the centre first (stable, hence deterministic).
  const int n = options.starts_per_dimension;
  std::vector<double> coordinates(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) coordinates[static_cast<std::size_t>(i)] = (2.0 * i + 1.0) / n - 1.0;
  std::vector<Eigen::VectorXd> starts = grid_points(free.size(), coordinates);
  std::stable_sort(starts.begin(), starts.end(),
                   [](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
                     return a.squaredNorm() < b.squaredNorm();
                   });

  InversionResult result;
  LocalResult best;
  best.cost = std::numeric_limits<double>::infinity();
  for (const Eigen::VectorXd& start : starts) {
    const LocalResult local = levenberg_marquardt(residual, start, options.max_iterations);
    ++result.starts;
    result.iterations += local.iterations;
    if (local.cost < best.cost) best = local;
    Eigen::VectorXd r;
    residual.evaluate(local.u, &r, nullptr);
    if (r.cwiseAbs().maxCoeff() <= 1.0) break;  // converged: take the first such start
  }

  const auto finish = [&](const Eigen::VectorXd& u) {
    Eigen::VectorXd r;
    residual.evaluate(u, &r, nullptr);
    result.scaled_residual = r.size() ? r.cwiseAbs().maxCoeff() : 0.0;
    result.converged = result.scaled_residual <= 1.0;
    result.inputs = model.inputs().from_scaled(free.full(u));
    // Report the model at the returned inputs (what a caller re-evaluating them will get).
    const Eigen::VectorXd all_values = model.value(result.inputs);
    result.values.resize(q);
    for (Eigen::Index k = 0; k < q; ++k) {
      result.values[k] =
          all_values[static_cast<Eigen::Index>(target.outputs[static_cast<std::size_t>(k)])];
    }
    result.residual = result.values - target.values;
  };
  finish(best.u);

  if (!result.converged) {
    // The extremes of the targeted outputs are the natural compromises for a target beyond
    // reach (Gauss-Newton crawls towards a maximum of f where J -> 0), so they compete too.
    std::vector<Eigen::VectorXd> extremes;
    for (Eigen::Index k = 0; k < q; ++k) {
      const std::size_t output = target.outputs[static_cast<std::size_t>(k)];
      result.reachable.push_back(range_over_box(model, free, output, options.range_grid_points));
      for (const Eigen::VectorXd* x :
           {&result.reachable.back().argmin, &result.reachable.back().argmax}) {
        Eigen::VectorXd u(free.size());
        for (Eigen::Index j = 0; j < free.size(); ++j) {
          u[j] = model.inputs().to_scaled(*x)[free.free[static_cast<std::size_t>(j)]];
        }
        extremes.push_back(u);
      }
    }
    bool is_improved = false;
    for (const Eigen::VectorXd& start : extremes) {
      const double cost_here = residual.cost(start);
      LocalResult local = levenberg_marquardt(residual, start, options.max_iterations);
      ++result.starts;
      result.iterations += local.iterations;
      if (cost_here < local.cost) local = {start, cost_here, local.iterations};
      if (local.cost < best.cost) best = local, is_improved = true;
    }
    if (is_improved) finish(best.u);
    if (result.converged) {
      result.reachable.clear();  // an extreme led to a solution after all
      return result;
    }
    for (Eigen::Index k = 0; k < q; ++k) {
      OutputRange& range = result.reachable[static_cast<std::size_t>(k)];
      if (result.values[k] < range.min) range.min = result.values[k], range.argmin = result.inputs;
      if (result.values[k] > range.max) range.max = result.values[k], range.argmax = result.inputs;
    }
  }
  return result;
}

}  // namespace dem::surrogate
