#include "radialinit/robust/kernel_voting.h"

#include <algorithm>
#include <cmath>

#include "radialinit/robust/sampling.h"

namespace radialinit {

namespace {

std::vector<Eigen::Vector2d> collect_roots(const SolverInfo& solver, const EpipolarProblem& problem,
                                           int num_samples, std::uint64_t seed) {
  SolverEstimator est(solver, problem);
  RandomSampler sampler(seed);
  std::vector<int> sample;
  std::vector<EpipolarModel> models;
  std::vector<Eigen::Vector2d> roots;
  for (int k = 0; k < num_samples; ++k) {
    sampler.draw(static_cast<int>(problem.size()), solver.num_points, &sample);
    est.generate_models(sample, &models);  // feasible roots only
    for (const EpipolarModel& m : models)
      roots.emplace_back(m.lambda1 * problem.feasibility.to_n1, m.lambda2 * problem.feasibility.to_n2);
  }
  return roots;
}

// Separable Gaussian kernel truncated at 4 bandwidths; single-lambda roots vote on axis 1 only.
VoteDensity vote(const std::vector<Eigen::Vector2d>& roots, bool single, double lo, double hi,
                 const KernelVotingOptions& opt) {
  VoteDensity d;
  d.lo = lo;
  d.step = opt.grid_step;
  d.n1 = static_cast<int>(std::floor((hi - lo) / opt.grid_step)) + 1;
  d.n2 = single ? 1 : d.n1;
  d.values.assign(static_cast<std::size_t>(d.n1) * d.n2, 0.0);
  const double inv2h2 = 0.5 / (opt.bandwidth * opt.bandwidth);
  const int half = static_cast<int>(std::ceil(4.0 * opt.bandwidth / opt.grid_step));
  std::vector<double> w1, w2;
  auto weights = [&](double v, int* first, std::vector<double>* w) {
    const int c = static_cast<int>(std::lround((v - lo) / opt.grid_step));
    *first = std::max(0, c - half);
    const int last = std::min(d.n1 - 1, c + half);
    w->clear();
    for (int i = *first; i <= last; ++i) {
      const double x = lo + i * opt.grid_step - v;
      w->push_back(std::exp(-x * x * inv2h2));
    }
  };
  for (const Eigen::Vector2d& r : roots) {
    int f1 = 0, f2 = 0;
    weights(r(0), &f1, &w1);
    if (single) {
      for (std::size_t i = 0; i < w1.size(); ++i) d.values[f1 + i] += w1[i];
      continue;
    }
    weights(r(1), &f2, &w2);
    for (std::size_t i = 0; i < w1.size(); ++i)
      for (std::size_t j = 0; j < w2.size(); ++j)
        d.values[static_cast<std::size_t>(f1 + i) * d.n2 + f2 + j] += w1[i] * w2[j];
  }
  return d;
}

// Mean shift from `start` to the nearby mode of the continuous kernel density.
Eigen::Vector2d mean_shift(const std::vector<Eigen::Vector2d>& roots, Eigen::Vector2d x, bool single,
                           double bandwidth) {
  const double inv2h2 = 0.5 / (bandwidth * bandwidth);
  for (int it = 0; it < 100; ++it) {
    Eigen::Vector2d num = Eigen::Vector2d::Zero();
    double den = 0.0;
    for (const Eigen::Vector2d& r : roots) {
      const double d2 = single ? (r(0) - x(0)) * (r(0) - x(0)) : (r - x).squaredNorm();
      const double w = std::exp(-d2 * inv2h2);
      num += w * r;
      den += w;
    }
    if (!(den > 0.0)) break;
    Eigen::Vector2d next = num / den;
    if (single) next(1) = next(0);
    const double move = (next - x).norm();
    x = next;
    if (move < 1e-10) break;
  }
  return x;
}

// Grid local maxima (>= every neighbour), highest first, at least two bandwidths apart.
std::vector<Eigen::Vector2d> grid_peaks(const VoteDensity& d, bool single, double bandwidth, int max_peaks) {
  std::vector<std::pair<double, std::size_t>> cand;
  for (int i = 0; i < d.n1; ++i)
    for (int j = 0; j < d.n2; ++j) {
      const double v = d.values[static_cast<std::size_t>(i) * d.n2 + j];
      if (!(v > 0.0)) continue;
      bool is_max = true;
      for (int di = -1; di <= 1 && is_max; ++di)
        for (int dj = -1; dj <= 1 && is_max; ++dj) {
          const int a = i + di, b = j + dj;
          if ((di == 0 && dj == 0) || a < 0 || b < 0 || a >= d.n1 || b >= d.n2) continue;
          is_max = v >= d.values[static_cast<std::size_t>(a) * d.n2 + b];
        }
      if (is_max) cand.emplace_back(v, static_cast<std::size_t>(i) * d.n2 + j);
    }
  std::sort(cand.begin(), cand.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<Eigen::Vector2d> peaks;
  for (const auto& c : cand) {
    if (static_cast<int>(peaks.size()) >= max_peaks) break;
    const double p1 = d.lo + static_cast<double>(c.second / d.n2) * d.step;
    const Eigen::Vector2d p(p1, single ? p1 : d.lo + static_cast<double>(c.second % d.n2) * d.step);
    bool separated = true;
    for (const Eigen::Vector2d& q : peaks) separated = separated && (p - q).norm() > 2.0 * bandwidth;
    if (separated) peaks.push_back(p);
  }
  return peaks;
}

}  // namespace

KernelVotingResult kernel_vote(const SolverInfo& solver, const EpipolarProblem& problem,
                               const KernelVotingOptions& opt, std::uint64_t seed) {
  KernelVotingResult res;
  res.num_samples = opt.num_samples;
  if (problem.size() < static_cast<std::size_t>(solver.num_points)) return res;
  res.roots = collect_roots(solver, problem, opt.num_samples, seed);
  const double lo = problem.feasibility.lo, hi = problem.feasibility.hi;
  res.density = vote(res.roots, solver.single_lambda, lo, hi, opt);
  if (res.roots.empty()) return res;
  for (const Eigen::Vector2d& p : grid_peaks(res.density, solver.single_lambda, opt.bandwidth, opt.num_peaks)) {
    const Eigen::Vector2d mode = mean_shift(res.roots, p, solver.single_lambda, opt.bandwidth);
    bool fresh = mode.allFinite();  // two grid maxima may climb to the same mode
    for (const Eigen::Vector2d& q : res.peaks) fresh = fresh && (mode - q).norm() > opt.bandwidth;
    if (fresh) res.peaks.push_back(mode);
  }
  if (res.peaks.empty()) return res;
  res.lambda1_n = res.peaks[0](0);
  res.lambda2_n = res.peaks[0](1);
  res.success = true;
  return res;
}

}  // namespace radialinit
