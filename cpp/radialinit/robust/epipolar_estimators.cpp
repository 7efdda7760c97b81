#include "radialinit/robust/epipolar_estimators.h"

#include <algorithm>
#include <cmath>

#include "radialinit/robust/fixed_lambda_linear.h"

namespace radialinit {

double EpipolarProblem::score(const EpipolarModel& m, std::size_t* num_inliers) const {
  const double t2 = threshold_px * threshold_px;
  double score = 0.0;
  std::size_t inl = 0;
  for (std::size_t i = 0; i < size(); ++i) {
    const double d2 = sampson_sq(m, (*x1)[i], (*x2)[i], scales);
    if (d2 < t2) {
      ++inl;
      score += d2;
    } else {
      score += t2;
    }
  }
  *num_inliers = inl;
  return msac ? score : static_cast<double>(size() - inl);
}

std::vector<int> EpipolarProblem::inliers(const EpipolarModel& m, double threshold) const {
  const double t2 = threshold * threshold;
  std::vector<int> out;
  for (std::size_t i = 0; i < size(); ++i)
    if (sampson_sq(m, (*x1)[i], (*x2)[i], scales) < t2) out.push_back(static_cast<int>(i));
  return out;
}

void EpipolarProblem::local_optimize(EpipolarModel* m, LambdaMode mode, int iterations, int final_rounds) const {
  RefineOptions ro;
  ro.max_iterations = iterations;
  ro.loss_scale_px = threshold_px;
  ro.essential = essential;
  ro.lambda_mode = mode;
  std::vector<double> schedule = {5.0, 3.0, 2.0, 1.0};
  schedule.insert(schedule.end(), static_cast<std::size_t>(final_rounds), 1.0);
  for (double mult : schedule) {
    const std::vector<int> in = inliers(*m, mult * threshold_px);
    if (in.size() < 16) return;
    EpipolarModel trial = *m;
    const double cost = refine_epipolar(*x1, *x2, in, scales, ro, &trial);
    if (!std::isfinite(cost) || !feasibility.contains(trial.lambda1, trial.lambda2)) return;
    *m = trial;
  }
}

void EpipolarProblem::final_refine(EpipolarModel* m, LambdaMode mode, int iterations) const {
  local_optimize(m, mode, iterations, 1);
  RefineOptions ro;
  ro.max_iterations = iterations;
  ro.essential = essential;
  ro.lambda_mode = mode;
  for (int round = 0; round < 2; ++round) {
    std::vector<double> near;
    for (std::size_t i = 0; i < size(); ++i) {
      const double d = std::sqrt(sampson_sq(*m, (*x1)[i], (*x2)[i], scales));
      if (d < 3.0 * threshold_px) near.push_back(d);
    }
    if (near.size() < 16) return;
    std::nth_element(near.begin(), near.begin() + near.size() / 2, near.end());
    const double sigma = std::min(threshold_px, 1.4826 * near[near.size() / 2]);
    if (!(sigma > 0.0)) return;
    ro.loss_scale_px = 2.0 * sigma;
    const std::vector<int> in = inliers(*m, 3.0 * sigma);
    if (in.size() < 16) return;
    EpipolarModel trial = *m;
    const double cost = refine_epipolar(*x1, *x2, in, scales, ro, &trial);
    if (!std::isfinite(cost) || !feasibility.contains(trial.lambda1, trial.lambda2)) return;
    *m = trial;
  }
}

SolverEstimator::SolverEstimator(const SolverInfo& solver, const EpipolarProblem& problem)
    : solver_(solver), problem_(problem), s1_(solver.num_points), s2_(solver.num_points) {}

void SolverEstimator::generate_models(const std::vector<int>& sample, std::vector<Model>* models) {
  for (std::size_t k = 0; k < sample.size(); ++k) {
    s1_[k] = (*problem_.x1)[sample[k]];
    s2_[k] = (*problem_.x2)[sample[k]];
  }
  models->clear();
  solver_.solve(s1_, s2_, &solutions_);
  for (const RadialSolution& s : solutions_) {
    if (!s.M.allFinite() || !std::isfinite(s.lambda1) || !std::isfinite(s.lambda2)) continue;
    if (!problem_.feasibility.contains(s.lambda1, s.lambda2)) continue;
    models->push_back({s.M, s.lambda1, s.lambda2});
  }
}

void FixedLambdaEstimator::generate_models(const std::vector<int>& sample, std::vector<Model>* models) {
  models->clear();
  EpipolarModel m;
  if (fixed_lambda_linear(*problem_.x1, *problem_.x2, sample, lambda1_, lambda2_, problem_.essential, &m))
    models->push_back(m);
}

}  // namespace radialinit
