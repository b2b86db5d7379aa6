#include "models/eval_metrics.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <string>

#include "core/rng.h"

namespace xmogen {

namespace {

std::string sizesOf(const torch::Tensor& x) {
  if (!x.defined()) return "an undefined tensor";
  std::ostringstream out;
  out << x.sizes();
  return out.str();
}

[[noreturn]] void fail(const char* fn, const std::string& what) {
  throw std::invalid_argument(std::string(fn) + ": " + what);
}

// x as a contiguous float64 CPU tensor of `dims` dimensions with finite values.
torch::Tensor asFloat64(const torch::Tensor& x, int64_t dims, const char* fn, const char* name,
                        const char* layout) {
  if (!x.defined() || x.dim() != dims)
    fail(fn, std::string(name) + " must be " + layout + ", got " + sizesOf(x));
  torch::Tensor d = x.detach().to(torch::kCPU, torch::kFloat64).contiguous();
  if (!torch::isfinite(d).all().item<bool>())
    fail(fn, std::string(name) + " holds NaN or infinite values");
  return d;
}

torch::Tensor matchedPair(const torch::Tensor& text, const torch::Tensor& motion, const char* fn,
                          torch::Tensor* motion64) {
  torch::Tensor t = asFloat64(text, 2, fn, "text", "(N, D)");
  *motion64 = asFloat64(motion, 2, fn, "motion", "(N, D)");
  if (t.sizes() != motion64->sizes())
    fail(fn, "text " + sizesOf(t) + " and motion " + sizesOf(*motion64) +
                 " must have the same (N, D): row i of one matches row i of the other");
  if (t.size(0) < 1) fail(fn, "no rows");
  return t;
}

// `count` distinct indices of [0, n) in random order: a partial Fisher-Yates shuffle.
std::vector<int64_t> drawDistinct(int64_t n, int64_t count, Rng& rng) {
  std::vector<int64_t> idx(n);
  std::iota(idx.begin(), idx.end(), 0);
  for (int64_t i = 0; i < count; ++i) {
    const int64_t j = i + rng.below(static_cast<int>(n - i));
    std::swap(idx[i], idx[j]);
  }
  idx.resize(count);
  return idx;
}

torch::Tensor indexTensor(const std::vector<int64_t>& idx) {
  return torch::tensor(idx, torch::kLong);
}

// Symmetric positive semi-definite square root: V sqrt(max(lambda, 0)) V^T.
torch::Tensor psdSqrt(const torch::Tensor& s) {
  auto [lambda, v] = torch::linalg::eigh(s, "L");
  return torch::matmul(v * lambda.clamp_min(0).sqrt().unsqueeze(0), v.transpose(0, 1));
}

torch::Tensor symmetrised(const torch::Tensor& m) { return 0.5 * (m + m.transpose(0, 1)); }

}  // namespace

RPrecision rPrecision(const torch::Tensor& text, const torch::Tensor& motion, int batch,
                      uint64_t seed) {
  constexpr const char* fn = "rPrecision";
  torch::Tensor m;
  const torch::Tensor t = matchedPair(text, motion, fn, &m);
  if (batch < 1) fail(fn, "batch is " + std::to_string(batch) + ", expected >= 1");
  const int64_t n = t.size(0);
  const int64_t size = std::min<int64_t>(batch, n);
  const int64_t batches = n / size;
  Rng rng(seed);
  const std::vector<int64_t> order = drawDistinct(n, n, rng);
  int64_t hits[3] = {0, 0, 0};
  for (int64_t b = 0; b < batches; ++b) {
    const torch::Tensor idx =
        indexTensor(std::vector<int64_t>(order.begin() + b * size, order.begin() + (b + 1) * size));
    const torch::Tensor tb = t.index_select(0, idx), mb = m.index_select(0, idx);
    // dist[i][j]: motion i to text j, by explicit differences (cdist's matrix-product shortcut
    // would blur the exact zero distance of a perfect match).
    const torch::Tensor dist = (mb.unsqueeze(1) - tb.unsqueeze(0)).norm(2, 2);
    const torch::Tensor own = dist.diagonal().unsqueeze(1);
    // Texts at or below the own text's distance, the own text excluded: its rank from 0.
    const torch::Tensor rank = (dist <= own).sum(1) - 1;
    for (int k = 0; k < 3; ++k) hits[k] += (rank < k + 1).sum().item<int64_t>();
  }
  const double judged = static_cast<double>(batches * size);
  return {hits[0] / judged, hits[1] / judged, hits[2] / judged};
}

double matchingDistance(const torch::Tensor& text, const torch::Tensor& motion) {
  torch::Tensor m;
  const torch::Tensor t = matchedPair(text, motion, "matchingDistance", &m);
  return (t - m).norm(2, 1).mean().item<double>();
}

double frechetDistance(const torch::Tensor& a, const torch::Tensor& b) {
  return frechetParts(a, b).total();
}

double frechetDistance(const torch::Tensor& mu1, const torch::Tensor& cov1,
                       const torch::Tensor& mu2, const torch::Tensor& cov2) {
  return frechetParts(mu1, cov1, mu2, cov2).total();
}

FrechetParts frechetParts(const torch::Tensor& a, const torch::Tensor& b) {
  constexpr const char* fn = "frechetDistance";
  const torch::Tensor x = asFloat64(a, 2, fn, "a", "(N, D)");
  const torch::Tensor y = asFloat64(b, 2, fn, "b", "(N, D)");
  if (x.size(1) != y.size(1))
    fail(fn, "a " + sizesOf(x) + " and b " + sizesOf(y) + " must have the same D");
  for (const auto& [name, set] : {std::pair{"a", x}, std::pair{"b", y}})
    if (set.size(0) < 2)
      fail(fn, std::string(name) + " has " + std::to_string(set.size(0)) +
                   " rows, a covariance needs at least 2");
  auto stats = [](const torch::Tensor& s) {
    const torch::Tensor mu = s.mean(0);
    const torch::Tensor c = s - mu;
    return std::pair{mu, torch::matmul(c.transpose(0, 1), c) / static_cast<double>(s.size(0) - 1)};
  };
  const auto [mu1, cov1] = stats(x);
  const auto [mu2, cov2] = stats(y);
  return frechetParts(mu1, cov1, mu2, cov2);
}

FrechetParts frechetParts(const torch::Tensor& mu1, const torch::Tensor& cov1,
                          const torch::Tensor& mu2, const torch::Tensor& cov2) {
  constexpr const char* fn = "frechetDistance";
  const torch::Tensor m1 = asFloat64(mu1, 1, fn, "mu1", "(D)");
  const torch::Tensor m2 = asFloat64(mu2, 1, fn, "mu2", "(D)");
  const torch::Tensor s1 = asFloat64(cov1, 2, fn, "cov1", "(D, D)");
  const torch::Tensor s2 = asFloat64(cov2, 2, fn, "cov2", "(D, D)");
  const int64_t d = m1.size(0);
  if (d < 1) fail(fn, "mu1 is empty");
  if (m2.size(0) != d || s1.size(0) != d || s1.size(1) != d || s2.size(0) != d || s2.size(1) != d)
    fail(fn, "mu1 " + sizesOf(m1) + ", cov1 " + sizesOf(s1) + ", mu2 " + sizesOf(m2) + ", cov2 " +
                 sizesOf(s2) + " do not share one dimension D");
  const torch::Tensor c1 = symmetrised(s1), c2 = symmetrised(s2);
  const torch::Tensor root1 = psdSqrt(c1);
  // sqrt(S1) S2 sqrt(S1) is symmetric PSD and similar to S1 S2, so its eigenvalues' square roots
  // sum to tr sqrtm(S1 S2) without a general (possibly complex) matrix square root.
  const torch::Tensor inner = symmetrised(torch::matmul(torch::matmul(root1, c2), root1));
  const double cross = torch::linalg::eigvalsh(inner, "L").clamp_min(0).sqrt().sum().item<double>();
  // Both parts are squared distances (the second between covariances, in the Bures metric):
  // rounding can leave -1e-15 for identical statistics.
  FrechetParts parts;
  parts.mean_term = (m1 - m2).pow(2).sum().item<double>();
  parts.covariance_term =
      std::max(0.0, c1.trace().item<double>() + c2.trace().item<double>() - 2 * cross);
  return parts;
}

double diversity(const torch::Tensor& x, int pairs, uint64_t seed) {
  constexpr const char* fn = "diversity";
  const torch::Tensor s = asFloat64(x, 2, fn, "x", "(N, D)");
  const int64_t n = s.size(0);
  if (pairs < 1 || pairs > n)
    fail(fn, "pairs is " + std::to_string(pairs) + ", expected 1 <= pairs <= N = " +
                 std::to_string(n) + " (each draw takes distinct rows)");
  Rng rng(seed);
  const std::vector<int64_t> first = drawDistinct(n, pairs, rng);
  const std::vector<int64_t> second = drawDistinct(n, pairs, rng);
  return (s.index_select(0, indexTensor(first)) - s.index_select(0, indexTensor(second)))
      .norm(2, 1)
      .mean()
      .item<double>();
}

double multimodality(const torch::Tensor& x, int pairs, uint64_t seed) {
  constexpr const char* fn = "multimodality";
  const torch::Tensor s = asFloat64(x, 3, fn, "x", "(T, K, D)");
  const int64_t k = s.size(1);
  if (s.size(0) < 1) fail(fn, "x has no texts");
  if (pairs < 1 || pairs > k)
    fail(fn, "pairs is " + std::to_string(pairs) + ", expected 1 <= pairs <= K = " +
                 std::to_string(k) + " generations per text (each draw takes distinct ones)");
  Rng rng(seed);
  const std::vector<int64_t> first = drawDistinct(k, pairs, rng);
  const std::vector<int64_t> second = drawDistinct(k, pairs, rng);
  return (s.index_select(1, indexTensor(first)) - s.index_select(1, indexTensor(second)))
      .norm(2, 2)
      .mean()
      .item<double>();
}

Interval confidenceInterval(const std::vector<double>& values) {
  if (values.empty()) fail("confidenceInterval", "no values");
  for (size_t i = 0; i < values.size(); ++i)
    if (!std::isfinite(values[i]))
      fail("confidenceInterval", "value " + std::to_string(i) + " is not finite");
  Interval r;
  r.n = static_cast<int>(values.size());
  r.mean = std::accumulate(values.begin(), values.end(), 0.0) / r.n;
  double sq = 0;
  for (double v : values) sq += (v - r.mean) * (v - r.mean);
  r.half_width = 1.96 * std::sqrt(sq / r.n) / std::sqrt(static_cast<double>(r.n));
  return r;
}

}  // namespace xmogen
