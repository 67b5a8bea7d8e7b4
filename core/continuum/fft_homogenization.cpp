// SPDX-License-Identifier: MIT
#include "core/continuum/fft_homogenization.hpp"

#include <fftw3.h>

#include <cmath>
#include <complex>
#include <memory>
#include <sstream>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "core/types.hpp"

namespace dem {
namespace {

using Complex = std::complex<double>;
const double kSqrt2 = std::sqrt(2.0);

template <typename T>
struct FftwFree {
  void operator()(T* p) const { fftw_free(p); }
};
template <typename T>
using FftwArray = std::unique_ptr<T[], FftwFree<T>>;

template <typename T>
FftwArray<T> fftw_array(std::size_t count) {
  T* p = static_cast<T*>(fftw_malloc(sizeof(T) * count));
  if (!p) throw std::bad_alloc();
  return FftwArray<T>(p);
}

// Six-component fields stored component after component (each component contiguous, as the
// FFTs want them), Mandel components.
class GalerkinOperator {
 public:
  GalerkinOperator(const VoxelMaterials& voxels, FftScheme scheme)
      : voxels_(voxels),
        scheme_(scheme),
        n_(static_cast<std::size_t>(voxels.resolution)),
        points_(n_ * n_ * n_),
        half_(n_ / 2 + 1),
        modes_(n_ * n_ * half_),
        stress_(fftw_array<double>(6 * points_)),
        spectrum_(fftw_array<fftw_complex>(6 * modes_)) {
    const int n = voxels.resolution;
    // Plans are made once, serially; executing them on other arrays is thread-safe.
    forward_ = fftw_plan_dft_r2c_3d(n, n, n, stress_.get(), spectrum_.get(), FFTW_ESTIMATE);
    backward_ = fftw_plan_dft_c2r_3d(n, n, n, spectrum_.get(), stress_.get(), FFTW_ESTIMATE);
    if (!forward_ || !backward_) throw NumericalError("FFTW could not plan the transforms");
  }
  ~GalerkinOperator() {
    fftw_destroy_plan(forward_);
    fftw_destroy_plan(backward_);
  }
  GalerkinOperator(const GalerkinOperator&) = delete;
  GalerkinOperator& operator=(const GalerkinOperator&) = delete;

  std::size_t points() const { return points_; }

  // out = G[C : (uniform + strain)]: the compatible, zero-mean part of the stress of a strain
  // field (strain may be null: the uniform strain alone).
  void apply(const double* strain, double* out, const Vector6d& uniform = Vector6d::Zero()) {
    stress_of(strain, stress_.get(), uniform);
#pragma omp parallel for schedule(static)
    for (int c = 0; c < 6; ++c)
      fftw_execute_dft_r2c(forward_, stress_.get() + c * points_, spectrum_.get() + c * modes_);
    project();
#pragma omp parallel for schedule(static)
    for (int c = 0; c < 6; ++c)
      fftw_execute_dft_c2r(backward_, spectrum_.get() + c * modes_, out + c * points_);
    const double scale = 1.0 / static_cast<double>(points_);
#pragma omp parallel for schedule(static)
    for (long i = 0; i < static_cast<long>(6 * points_); ++i) out[i] *= scale;
  }

  // stress = C : (uniform + strain) per voxel.
  void stress_of(const double* strain, double* stress, const Vector6d& uniform = Vector6d::Zero()) {
    const std::size_t P = points_;
#pragma omp parallel for schedule(static)
    for (long v = 0; v < static_cast<long>(P); ++v) {
      Vector6d e;
      for (int c = 0; c < 6; ++c) e(c) = uniform(c) + (strain ? strain[c * P + v] : 0.0);
      const Vector6d s = voxels_.stiffness[voxels_.material[v]] * e;
      for (int c = 0; c < 6; ++c) stress[c * P + v] = s(c);
    }
  }

  double* scratch() { return stress_.get(); }

 private:
  double wave(std::size_t i) const {
    if (2 * i == n_) return 0.0;  // Nyquist: no sign, so no direction
    return i < n_ / 2 + 1 ? static_cast<double>(i) : static_cast<double>(i) - n_;
  }

  // Direction of the (discrete) gradient of mode (i, j, k); only its direction matters.
  Eigen::Vector3d direction(std::size_t i, std::size_t j, std::size_t k) const {
    if (scheme_ == FftScheme::spectral) return Eigen::Vector3d(wave(i), wave(j), wave(k));
    // Rotated finite differences (Willot 2015): k_d ~ sin(t_d) prod_{e != d} cos(t_e),
    // t = pi m / n, up to a complex factor common to the three components.
    const Eigen::Vector3d t = kPi / static_cast<double>(n_) * Eigen::Vector3d(i, j, k);
    const Eigen::Vector3d s = t.array().sin(), c = t.array().cos();
    return Eigen::Vector3d(s(0) * c(1) * c(2), c(0) * s(1) * c(2), c(0) * c(1) * s(2));
  }

  // Per mode: tau -> n ⊗ v + v ⊗ n - (n.tau.n) n ⊗ n, v = tau n, the orthogonal projection on
  // the compatible strains sym(n ⊗ a); the mean (and a mode with no direction) goes to zero.
  void project() {
    Complex* s = reinterpret_cast<Complex*>(spectrum_.get());
    const std::size_t M = modes_;
#pragma omp parallel for schedule(static)
    for (long m = 0; m < static_cast<long>(M); ++m) {
      const std::size_t k = m % half_, j = (m / half_) % n_, i = m / (half_ * n_);
      Eigen::Vector3d xi = direction(i, j, k);
      const double norm = xi.norm();
      if (norm < 1e-12) {
        for (int c = 0; c < 6; ++c) s[c * M + m] = 0.0;
        continue;
      }
      xi /= norm;
      Eigen::Matrix3cd t;
      const Complex a = s[3 * M + m] / kSqrt2, b = s[4 * M + m] / kSqrt2, c = s[5 * M + m] / kSqrt2;
      t << s[m], c, b, c, s[M + m], a, b, a, s[2 * M + m];
      const Eigen::Vector3cd v = t * xi.cast<Complex>();
      const Complex normal = xi.cast<Complex>().dot(v);
      Eigen::Matrix3cd r = xi.cast<Complex>() * v.transpose() + v * xi.cast<Complex>().transpose() -
                           normal * (xi * xi.transpose()).cast<Complex>();
      s[m] = r(0, 0);
      s[M + m] = r(1, 1);
      s[2 * M + m] = r(2, 2);
      s[3 * M + m] = kSqrt2 * r(1, 2);
      s[4 * M + m] = kSqrt2 * r(0, 2);
      s[5 * M + m] = kSqrt2 * r(0, 1);
    }
  }

  const VoxelMaterials& voxels_;
  FftScheme scheme_;
  std::size_t n_, points_, half_, modes_;
  FftwArray<double> stress_;
  FftwArray<fftw_complex> spectrum_;
  fftw_plan forward_ = nullptr, backward_ = nullptr;
};

double dot(const double* a, const double* b, std::size_t size) {
  return deterministic_sum(size, 1, [&](std::size_t i, double* acc) { acc[0] += a[i] * b[i]; })[0];
}

void check_options(const VoxelMaterials& voxels, const FftOptions& options) {
  if (voxels.resolution < 2 || voxels.resolution % 2 != 0) {
    std::ostringstream msg;
    msg << "resolution must be an even number of voxels >= 2, got " << voxels.resolution;
    throw InputError(msg.str());
  }
  if (!(options.tolerance > 0.0 && options.tolerance < 1.0))
    throw InputError("FFT tolerance must be in (0, 1)");
  if (options.max_iterations < 1) throw InputError("FFT max_iterations must be >= 1");
  std::array<bool, 6> seen{};
  for (int c : options.columns) {
    if (c < 0 || c > 5 || seen[c]) {
      std::ostringstream msg;
      msg << "FFT columns must be distinct Voigt indices 0..5, got " << c;
      throw InputError(msg.str());
    }
    seen[c] = true;
  }
}

}  // namespace

std::string to_string(FftScheme scheme) {
  switch (scheme) {
    case FftScheme::spectral:
      return "spectral";
    case FftScheme::rotated:
      return "rotated";
    case FftScheme::automatic:
      return "automatic";
  }
  return "unknown";
}

FftScheme fft_scheme_from_string(const std::string& name, const std::string& field) {
  if (name == "spectral") return FftScheme::spectral;
  if (name == "rotated") return FftScheme::rotated;
  if (name == "automatic") return FftScheme::automatic;
  throw InputError(field + ": unknown FFT scheme \"" + name +
                   "\" (allowed: \"spectral\", \"rotated\", \"automatic\")");
}

FftScheme resolved_scheme(const VoxelMaterials& voxels, FftScheme scheme) {
  if (scheme != FftScheme::automatic) return scheme;
  for (const Matrix6d& C : voxels.stiffness)
    if (C.isZero(0.0)) return FftScheme::rotated;
  return FftScheme::spectral;
}

FftHomogenization fft_homogenize(const VoxelMaterials& voxels, const FftOptions& options,
                                 const FftProgress& progress) {
  check_options(voxels, options);
  GalerkinOperator op(voxels, resolved_scheme(voxels, options.scheme));
  const std::size_t P = op.points(), size = 6 * P;
  // FFTW-aligned, like the arrays the plans were made on (the transforms write into q and r).
  const FftwArray<double> x = fftw_array<double>(size), r = fftw_array<double>(size),
                          p = fftw_array<double>(size), q = fftw_array<double>(size);
  FftHomogenization out;
  Matrix6d C_mandel = Matrix6d::Zero();
  for (int column : options.columns) {
    // Unit Voigt strain column -> Mandel strain (engineering shear 1 is Mandel 1/sqrt 2).
    Vector6d E = Vector6d::Zero();
    E(column) = column < 3 ? 1.0 : 1.0 / kSqrt2;
    // CG on G C G x = -G C E over compatible zero-mean fields, from x = 0.
    op.apply(nullptr, r.get(), E);
    for (std::size_t i = 0; i < size; ++i) {
      r[i] = -r[i];
      x[i] = 0.0;
      p[i] = r[i];
    }
    const double b_norm = std::sqrt(dot(r.get(), r.get(), size));
    double rr = b_norm * b_norm;
    int iteration = 0;
    double relative = 0.0;
    while (b_norm > 0.0 && (relative = std::sqrt(rr) / b_norm) > options.tolerance) {
      if (iteration == options.max_iterations) {
        std::ostringstream msg;
        msg << "FFT solver: no convergence in " << options.max_iterations
            << " iterations for strain column " << column << " (residual " << relative
            << ", tolerance " << options.tolerance << ")";
        throw NumericalError(msg.str());
      }
      op.apply(p.get(), q.get());
      const double alpha = rr / dot(p.get(), q.get(), size);
      for (std::size_t i = 0; i < size; ++i) {
        x[i] += alpha * p[i];
        r[i] -= alpha * q[i];
      }
      const double rr_next = dot(r.get(), r.get(), size);
      const double beta = rr_next / rr;
      rr = rr_next;
      for (std::size_t i = 0; i < size; ++i) p[i] = r[i] + beta * p[i];
      ++iteration;
      if (progress) progress(column, iteration, std::sqrt(rr) / b_norm);
    }
    op.stress_of(x.get(), op.scratch(), E);
    const double* stress = op.scratch();
    const std::vector<double> mean = deterministic_sum(P, 6, [&](std::size_t v, double* acc) {
      for (int c = 0; c < 6; ++c) acc[c] += stress[c * P + v];
    });
    for (int c = 0; c < 6; ++c) C_mandel(c, column) = mean[c] / static_cast<double>(P);
    out.iterations[column] = iteration;
    out.scheme = resolved_scheme(voxels, options.scheme);
    out.residual[column] = b_norm > 0.0 ? std::sqrt(rr) / b_norm : 0.0;
  }
  // Columns are Mandel stresses per unit Voigt strain: the shear rows to Voigt stresses.
  for (int row = 3; row < 6; ++row) C_mandel.row(row) /= kSqrt2;
  out.C = C_mandel;
  return out;
}

}  // namespace dem
