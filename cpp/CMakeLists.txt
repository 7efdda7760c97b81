cmake_minimum_required(VERSION 3.18)
project(radialinit VERSION 0.1.0 LANGUAGES CXX)

# Targets:
#   radialinit_core  static library (position-independent) of the solvers and the
#                    robust estimators, with installed headers and a CMake package
#                    (find_package(radialinit) -> radialinit::radialinit_core);
#   _core            the pybind11 extension module radialinit._core, which links it;
#   tests/examples   C++ tests and the example, run by ctest.
# A pip install builds _core only; a plain `cmake -S cpp -B build && cmake --build
# build && ctest --test-dir build` builds the library, the tests and (if pybind11
# is found) the module.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
include(GNUInstallDirs)

# Tests and install rules by default only in a plain CMake build of this project
# itself: not in a pip build, not when a parent project add_subdirectory()s it.
if(SKBUILD OR NOT CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  set(_radialinit_standalone OFF)
else()
  set(_radialinit_standalone ON)
endif()

option(RADIALINIT_NATIVE "Compile with -march=native (never for distributed wheels)" OFF)
option(RADIALINIT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(RADIALINIT_BENCHMARK_VARIANTS
       "Also build the benchmark-only solver variants (_small, _std, _seed, _tuned, _unpolished, _unscaled)" OFF)
set(RADIALINIT_PYTHON "AUTO" CACHE STRING
    "Build the Python extension module _core: ON, OFF, or AUTO (ON in a pip build, else if pybind11 is found)")
set_property(CACHE RADIALINIT_PYTHON PROPERTY STRINGS AUTO ON OFF)
option(RADIALINIT_BUILD_TESTS "Build the C++ tests and the example (ctest)" ${_radialinit_standalone})
option(RADIALINIT_INSTALL "Install the C++ library, its headers and its CMake package" ${_radialinit_standalone})
# LTO of radialinit_core: 3-8 % faster solvers and estimators inside the Python
# module (measured: f_l1l2_12pt LO-RANSAC 105 vs 113 ms), as before the library was
# split out. Off for a library others link: it would then hold compiler-specific
# LTO objects instead of machine code.
# (Like pybind11's own LTO of the module: Release and MinSizeRel builds only.)
if(SKBUILD AND CMAKE_BUILD_TYPE MATCHES "^(Release|MinSizeRel)$" AND NOT RADIALINIT_SANITIZE)
  set(_radialinit_lto_default ON)
else()
  set(_radialinit_lto_default OFF)
endif()
option(RADIALINIT_LTO "Link-time optimisation of radialinit_core (default: ON in a pip Release build)"
       ${_radialinit_lto_default})

# ---------------------------------------------------------------- dependencies

# Python is needed for the module, and to find Eigen and pybind11 in pip wheels
# (cmeel-eigen, pybind11) when they are installed in the current environment.
if(RADIALINIT_PYTHON STREQUAL "ON" OR (RADIALINIT_PYTHON STREQUAL "AUTO" AND SKBUILD))
  find_package(Python 3.8 REQUIRED COMPONENTS Interpreter Development.Module)
  set(_radialinit_want_python ON)
elseif(RADIALINIT_PYTHON STREQUAL "AUTO")
  find_package(Python 3.8 COMPONENTS Interpreter Development.Module)
  set(_radialinit_want_python AUTO)
else()
  find_package(Python 3.8 COMPONENTS Interpreter)
  set(_radialinit_want_python OFF)
endif()

set(CMEEL_PREFIX "")
set(PYBIND11_CMAKE_DIR "")
if(Python_Interpreter_FOUND)
  # Eigen comes from the cmeel-eigen wheel: its CMake config lives under
  # <site-packages>/cmeel.prefix/share/eigen3/cmake.
  execute_process(
    COMMAND "${Python_EXECUTABLE}" -c "import cmeel, os; print(os.path.join(os.path.dirname(cmeel.__path__[0]), 'cmeel.prefix'))"
    OUTPUT_VARIABLE CMEEL_PREFIX OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  execute_process(
    COMMAND "${Python_EXECUTABLE}" -c "import pybind11; print(pybind11.get_cmake_dir())"
    OUTPUT_VARIABLE PYBIND11_CMAKE_DIR OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
endif()
if(CMEEL_PREFIX)
  list(APPEND CMAKE_PREFIX_PATH "${CMEEL_PREFIX}")
endif()
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# A pip build runs in a new isolated environment every time (/tmp/pip-build-env-*),
# and scikit-build-core then clears the CMake cache and the top-level CMakeFiles/ of
# build-dir (pyproject.toml). Headers copied to a fixed place in the build dir
# keep the compile commands identical from one pip install to the next, and the
# targets live in subdirectories (their objects are not under the top-level
# CMakeFiles/), so ninja reuses what an earlier pip install compiled.
function(radialinit_stable_copy name src_dir version out_var)
  set(dst "${PROJECT_BINARY_DIR}/_deps/${name}")
  set(stamp_file "${dst}.stamp")
  set(stamp "${version} ${src_dir}")
  set(have "")
  if(EXISTS "${stamp_file}")
    file(READ "${stamp_file}" have)
  endif()
  # The same version from another isolated environment: keep the copy (and its
  # timestamps). The path is in the stamp only to notice a different install.
  string(REGEX REPLACE " .*" "" have_version "${have}")
  if(NOT have_version STREQUAL version OR NOT EXISTS "${dst}")
    file(REMOVE_RECURSE "${dst}")
    file(COPY "${src_dir}/" DESTINATION "${dst}")
    file(WRITE "${stamp_file}" "${stamp}")
  endif()
  set(${out_var} "${dst}" PARENT_SCOPE)
endfunction()

add_library(radialinit_eigen INTERFACE)
if(SKBUILD)
  get_target_property(_eigen_includes Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
  list(GET _eigen_includes 0 _eigen_include)
  radialinit_stable_copy(eigen3 "${_eigen_include}" "${Eigen3_VERSION}" _eigen_copy)
  target_include_directories(radialinit_eigen SYSTEM INTERFACE "${_eigen_copy}")
else()
  target_link_libraries(radialinit_eigen INTERFACE Eigen3::Eigen)
endif()

set(RADIALINIT_BUILD_PYTHON OFF)
if(NOT _radialinit_want_python STREQUAL "OFF")
  if(PYBIND11_CMAKE_DIR AND SKBUILD)
    execute_process(COMMAND "${Python_EXECUTABLE}" -c "import pybind11; print(pybind11.__version__)"
                    OUTPUT_VARIABLE _pybind11_version OUTPUT_STRIP_TRAILING_WHITESPACE)
    get_filename_component(_pybind11_root "${PYBIND11_CMAKE_DIR}/../../.." ABSOLUTE)
    radialinit_stable_copy(pybind11 "${_pybind11_root}" "${_pybind11_version}" _pybind11_copy)
    set(pybind11_DIR "${_pybind11_copy}/share/cmake/pybind11" CACHE PATH "pybind11 CMake config" FORCE)
  elseif(PYBIND11_CMAKE_DIR)
    list(APPEND CMAKE_PREFIX_PATH "${PYBIND11_CMAKE_DIR}")
  endif()
  if(_radialinit_want_python STREQUAL "ON")
    find_package(pybind11 CONFIG REQUIRED)
    set(RADIALINIT_BUILD_PYTHON ON)
  else()
    find_package(pybind11 CONFIG QUIET)
    if(pybind11_FOUND AND Python_Development.Module_FOUND)
      set(RADIALINIT_BUILD_PYTHON ON)
    else()
      message(STATUS "radialinit: pybind11 or the Python headers not found, not building the Python module _core")
    endif()
  endif()
endif()

# ---------------------------------------------------------------- targets

# Compile options shared by every target compiled from our sources.
function(radialinit_compile_options target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wno-unused-parameter)
  if(RADIALINIT_NATIVE)
    target_compile_options(${target} PRIVATE -march=native)
  endif()
  if(RADIALINIT_SANITIZE)
    # float-cast-overflow (an out-of-range double -> int cast) is not part of GCC's -fsanitize=undefined.
    set(sanitizers address,undefined,float-cast-overflow)
    target_compile_options(${target} PRIVATE -fsanitize=${sanitizers} -fno-omit-frame-pointer
                                             -fno-sanitize-recover=undefined,float-cast-overflow)
    target_link_options(${target} PUBLIC -fsanitize=${sanitizers})
  endif()
endfunction()

add_subdirectory(radialinit)             # radialinit_core
if(RADIALINIT_BUILD_PYTHON)
  add_subdirectory(radialinit/bindings)  # _core
endif()

if(RADIALINIT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  add_subdirectory(examples)
endif()

message(STATUS "radialinit: Python module ${RADIALINIT_BUILD_PYTHON}, benchmark variants "
               "${RADIALINIT_BENCHMARK_VARIANTS}, C++ tests ${RADIALINIT_BUILD_TESTS}, install ${RADIALINIT_INSTALL}, "
               "LTO ${RADIALINIT_LTO}")
