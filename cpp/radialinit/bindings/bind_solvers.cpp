// One Python function per solver in the table, plus `<name>_batch` for
// benchmarking many instances without Python overhead.
#include <pybind11/stl.h>

#include <chrono>

#include "radialinit/bindings/convert.h"
#include "radialinit/poly/phase_times.h"
#include "radialinit/solvers/registry.h"

namespace radialinit {

namespace {

py::list solve_one(const SolverInfo& s, const DoubleArray& x1, const DoubleArray& x2) {
  const Points2 p1 = points_from_array(x1, "x1");
  const Points2 p2 = points_from_array(x2, "x2");
  check_point_count(p1.size(), p2.size(), s.num_points, s.least_squares);
  RadialSolutions sols;
  {
    py::gil_scoped_release release;
    s.solve(p1, p2, &sols);
  }
  py::list out;
  for (const RadialSolution& sol : sols)
    out.append(py::make_tuple(matrix_to_array(sol.M), sol.lambda1, sol.lambda2));
  return out;
}

// x1s, x2s: (B, N, 2). Returns (counts (B,), matrices (B, S, 3, 3), lambdas (B, S, 2)),
// S = max_solutions; unused slots are NaN.
py::tuple solve_batch(const SolverInfo& s, const DoubleArray& x1s, const DoubleArray& x2s) {
  for (const auto* a : {&x1s, &x2s})
    if (a->ndim() != 3 || a->shape(2) != 2)
      throw std::invalid_argument(std::string(a == &x1s ? "x1s" : "x2s") +
                                  " must be a (B, N, 2) array");
  if (x1s.shape(0) != x2s.shape(0) || x1s.shape(1) != x2s.shape(1))
    throw std::invalid_argument("x1s and x2s must have the same shape");
  const py::ssize_t B = x1s.shape(0), N = x1s.shape(1);
  check_point_count(N, N, s.num_points, s.least_squares, "x1s", "x2s");
  const double* d1 = x1s.data();
  const double* d2 = x2s.data();
  for (py::ssize_t i = 0; i < B * N * 2; ++i)
    if (!std::isfinite(d1[i]) || !std::isfinite(d2[i]))
      throw std::invalid_argument("x1s and x2s must be finite (found NaN or inf)");
  const py::ssize_t S = s.max_solutions;
  py::array_t<int> counts(B);
  py::array_t<double> mats({B, S, py::ssize_t(3), py::ssize_t(3)});
  py::array_t<double> lams({B, S, py::ssize_t(2)});
  int* c = counts.mutable_data();
  double* m = mats.mutable_data();
  double* l = lams.mutable_data();
  std::fill(m, m + B * S * 9, std::numeric_limits<double>::quiet_NaN());
  std::fill(l, l + B * S * 2, std::numeric_limits<double>::quiet_NaN());
  {
    py::gil_scoped_release release;
    Points2 p1(N), p2(N);
    RadialSolutions sols;
    for (py::ssize_t b = 0; b < B; ++b) {
      for (py::ssize_t i = 0; i < N; ++i) {
        p1[i] = Point2(d1[(b * N + i) * 2], d1[(b * N + i) * 2 + 1]);
        p2[i] = Point2(d2[(b * N + i) * 2], d2[(b * N + i) * 2 + 1]);
      }
      s.solve(p1, p2, &sols);
      const py::ssize_t n = std::min<py::ssize_t>(S, static_cast<py::ssize_t>(sols.size()));
      c[b] = static_cast<int>(n);
      for (py::ssize_t k = 0; k < n; ++k) {
        for (int r = 0; r < 3; ++r)
          for (int q = 0; q < 3; ++q) m[((b * S + k) * 3 + r) * 3 + q] = sols[k].M(r, q);
        l[(b * S + k) * 2] = sols[k].lambda1;
        l[(b * S + k) * 2 + 1] = sols[k].lambda2;
      }
    }
  }
  return py::make_tuple(counts, mats, lams);
}

// solve_batch with the phases of the Gröbner solvers timed (poly/phase_times.h):
// {phase: seconds summed over the batch, "total": the batch's seconds}.
py::dict phase_profile(const std::string& name, const DoubleArray& x1s, const DoubleArray& x2s) {
  const SolverInfo& s = find_solver(name);
  poly::PhaseTimes times;
  struct Collecting {  // on this thread, until the batch ends or throws
    explicit Collecting(poly::PhaseTimes* t) { poly::collecting_phase_times() = t; }
    ~Collecting() { poly::collecting_phase_times() = nullptr; }
  };
  const auto start = std::chrono::steady_clock::now();
  {
    const Collecting collecting(&times);
    solve_batch(s, x1s, x2s);
  }
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  py::dict out;
  for (int k = 0; k < static_cast<int>(poly::Phase::kCount); ++k) out[poly::kPhaseNames[k]] = times.seconds[k];
  out["total"] = total;
  return out;
}

}  // namespace

void bind_solvers(py::module_& m) {
  m.def("phase_profile", &phase_profile, py::arg("name"), py::arg("x1s"), py::arg("x2s"),
        "Seconds per phase of a Gröbner solver over a batch (scripts/bench_phases.py).");
  py::tuple phases(static_cast<int>(poly::Phase::kCount));
  for (int k = 0; k < static_cast<int>(poly::Phase::kCount); ++k) phases[k] = poly::kPhaseNames[k];
  m.attr("PHASE_NAMES") = phases;  // phase_profile's keys, in order, "total" aside
  py::list names;
  for (const SolverInfo& s : solver_table()) {
    const SolverInfo* sp = &s;
    m.def(s.name.c_str(),
          [sp](const DoubleArray& x1, const DoubleArray& x2) { return solve_one(*sp, x1, x2); },
          py::arg("x1"), py::arg("x2"), s.doc.c_str());
    m.def((s.name + "_batch").c_str(),
          [sp](const DoubleArray& x1s, const DoubleArray& x2s) { return solve_batch(*sp, x1s, x2s); },
          py::arg("x1s"), py::arg("x2s"), ("Batch version of " + s.name + ".").c_str());
    names.append(py::make_tuple(s.name, s.num_points, s.least_squares, s.max_solutions, s.essential,
                                s.single_lambda));
  }
  m.attr("SOLVER_TABLE") = names;
  // True in a build with -DRADIALINIT_BENCHMARK_VARIANTS=ON (the table then has the variants too).
  m.attr("BENCHMARK_VARIANTS") = benchmark_variants_built();
  py::tuple suffixes(benchmark_variant_suffixes().size());
  for (size_t i = 0; i < benchmark_variant_suffixes().size(); ++i) suffixes[i] = benchmark_variant_suffixes()[i];
  m.attr("BENCHMARK_VARIANT_SUFFIXES") = suffixes;
}

}  // namespace radialinit
