#include "models/eval_metrics.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <stdexcept>

using namespace xmogen;

namespace {

torch::Tensor gaussian(int64_t n, int64_t d, uint64_t seed) {
  torch::manual_seed(seed);
  return torch::randn({n, d}, torch::kFloat64);
}

// tr sqrtm(S1 S2) by an independent route: the eigenvalues of the (non-symmetric) product S1 S2
// are real and >= 0 for PSD S1, S2; sum their square roots.
double traceSqrtOfProduct(const torch::Tensor& s1, const torch::Tensor& s2) {
  const torch::Tensor ev = torch::linalg::eigvals(torch::matmul(s1, s2));
  return torch::real(ev).clamp_min(0).sqrt().sum().item<double>();
}

}  // namespace

TEST_CASE("FID of a set with itself is 0", "[eval_metrics]") {
  const torch::Tensor a = gaussian(300, 16, 1) * 3 + 2;
  CHECK(frechetDistance(a, a) == Approx(0).margin(1e-6));
  // float32 input is read as float64 too.
  CHECK(frechetDistance(a.to(torch::kFloat32), a.to(torch::kFloat32)) == Approx(0).margin(1e-6));
}

TEST_CASE("FID of two diagonal Gaussians equals the closed form", "[eval_metrics]") {
  const torch::Tensor mu1 = torch::tensor({0.0, 1.0, -2.0, 0.5}, torch::kFloat64);
  const torch::Tensor mu2 = torch::tensor({1.0, 1.0, 0.0, 0.5}, torch::kFloat64);
  const torch::Tensor v1 = torch::tensor({1.0, 4.0, 0.25, 2.0}, torch::kFloat64);
  const torch::Tensor v2 = torch::tensor({4.0, 1.0, 0.25, 0.5}, torch::kFloat64);
  // |mu1 - mu2|^2 + sum(v1 + v2 - 2 sqrt(v1 v2)) = 5 + (1 + 1 + 0 + 0.5) = 7.5
  const double closed = 7.5;
  CHECK(frechetDistance(mu1, torch::diag(v1), mu2, torch::diag(v2)) == Approx(closed).margin(1e-9));
  // From samples of those Gaussians: 40000 rows each; the estimate's spread is about
  // sqrt(sum 2 v^2 (...)/N) ~ 0.05, so 0.25 is five of those.
  torch::manual_seed(7);
  const torch::Tensor a = torch::randn({40000, 4}, torch::kFloat64) * v1.sqrt() + mu1;
  const torch::Tensor b = torch::randn({40000, 4}, torch::kFloat64) * v2.sqrt() + mu2;
  const double sampled = frechetDistance(a, b);
  INFO("sampled FID " << sampled << ", closed form " << closed);
  CHECK(sampled == Approx(closed).margin(0.25));
}

TEST_CASE("FID of full covariances matches tr sqrtm(S1 S2) computed another way",
          "[eval_metrics]") {
  const torch::Tensor x = gaussian(50, 6, 3), y = gaussian(80, 6, 4) * 0.5 + 1;
  const torch::Tensor g1 = gaussian(6, 6, 5), g2 = gaussian(6, 6, 6);
  const torch::Tensor s1 = torch::matmul(g1, g1.t()) + 0.1 * torch::eye(6, torch::kFloat64);
  const torch::Tensor s2 = torch::matmul(g2, g2.t());
  const torch::Tensor m1 = x.mean(0), m2 = y.mean(0);
  const double expected = (m1 - m2).pow(2).sum().item<double>() + s1.trace().item<double>() +
                          s2.trace().item<double>() - 2 * traceSqrtOfProduct(s1, s2);
  CHECK(frechetDistance(m1, s1, m2, s2) == Approx(expected).epsilon(1e-8));
}

TEST_CASE("FID is stable for rank-deficient covariances", "[eval_metrics]") {
  // 3-d data embedded in 16-d by an orthonormal basis, with fewer rows (10) than dimensions: both
  // covariances are singular. FID is invariant under the embedding, so it must equal the 3-d value.
  const torch::Tensor q = std::get<0>(torch::linalg::qr(gaussian(16, 3, 8)));  // (16, 3)
  const torch::Tensor a3 = gaussian(10, 3, 9), b3 = gaussian(12, 3, 10) * 2 + 0.5;
  const torch::Tensor a16 = torch::matmul(a3, q.t()), b16 = torch::matmul(b3, q.t());
  const double low = frechetDistance(a3, b3), high = frechetDistance(a16, b16);
  INFO("3-d " << low << ", embedded in 16-d " << high);
  CHECK(std::isfinite(high));
  CHECK(high == Approx(low).epsilon(1e-6));
  CHECK(frechetDistance(a16, a16) == Approx(0).margin(1e-6));
  // A set with one constant coordinate (zero variance) against a shifted copy: only the mean moves.
  torch::Tensor c = gaussian(40, 4, 11);
  c.select(1, 2).fill_(1.0);
  CHECK(frechetDistance(c, c + 0.5) == Approx(4 * 0.25).epsilon(1e-6));
}

TEST_CASE("FID's mean and covariance parts add up and each sees its own difference",
          "[eval_metrics]") {
  const torch::Tensor a = gaussian(400, 8, 12);
  // A shift alone: the covariance part is 0 and the mean part is the shift's squared length.
  const FrechetParts shifted = frechetParts(a, a + 0.25);
  CHECK(shifted.mean_term == Approx(8 * 0.0625).epsilon(1e-9));
  CHECK(shifted.covariance_term == Approx(0).margin(1e-6));
  // A spread alone (scaled about the same mean): the mean part is 0, the covariance part
  // tr S (1 - s)^2 for a scale s.
  const torch::Tensor centred = a - a.mean(0);
  const FrechetParts spread = frechetParts(centred, centred * 0.5);
  CHECK(spread.mean_term == Approx(0).margin(1e-12));
  const double trace = (centred.pow(2).sum() / (a.size(0) - 1)).item<double>();
  CHECK(spread.covariance_term == Approx(trace * 0.25).epsilon(1e-6));
  // The sum is the distance.
  const torch::Tensor b = gaussian(300, 8, 13) * 1.5 + 0.3;
  const FrechetParts both = frechetParts(a, b);
  CHECK(both.total() == Approx(frechetDistance(a, b)).epsilon(1e-12));
  CHECK(both.mean_term > 0);
  CHECK(both.covariance_term > 0);
}

TEST_CASE("FID refuses too few rows and mismatched dimensions", "[eval_metrics]") {
  CHECK_THROWS_AS(frechetDistance(gaussian(1, 4, 1), gaussian(5, 4, 2)), std::invalid_argument);
  CHECK_THROWS_WITH(frechetDistance(gaussian(5, 4, 1), gaussian(5, 3, 2)),
                    Catch::Contains("same D"));
  CHECK_THROWS_AS(
      frechetDistance(torch::zeros({4}), torch::eye(4), torch::zeros({3}), torch::eye(3)),
      std::invalid_argument);
  torch::Tensor nan = gaussian(5, 4, 3);
  nan[0][0] = NAN;
  CHECK_THROWS_WITH(frechetDistance(nan, gaussian(5, 4, 2)), Catch::Contains("NaN"));
}

TEST_CASE("R-precision of perfectly matched embeddings is 1 and MM-Dist 0", "[eval_metrics]") {
  const torch::Tensor e = gaussian(320, 16, 12);
  const RPrecision r = rPrecision(e, e, 32, 1);
  CHECK(r.top1 == 1);
  CHECK(r.top2 == 1);
  CHECK(r.top3 == 1);
  CHECK(matchingDistance(e, e) == 0);
}

TEST_CASE("R-precision of random embeddings is about k/32", "[eval_metrics]") {
  // Each motion's own text is one of 32 independent ones, so its rank is uniform and top-k is a
  // share of N Bernoulli(k/32) draws: sigma = sqrt(p (1 - p) / N), 0.0031 for top-1 at N = 3200.
  const int64_t n = 3200;
  const RPrecision r = rPrecision(gaussian(n, 16, 13), gaussian(n, 16, 14), 32, 2);
  INFO("top-1 " << r.top1 << ", top-2 " << r.top2 << ", top-3 " << r.top3);
  const double ps[3] = {1.0 / 32, 2.0 / 32, 3.0 / 32};
  const double got[3] = {r.top1, r.top2, r.top3};
  for (int k = 0; k < 3; ++k)
    CHECK(std::abs(got[k] - ps[k]) < 4 * std::sqrt(ps[k] * (1 - ps[k]) / n));
  CHECK(r.top3 >= r.top2);
  CHECK(r.top2 >= r.top1);
}

TEST_CASE("R-precision of noisy matches lies between chance and 1, ordered by k",
          "[eval_metrics]") {
  const torch::Tensor motion = gaussian(640, 8, 15);
  const torch::Tensor text = motion + 0.8 * gaussian(640, 8, 16);
  const RPrecision r = rPrecision(text, motion, 32, 3);
  INFO("top-1 " << r.top1 << ", top-2 " << r.top2 << ", top-3 " << r.top3);
  CHECK(r.top1 > 0.1);
  CHECK(r.top1 < 0.95);
  CHECK(r.top2 >= r.top1);
  CHECK(r.top3 >= r.top2);
  CHECK(r.top3 > r.top1);
  // Same seed, same batches.
  const RPrecision again = rPrecision(text, motion, 32, 3);
  CHECK(again.top1 == r.top1);
  CHECK(again.top3 == r.top3);
}

TEST_CASE("R-precision drops the last partial batch and takes one batch when N < batch",
          "[eval_metrics]") {
  const torch::Tensor motion = gaussian(70, 8, 17);
  const torch::Tensor text = motion + 1.0 * gaussian(70, 8, 18);
  // 70 rows at batch 32: 64 judged, so every share is a multiple of 1/64.
  const RPrecision r = rPrecision(text, motion, 32, 4);
  for (double v : {r.top1, r.top2, r.top3}) CHECK(v * 64 == Approx(std::round(v * 64)));
  // Had all 70 been judged, every share would be a multiple of 1/70 instead.
  bool some_not_70ths = false;
  for (double v : {r.top1, r.top2, r.top3})
    some_not_70ths |= std::abs(v * 70 - std::round(v * 70)) > 1e-9;
  CHECK(some_not_70ths);
  // 10 rows at batch 32: one batch of 10.
  const RPrecision small = rPrecision(text.slice(0, 0, 10), motion.slice(0, 0, 10), 32, 4);
  for (double v : {small.top1, small.top2, small.top3}) CHECK(v * 10 == Approx(std::round(v * 10)));
  // Ties count against the match: a collapsed evaluator (all embeddings equal) retrieves nothing.
  const torch::Tensor same = torch::ones({64, 4});
  CHECK(rPrecision(same, same, 32, 5).top3 == 0);
}

TEST_CASE("MM-Dist is the mean distance of matched pairs", "[eval_metrics]") {
  const torch::Tensor motion = gaussian(20, 3, 19);
  torch::Tensor offset = torch::zeros({20, 3}, torch::kFloat64);
  offset.select(1, 0).fill_(3.0);
  offset.select(1, 1).fill_(4.0);
  offset.slice(0, 10, 20).mul_(2);  // half the pairs 5 apart, half 10 apart
  CHECK(matchingDistance(motion + offset, motion) == Approx(7.5).epsilon(1e-12));
  CHECK_THROWS_WITH(matchingDistance(motion, gaussian(19, 3, 1)), Catch::Contains("same (N, D)"));
}

TEST_CASE("diversity of known sets", "[eval_metrics]") {
  // Constant set: 0.
  CHECK(diversity(torch::ones({50, 4}), 30, 1) == 0);
  // Regular simplex of side 2 (rows sqrt(2) e_i): a pair is 2 apart unless a row meets itself,
  // which happens to one pair in N = 1000 on average; 300 pairs -> about 0.3 collisions.
  const double side = 2;
  const torch::Tensor simplex = side / std::sqrt(2.0) * torch::eye(1000, torch::kFloat64);
  const double d = diversity(simplex, 300, 2);
  CHECK(d <= side + 1e-12);
  CHECK(d >= side * (1 - 3.0 / 300));  // at most 3 collisions
  // Points 0..N-1 on a line: independent uniform pairs have E|i - j| = (N^2 - 1) / (3N) and
  // sd(|i - j|) about N / sqrt(18); the mean of 300 is within 4 sd / sqrt(300).
  const int64_t n = 1000;
  const torch::Tensor line = torch::arange(n, torch::kFloat64).unsqueeze(1);
  const double expected = (n * n - 1.0) / (3.0 * n);
  const double tol = 4 * (n / std::sqrt(18.0)) / std::sqrt(300.0);
  const double got = diversity(line, 300, 3);
  INFO("line diversity " << got << ", expected " << expected << " +- " << tol);
  CHECK(std::abs(got - expected) < tol);
  CHECK(diversity(line, 300, 3) == got);  // the seed fixes the draws
  CHECK_THROWS_WITH(diversity(line.slice(0, 0, 200), 300, 1), Catch::Contains("pairs <= N"));
}

TEST_CASE("multimodality is 0 for identical generations and ignores spread between texts",
          "[eval_metrics]") {
  // 5 texts far apart, each with 30 identical generations.
  const torch::Tensor centres = 1000 * gaussian(5, 8, 20);
  const torch::Tensor same = centres.unsqueeze(1).expand({5, 30, 8}).contiguous();
  CHECK(multimodality(same, 10, 1) == 0);
  // Each text's generations a regular simplex of side d_t (t = 1..5) around its centre: every
  // non-colliding pair is d_t apart, so the figure is mean(d_t) = 3 times the share of the 10
  // shared pairs that do not collide (a collision has chance 1 in 30).
  torch::Tensor spread = torch::zeros({5, 30, 30}, torch::kFloat64);
  for (int t = 0; t < 5; ++t)
    spread[t] = (t + 1.0) / std::sqrt(2.0) * torch::eye(30, torch::kFloat64) + 1000.0 * t;
  const double mm = multimodality(spread, 10, 2);
  INFO("multimodality " << mm);
  CHECK(mm <= 3 + 1e-9);
  CHECK(mm >= 3 * 0.7);
  CHECK(mm * 10 / 3 == Approx(std::round(mm * 10 / 3)));  // whole pairs
  CHECK_THROWS_WITH(multimodality(spread, 31, 1), Catch::Contains("pairs <= K"));
  CHECK_THROWS_AS(multimodality(spread.select(0, 0), 5, 1), std::invalid_argument);
}

TEST_CASE("confidence interval of known values", "[eval_metrics]") {
  // {1, 2, 3, 4}: mean 2.5, population sigma sqrt(1.25), half width 1.96 sqrt(1.25) / 2.
  const Interval i = confidenceInterval({1, 2, 3, 4});
  CHECK(i.n == 4);
  CHECK(i.mean == Approx(2.5));
  CHECK(i.half_width == Approx(1.96 * std::sqrt(1.25) / 2).epsilon(1e-12));
  const Interval one = confidenceInterval({0.7});
  CHECK(one.mean == 0.7);
  CHECK(one.half_width == 0);
  CHECK(one.n == 1);
  CHECK(confidenceInterval({5, 5, 5}).half_width == 0);
  CHECK_THROWS_AS(confidenceInterval({}), std::invalid_argument);
  CHECK_THROWS_AS(confidenceInterval({1, NAN}), std::invalid_argument);
}
