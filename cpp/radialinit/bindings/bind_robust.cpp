// Robust two-view estimation, Sampson distances, refinement and pose recovery.
#include <pybind11/stl.h>

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <tuple>
#include <utility>

#include "radialinit/bindings/convert.h"
#include "radialinit/robust/estimate_two_view.h"
#include "radialinit/robust/estimate_two_view_many.h"

namespace radialinit {

namespace {

Eigen::Matrix3d matrix_from_array(const DoubleArray& a, const std::string& name) {
  if (a.ndim() != 2 || a.shape(0) != 3 || a.shape(1) != 3)
    throw std::invalid_argument(name + " must be a 3x3 array");
  const auto r = a.unchecked<2>();
  Eigen::Matrix3d M;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) M(i, j) = r(i, j);
  if (!M.allFinite()) throw std::invalid_argument(name + " must be finite");
  return M;
}

void require_finite(double v, const std::string& name) {
  if (!std::isfinite(v)) throw std::invalid_argument(name + " must be finite");
}

void require_positive(double v, const std::string& name) {
  if (!(std::isfinite(v) && v > 0.0)) throw std::invalid_argument(name + " must be positive and finite");
}

std::pair<Points2, Points2> point_pair(const DoubleArray& x1, const DoubleArray& x2) {
  Points2 p1 = points_from_array(x1, "x1"), p2 = points_from_array(x2, "x2");
  if (p1.size() != p2.size())
    throw std::invalid_argument("x1 and x2 must have the same number of points, got " +
                                std::to_string(p1.size()) + " and " + std::to_string(p2.size()));
  return {std::move(p1), std::move(p2)};
}

std::vector<int> all_indices(std::size_t n) {
  std::vector<int> idx(n);
  for (std::size_t i = 0; i < n; ++i) idx[i] = static_cast<int>(i);
  return idx;
}

py::dict result_to_dict(const TwoViewResult& r, double runtime_s) {
  py::dict d;
  d["success"] = r.success;
  d["M"] = matrix_to_array(r.model.M);
  d["lambda1"] = r.model.lambda1;
  d["lambda2"] = r.model.lambda2;
  py::array_t<bool> mask(static_cast<py::ssize_t>(r.inlier_mask.size()));
  for (std::size_t i = 0; i < r.inlier_mask.size(); ++i) mask.mutable_data()[i] = r.inlier_mask[i] != 0;
  d["inlier_mask"] = mask;
  d["num_inliers"] = r.num_inliers;
  d["num_iterations"] = r.stats.iterations;
  d["num_models"] = r.stats.num_models;
  d["num_local_opt"] = r.stats.num_local_opt;
  d["ransac_inliers"] = r.stats.num_inliers;
  d["score"] = r.stats.score;
  d["runtime_s"] = runtime_s;
  d["has_pose"] = r.has_pose;
  if (r.has_pose) {
    d["R"] = matrix_to_array(r.pose.R);
    py::array_t<double> t(3);
    for (int i = 0; i < 3; ++i) t.mutable_data()[i] = r.pose.t(i);
    d["t"] = t;
    d["num_in_front"] = r.pose.num_in_front;
  }
  if (r.used_voting) {
    const KernelVotingResult& v = r.voting;
    d["vote_success"] = v.success;
    d["vote_lambda1_n"] = v.lambda1_n;
    d["vote_lambda2_n"] = v.lambda2_n;
    py::array_t<double> roots({static_cast<py::ssize_t>(v.roots.size()), py::ssize_t(2)});
    for (std::size_t i = 0; i < v.roots.size(); ++i)
      for (int j = 0; j < 2; ++j) roots.mutable_data()[2 * i + j] = v.roots[i](j);
    d["vote_roots"] = roots;
    py::array_t<double> peaks({static_cast<py::ssize_t>(v.peaks.size()), py::ssize_t(2)});
    for (std::size_t i = 0; i < v.peaks.size(); ++i)
      for (int j = 0; j < 2; ++j) peaks.mutable_data()[2 * i + j] = v.peaks[i](j);
    d["vote_peaks"] = peaks;
    py::array_t<double> dens({static_cast<py::ssize_t>(v.density.n1), static_cast<py::ssize_t>(v.density.n2)});
    std::copy(v.density.values.begin(), v.density.values.end(), dens.mutable_data());
    d["vote_density"] = dens;
    d["vote_grid_lo"] = v.density.lo;
    d["vote_grid_step"] = v.density.step;
  }
  return d;
}

// The arguments of _core.estimate_two_view -> points and options (GIL held; the options
// are checked by TwoViewOptions::check, which estimate_two_view calls first).
TwoViewTask make_task(const DoubleArray& x1, const DoubleArray& x2, const std::string& solver,
                      const std::string& method, double threshold_px, double scale1, double scale2,
                      std::pair<double, double> lambda_range, std::pair<double, double> lambda_to_n,
                      int max_iterations, int min_iterations, double success_probability, bool adaptive,
                      bool local_optimization, bool final_refinement, bool msac, unsigned long long seed,
                      int voting_samples, double voting_bandwidth, double voting_grid_step, int voting_peaks,
                      int local_opt_iterations, int refine_iterations, int min_inliers) {
  auto pts = point_pair(x1, x2);
  TwoViewTask task;
  task.x1 = std::move(pts.first);
  task.x2 = std::move(pts.second);
  TwoViewOptions& opt = task.options;
  opt.solver = solver;
  opt.method = method;
  opt.threshold_px = threshold_px;
  opt.scale1 = scale1;
  opt.scale2 = scale2;
  opt.feasibility = {lambda_range.first, lambda_range.second, lambda_to_n.first, lambda_to_n.second};
  opt.ransac.max_iterations = max_iterations;
  opt.ransac.min_iterations = min_iterations;
  opt.ransac.success_probability = success_probability;
  opt.ransac.adaptive = adaptive;
  opt.ransac.local_optimization = local_optimization;
  opt.ransac.seed = seed;
  opt.final_refinement = final_refinement;
  opt.msac = msac;
  opt.voting = {voting_samples, voting_bandwidth, voting_grid_step, voting_peaks};
  opt.local_opt_iterations = local_opt_iterations;
  opt.refine_iterations = refine_iterations;
  opt.min_inliers = min_inliers;
  return task;
}

py::dict estimate(const DoubleArray& x1, const DoubleArray& x2, const std::string& solver,
                  const std::string& method, double threshold_px, double scale1, double scale2,
                  std::pair<double, double> lambda_range, std::pair<double, double> lambda_to_n,
                  int max_iterations, int min_iterations, double success_probability, bool adaptive,
                  bool local_optimization, bool final_refinement, bool msac, unsigned long long seed,
                  int voting_samples, double voting_bandwidth, double voting_grid_step, int voting_peaks,
                  int local_opt_iterations, int refine_iterations, int min_inliers) {
  const TwoViewTask task =
      make_task(x1, x2, solver, method, threshold_px, scale1, scale2, lambda_range, lambda_to_n, max_iterations,
                min_iterations, success_probability, adaptive, local_optimization, final_refinement, msac, seed,
                voting_samples, voting_bandwidth, voting_grid_step, voting_peaks, local_opt_iterations,
                refine_iterations, min_inliers);
  task.options.check(task.x1.size());
  TwoViewResult res;
  double runtime = 0.0;
  {
    py::gil_scoped_release release;
    const auto t0 = std::chrono::steady_clock::now();
    res = estimate_two_view(task.x1, task.x2, task.options);
    runtime = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  return result_to_dict(res, runtime);
}

// The argument list of _core.estimate_two_view, as one tuple per problem of the batch.
using EstimateArgs =
    std::tuple<DoubleArray, DoubleArray, std::string, std::string, double, double, double, std::pair<double, double>,
               std::pair<double, double>, int, int, double, bool, bool, bool, bool, unsigned long long, int, double,
               double, int, int, int, int>;

std::string problem_prefix(std::size_t i) { return "problems[" + std::to_string(i) + "]: "; }

// Converts every problem with the GIL held, runs them on num_threads threads with
// the GIL released, and returns the dicts of estimate() in input order. A problem
// that cannot be converted, or whose estimation throws (bad options included: the
// workers check them), raises ValueError naming its index, the lowest one if several.
py::list estimate_many(const py::sequence& problems, int num_threads) {
  const std::size_t n = py::len(problems);
  std::vector<TwoViewTask> tasks;
  tasks.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    try {
      const EstimateArgs args = py::object(problems[i]).cast<EstimateArgs>();
      tasks.push_back(std::apply(make_task, args));
    } catch (const py::cast_error&) {
      throw std::invalid_argument(problem_prefix(i) + "expected a tuple of the " +
                                  std::to_string(std::tuple_size<EstimateArgs>::value) +
                                  " arguments of estimate_two_view, in its order and with its types");
    } catch (const std::exception& e) {
      throw std::invalid_argument(problem_prefix(i) + e.what());
    }
  }
  std::vector<TwoViewOutcome> out;
  {
    py::gil_scoped_release release;
    out = estimate_two_view_many(tasks, num_threads);
  }
  py::list results;
  for (std::size_t i = 0; i < n; ++i) {
    if (out[i].status == TwoViewOutcome::Status::kFailed)
      throw std::invalid_argument(problem_prefix(i) + out[i].error);
    if (out[i].status != TwoViewOutcome::Status::kDone)  // only after a failure, which raised above
      throw std::logic_error(problem_prefix(i) + "not run");
    results.append(result_to_dict(out[i].result, out[i].runtime_s));
  }
  return results;
}

py::array_t<double> distances(const DoubleArray& M, double lambda1, double lambda2, const DoubleArray& x1,
                              const DoubleArray& x2, double scale1, double scale2) {
  const EpipolarModel m{matrix_from_array(M, "M"), lambda1, lambda2};
  require_finite(lambda1, "lambda1");
  require_finite(lambda2, "lambda2");
  require_positive(scale1, "scale1");
  require_positive(scale2, "scale2");
  auto pts = point_pair(x1, x2);
  const PixelScales s(scale1, scale2);
  py::array_t<double> out(static_cast<py::ssize_t>(pts.first.size()));
  double* o = out.mutable_data();
  {
    py::gil_scoped_release release;
    for (std::size_t i = 0; i < pts.first.size(); ++i) o[i] = std::sqrt(sampson_sq(m, pts.first[i], pts.second[i], s));
  }
  return out;
}

py::tuple refine(const DoubleArray& M, double lambda1, double lambda2, const DoubleArray& x1,
                 const DoubleArray& x2, double scale1, double scale2, bool essential,
                 const std::string& lambda_mode, double loss_scale_px, int max_iterations) {
  EpipolarModel m{matrix_from_array(M, "M"), lambda1, lambda2};
  require_finite(lambda1, "lambda1");
  require_finite(lambda2, "lambda2");
  require_positive(scale1, "scale1");
  require_positive(scale2, "scale2");
  require_positive(loss_scale_px, "loss_scale_px");
  if (max_iterations < 1) throw std::invalid_argument("max_iterations must be at least 1");
  RefineOptions ro;
  ro.essential = essential;
  ro.loss_scale_px = loss_scale_px;
  ro.max_iterations = max_iterations;
  if (lambda_mode == "fixed") ro.lambda_mode = LambdaMode::kFixed;
  else if (lambda_mode == "shared") ro.lambda_mode = LambdaMode::kShared;
  else if (lambda_mode == "independent") ro.lambda_mode = LambdaMode::kIndependent;
  else throw std::invalid_argument("lambda_mode must be 'fixed', 'shared' or 'independent'");
  auto pts = point_pair(x1, x2);
  double cost = 0.0;
  {
    py::gil_scoped_release release;
    cost = refine_epipolar(pts.first, pts.second, all_indices(pts.first.size()), PixelScales(scale1, scale2), ro, &m);
  }
  return py::make_tuple(matrix_to_array(m.M), m.lambda1, m.lambda2, cost);
}

py::tuple pose(const DoubleArray& E, const DoubleArray& x1, const DoubleArray& x2, double lambda1, double lambda2) {
  const Eigen::Matrix3d Em = matrix_from_array(E, "E");
  require_finite(lambda1, "lambda1");
  require_finite(lambda2, "lambda2");
  auto pts = point_pair(x1, x2);
  const RelativePose p = relative_pose_from_essential(Em, pts.first, pts.second, all_indices(pts.first.size()),
                                                      lambda1, lambda2);
  py::array_t<double> t(3);
  for (int i = 0; i < 3; ++i) t.mutable_data()[i] = p.t(i);
  return py::make_tuple(matrix_to_array(p.R), t, p.num_in_front);
}

}  // namespace

void bind_robust(py::module_& m) {
  m.def("estimate_two_view", &estimate, py::arg("x1"), py::arg("x2"), py::arg("solver"), py::arg("method"),
        py::arg("threshold_px"), py::arg("scale1"), py::arg("scale2"), py::arg("lambda_range"),
        py::arg("lambda_to_n"), py::arg("max_iterations"), py::arg("min_iterations"),
        py::arg("success_probability"), py::arg("adaptive"), py::arg("local_optimization"),
        py::arg("final_refinement"), py::arg("msac"), py::arg("seed"), py::arg("voting_samples"),
        py::arg("voting_bandwidth"), py::arg("voting_grid_step"), py::arg("voting_peaks"),
        py::arg("local_opt_iterations"),
        py::arg("refine_iterations"), py::arg("min_inliers"),
        "LO-RANSAC or kernel voting + fixed-lambda LO-RANSAC over a solver of the table (solver units in, "
        "distances in pixels via scale1/scale2). Returns a dict.");
  m.def("estimate_two_view_many", &estimate_many, py::arg("problems"), py::arg("num_threads"),
        "estimate_two_view on each problem (a tuple of its arguments x1, ..., min_inliers) with num_threads "
        "C++ threads (<= 0: all cores) and the GIL released: a list of its dicts in input order. Every problem "
        "is seeded by its own arguments, so the results do not depend on num_threads.");
  m.def("required_iterations", &required_iterations, py::arg("inlier_ratio"), py::arg("sample_size"),
        py::arg("success_probability"), py::arg("max_iterations"),
        "RANSAC's adaptive stopping count log(1 - p) / log(1 - w^k), capped at max_iterations (which it is "
        "for a count that is not finite or too large).");
  m.def("epipolar_distances", &distances, py::arg("M"), py::arg("lambda1"), py::arg("lambda2"), py::arg("x1"),
        py::arg("x2"), py::arg("scale1"), py::arg("scale2"),
        "First-order (Sampson) distance in distorted pixels of each correspondence to the model.");
  m.def("refine_epipolar", &refine, py::arg("M"), py::arg("lambda1"), py::arg("lambda2"), py::arg("x1"),
        py::arg("x2"), py::arg("scale1"), py::arg("scale2"), py::arg("essential"), py::arg("lambda_mode"),
        py::arg("loss_scale_px"), py::arg("max_iterations"),
        "Robust LM refinement of (M, lambda1, lambda2) on all given correspondences: (M, l1, l2, cost).");
  m.def("relative_pose_from_essential", &pose, py::arg("E"), py::arg("x1"), py::arg("x2"), py::arg("lambda1"),
        py::arg("lambda2"), "cam2_from_cam1 (R, t, num_in_front) from E = [t]x R by cheirality.");
}

}  // namespace radialinit
