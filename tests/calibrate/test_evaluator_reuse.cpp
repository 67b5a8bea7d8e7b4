// The evaluator keeps one bond network per gap: its results do not depend on what came before.
#include <catch2/catch.hpp>
#include <cstring>
#include <vector>

#include "calibrate/evaluator.hpp"
#include "calibrate_fixtures.hpp"

namespace {

using dem::calibrate::Evaluation;
using dem::calibrate::EvaluationPoint;
using dem::calibrate::Evaluator;
using dem::calibrate::EvaluatorOptions;
using dem::calibrate::PackingSource;

EvaluationPoint point(double E_star, double K_star, double gap_ratio) {
  EvaluationPoint p;
  p.material = {E_star, K_star, 1.0};
  p.gap_ratio = gap_ratio;
  p.cases = dem::LoadCases::all;
  return p;
}

bool same_bits(const dem::Matrix6d& a, const dem::Matrix6d& b) {
  return std::memcmp(a.data(), b.data(), sizeof(double) * 36) == 0;
}

}  // namespace

TEST_CASE("Evaluations on a kept network are bitwise fresh builds, whatever the order",
          "[calibrate][evaluator][restiffen][determinism]") {
  // Three materials at one gap, one at another gap in between (the network is rebuilt there and
  // then again for the first gap), and a wider gap last (forward: a new neighbour search;
  // backward: the first search, whose pairs the smaller gaps then filter).
  const std::vector<EvaluationPoint> points = {point(1e11, 5.7, 0.4), point(3e11, 2.0, 0.4),
                                               point(8e10, 9.0, 0.3), point(1e11, 12.0, 0.4),
                                               point(1e11, 5.7, 0.6)};
  Evaluator forward(PackingSource::memory(dem::calibrate::testing::test_packing()),
                    EvaluatorOptions{});
  Evaluator backward(PackingSource::memory(dem::calibrate::testing::test_packing()),
                     EvaluatorOptions{});
  std::vector<Evaluation> a, b(points.size());
  for (const EvaluationPoint& p : points) a.push_back(forward.evaluate(p));
  for (std::size_t k = points.size(); k-- > 0;) b[k] = backward.evaluate(points[k]);
  for (std::size_t k = 0; k < points.size(); ++k) {
    INFO("point " << k);
    CHECK(same_bits(a[k].C, b[k].C));
    CHECK(a[k].iterations == b[k].iterations);
    // And the same as homogenize() on a sample built from scratch.
    const dem::Homogenization fresh =
        dem::calibrate::testing::homogenize_test_packing(points[k].material, points[k].gap_ratio);
    CHECK(same_bits(a[k].C, fresh.solution.C));
  }
  CHECK(a[0].C(0, 0) != a[1].C(0, 0));  // the materials do matter
}
