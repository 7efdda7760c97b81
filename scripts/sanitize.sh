#!/usr/bin/env bash
# Build radialinit._core with AddressSanitizer + UndefinedBehaviorSanitizer,
# float-cast-overflow included (cpp/CMakeLists.txt option RADIALINIT_SANITIZE)
# into its own venv and build directory, then run the solver and estimator tests
# under the sanitizers (and, with --fuzz N, N fuzz calls of scripts/fuzz_solvers.py).
#
#   scripts/sanitize.sh                   # build (incremental after the first time) + tests
#   scripts/sanitize.sh --fuzz 20000      # ... + 20 000 fuzz calls
#   scripts/sanitize.sh --tests "tests/test_two_view.py tests/test_ransac_stopping.py"
#                                         # only these test files (default: solvers + estimators)
#   scripts/sanitize.sh -- -k f_l_9pt     # extra pytest arguments after --
#
# Environment: ASAN_VENV (default $TMPDIR/radialinit-asan/venv), ASAN_BUILD_DIR
# (default $TMPDIR/radialinit-asan/build), JOBS (compile jobs, default 2).
# Exit status: non-zero on a failed test, a fuzz failure or any sanitizer report.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
WORK="${TMPDIR:-/tmp}/radialinit-asan"
VENV="${ASAN_VENV:-$WORK/venv}"
BUILD="${ASAN_BUILD_DIR:-$WORK/build}"
REPORTS="$WORK/reports"
FUZZ_CALLS=0
PYTEST_EXTRA=()
TEST_FILES=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --fuzz) FUZZ_CALLS="$2"; shift 2 ;;
    --tests) TEST_FILES="$2"; shift 2 ;;
    --) shift; PYTEST_EXTRA=("$@"); break ;;
    *) echo "usage: $0 [--fuzz N] [--tests \"FILE...\"] [-- pytest args]" >&2; exit 2 ;;
  esac
done

if [[ ! -x "$VENV/bin/python" ]]; then
  echo "== creating $VENV"
  python3 -m venv "$VENV"
  "$VENV/bin/pip" install -q --upgrade pip
  "$VENV/bin/pip" install -q "pycolmap>=4.2,<5" numpy scipy opencv-contrib-python-headless matplotlib tqdm \
    cmeel-eigen pybind11 scikit-build-core pytest hypothesis
fi

echo "== building with RADIALINIT_SANITIZE=ON into $BUILD"
CMAKE_BUILD_PARALLEL_LEVEL="${JOBS:-2}" "$VENV/bin/pip" install -q --no-build-isolation --no-deps -e "$ROOT" \
  -Cbuild-dir="$BUILD" -Ccmake.build-type=RelWithDebInfo -Ccmake.define.RADIALINIT_SANITIZE=ON

LIBASAN="$(gcc -print-file-name=libasan.so)"
LIBSTDCXX="$(gcc -print-file-name=libstdc++.so)"
for lib in "$LIBASAN" "$LIBSTDCXX"; do
  [[ -f "$lib" ]] || { echo "error: $lib not found (gcc -print-file-name)" >&2; exit 1; }
done
# The ASan runtime must come first. libstdc++ too: python does not link it, and
# without it ASan cannot intercept __cxa_throw ("CHECK failed: ... real___cxa_throw"
# at the first C++ exception, i.e. at the first ValueError raised from C++).
PRELOAD="$LIBASAN $LIBSTDCXX"
CORE="$(LD_PRELOAD="$PRELOAD" ASAN_OPTIONS=detect_leaks=0 "$VENV/bin/python" -c \
  'import radialinit._core as c; print(c.__file__)')"
if ! nm -D "$CORE" | grep __asan_ >/dev/null; then
  echo "error: $CORE is not instrumented (no __asan_ symbols)" >&2
  exit 1
fi
# GCC's -fsanitize=undefined leaves out float-cast-overflow: check that the build has it.
if ! nm -D "$CORE" | grep __ubsan_handle_float_cast_overflow >/dev/null; then
  echo "error: $CORE is not instrumented for float-cast-overflow" >&2
  exit 1
fi
echo "== instrumented extension: $CORE"

rm -rf "$REPORTS"
mkdir -p "$REPORTS"
export LD_PRELOAD="$PRELOAD"
export ASAN_OPTIONS="detect_leaks=0:halt_on_error=1:abort_on_error=1:log_path=$REPORTS/asan"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:log_path=$REPORTS/ubsan"
export PYTHONMALLOC=malloc  # let ASan see Python's and numpy's heap too

cd "$ROOT"
TESTS=()
if [[ -n "$TEST_FILES" ]]; then
  read -r -a TESTS <<<"$TEST_FILES"
else
  for t in tests/test_solvers*.py tests/test_two_view*.py tests/test_robust*.py tests/test_ransac*.py \
           tests/test_properties.py tests/test_public_validation.py; do
    [[ -f "$t" ]] && TESTS+=("$t")
  done
fi
echo "== pytest under ASan+UBSan: ${TESTS[*]}"
status=0
"$VENV/bin/python" -m pytest -q -p no:cacheprovider "${TESTS[@]}" "${PYTEST_EXTRA[@]}" || status=$?

if [[ "$FUZZ_CALLS" -gt 0 ]]; then
  echo "== $FUZZ_CALLS fuzz calls under ASan+UBSan"
  "$VENV/bin/python" scripts/fuzz_solvers.py --calls "$FUZZ_CALLS" --workers "${JOBS:-2}" || status=$?
fi

shopt -s nullglob
reports=("$REPORTS"/asan* "$REPORTS"/ubsan*)
if [[ ${#reports[@]} -gt 0 ]]; then
  echo "== ${#reports[@]} sanitizer report(s):"
  for r in "${reports[@]}"; do echo "--- $r"; cat "$r"; done
  exit 1
fi
if [[ $status -ne 0 ]]; then
  echo "== FAILED (exit status $status), no sanitizer report"
  exit "$status"
fi
echo "== CLEAN: tests passed, no AddressSanitizer or UndefinedBehaviorSanitizer report"
