// The text-motion evaluation metrics of the field (T2M, Guo et al. 2022; DESIGN §5), computed on
// evaluator embeddings: R-precision, MM-Dist, FID, Diversity, MultiModality, and the repeats'
// confidence interval. Every function reads its tensors as float64 on the CPU (any dtype or
// device is accepted) and throws std::invalid_argument naming the function and the argument
// when a shape, a count or a value does not fit. Random draws use core/rng.h, so a seed gives
// the same figure on every machine.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <vector>

namespace xmogen {

struct RPrecision {
  double top1 = 0, top2 = 0, top3 = 0;
};

// Row i of text matches row i of motion (N, D). Rows shuffled with `seed`, cut into batches of
// `batch` (the last partial batch dropped, as T2M does; N < batch -> one batch of N); within a
// batch each motion ranks the batch's texts by Euclidean distance; top-k = share with its own
// text in the first k. A text at exactly the own text's distance ranks ahead of it (ties count
// against the match, so a collapsed evaluator scores 0, not 1).
RPrecision rPrecision(const torch::Tensor& text, const torch::Tensor& motion, int batch,
                      uint64_t seed);
// MM-Dist: mean Euclidean distance of the matched pairs (row i with row i) over all N rows.
double matchingDistance(const torch::Tensor& text, const torch::Tensor& motion);

// Frechet distance between Gaussian fits of two embedding sets (N, D) (covariance with N - 1, as
// numpy's cov), float64 throughout: |mu1 - mu2|^2 + tr S1 + tr S2 - 2 tr sqrt(sqrt(S1) S2
// sqrt(S1)). Both square roots come from symmetric eigendecompositions with eigenvalues clamped at
// 0, so a singular covariance (N <= D, embeddings in a subspace) gives a finite, non-negative
// figure where sqrtm(S1 S2) of a general matrix can turn complex. Throws for N < 2 or a D mismatch.
double frechetDistance(const torch::Tensor& a, const torch::Tensor& b);
// The same from given statistics: means (D,), covariances (D, D) (symmetrised before use).
double frechetDistance(const torch::Tensor& mu1, const torch::Tensor& cov1,
                       const torch::Tensor& mu2, const torch::Tensor& cov2);
// FID's two parts: the means' squared distance and the covariances' term (tr S1 + tr S2 - 2 tr
// sqrt(...)). Their sum is frechetDistance. They tell a shifted distribution (every motion off the
// same way) from one of the wrong spread (too alike, too varied, or varied the wrong way).
struct FrechetParts {
  double mean_term = 0, covariance_term = 0;
  double total() const { return mean_term + covariance_term; }
};
FrechetParts frechetParts(const torch::Tensor& a, const torch::Tensor& b);
FrechetParts frechetParts(const torch::Tensor& mu1, const torch::Tensor& cov1,
                          const torch::Tensor& mu2, const torch::Tensor& cov2);

// Mean Euclidean distance of `pairs` random pairs of rows of x (N, D): two independent draws of
// `pairs` distinct indices each (as T2M's np.random.choice(N, pairs, replace=False)), paired in
// order, so a row may meet itself. Needs 1 <= pairs <= N.
double diversity(const torch::Tensor& x, int pairs, uint64_t seed);
// x (T, K, D): K generations for each of T texts; mean distance of `pairs` random pairs within
// each text's K, averaged over texts. As in T2M, one pair of index draws (distinct indices each,
// 1 <= pairs <= K) serves every text.
double multimodality(const torch::Tensor& x, int pairs, uint64_t seed);

// mean +- 1.96 sigma / sqrt(n) over n repeats, sigma the population standard deviation (divided
// by n, numpy's default std, as the T2M evaluation code does). half_width 0 for n = 1. Throws for
// no values or a non-finite one.
struct Interval {
  double mean = 0, half_width = 0;
  int n = 0;
};
Interval confidenceInterval(const std::vector<double>& values);

}  // namespace xmogen
