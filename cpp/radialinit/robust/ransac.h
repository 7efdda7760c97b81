// One (LO-)RANSAC loop for every estimator (PoseLib's design). An Estimator provides
//   using Model = ...;
//   int sample_size() const;  std::size_t num_data() const;
//   void generate_models(const std::vector<int>& sample, std::vector<Model>* models);
//   double score_model(const Model& m, std::size_t* num_inliers) const;  // lower is better
//   void refine_model(Model* m) const;                                    // local optimisation
#pragma once

#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include "radialinit/robust/sampling.h"

namespace radialinit {

struct RansacOptions {
  int max_iterations = 10000;
  int min_iterations = 100;
  double success_probability = 0.9999;  // adaptive stopping
  bool adaptive = true;
  bool local_optimization = true;
  unsigned long long seed = 0;
};

struct RansacStats {
  int iterations = 0;
  int num_models = 0;         // hypotheses scored
  int num_local_opt = 0;      // local optimisations run
  std::size_t num_inliers = 0;
  double score = std::numeric_limits<double>::infinity();
};

// Iterations needed to draw one all-inlier sample with the requested probability,
// log(1 - p) / log(1 - w^k), capped at max_iterations. log1p keeps the denominator
// non-zero for tiny w^k (log(1 - w^k) rounds to 0 below w^k ~ 1e-16, i.e. w < 9.6%
// for k = 16, 4.4% for k = 12, 1.6% for k = 9); a count that is not finite or does
// not fit max_iterations (overflow, NaN from a bad ratio) is max_iterations, so no
// out-of-range double is ever cast to int.
inline int required_iterations(double inlier_ratio, int sample_size, double success_probability,
                               int max_iterations) {
  if (!(inlier_ratio > 0.0)) return max_iterations;  // also NaN
  const double all_in = std::pow(inlier_ratio, sample_size);
  if (!(all_in > 0.0)) return max_iterations;  // underflow
  if (all_in >= 1.0) return 0;
  const double n = std::log1p(-success_probability) / std::log1p(-all_in);
  if (!(n < static_cast<double>(max_iterations))) return max_iterations;  // inf, NaN, too large
  if (!(n > 0.0)) return 0;
  return static_cast<int>(std::ceil(n));  // 0 < ceil(n) <= max_iterations
}

template <class Estimator>
RansacStats ransac(Estimator& est, const RansacOptions& opt, typename Estimator::Model* best) {
  using Model = typename Estimator::Model;
  RansacStats stats;
  const std::size_t n = est.num_data();
  const int k = est.sample_size();
  if (n < static_cast<std::size_t>(k)) return stats;
  RandomSampler sampler(opt.seed);
  std::vector<int> sample;
  std::vector<Model> models;
  int needed = opt.max_iterations;
  bool have_model = false;

  auto consider = [&](const Model& m, double score, std::size_t inl) {
    stats.score = score;
    stats.num_inliers = inl;
    *best = m;
    have_model = true;
    if (opt.adaptive)
      needed = required_iterations(static_cast<double>(inl) / static_cast<double>(n), k,
                                   opt.success_probability, opt.max_iterations);
  };

  for (stats.iterations = 0; stats.iterations < opt.max_iterations; ++stats.iterations) {
    if (stats.iterations >= opt.min_iterations && stats.iterations >= needed) break;
    sampler.draw(static_cast<int>(n), k, &sample);
    est.generate_models(sample, &models);
    for (const Model& m : models) {
      ++stats.num_models;
      std::size_t inl = 0;
      const double score = est.score_model(m, &inl);
      if (!(score < stats.score)) continue;
      consider(m, score, inl);
      if (!opt.local_optimization) continue;
      Model refined = m;
      est.refine_model(&refined);
      ++stats.num_local_opt;
      std::size_t inl_lo = 0;
      const double score_lo = est.score_model(refined, &inl_lo);
      if (score_lo < stats.score) consider(refined, score_lo, inl_lo);
    }
  }
  if (!have_model) stats.num_inliers = 0;
  return stats;
}

}  // namespace radialinit
