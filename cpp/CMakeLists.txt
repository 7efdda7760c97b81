cmake_minimum_required(VERSION 3.18)
project(radialinit LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

option(RADIALINIT_NATIVE "Compile with -march=native (never for distributed wheels)" OFF)
option(RADIALINIT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

find_package(Python 3.8 REQUIRED COMPONENTS Interpreter Development.Module)

# Eigen comes from the cmeel-eigen wheel: its CMake config lives under
# <site-packages>/cmeel.prefix/share/eigen3/cmake.
execute_process(
  COMMAND "${Python_EXECUTABLE}" -c "import cmeel, os; print(os.path.join(os.path.dirname(cmeel.__path__[0]), 'cmeel.prefix'))"
  OUTPUT_VARIABLE CMEEL_PREFIX OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
execute_process(
  COMMAND "${Python_EXECUTABLE}" -c "import pybind11; print(pybind11.get_cmake_dir())"
  OUTPUT_VARIABLE PYBIND11_CMAKE_DIR OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
list(APPEND CMAKE_PREFIX_PATH "${CMEEL_PREFIX}" "${PYBIND11_CMAKE_DIR}")
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(pybind11 CONFIG REQUIRED)

# Every .cpp below radialinit/ is part of the extension: adding a solver is
# adding a file (re-run CMake to pick it up).
file(GLOB_RECURSE RADIALINIT_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/radialinit/*.cpp")

pybind11_add_module(_core ${RADIALINIT_SOURCES})
target_include_directories(_core PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(_core PRIVATE Eigen3::Eigen)
target_compile_options(_core PRIVATE -Wall -Wextra -Wno-unused-parameter)
if(RADIALINIT_NATIVE)
  target_compile_options(_core PRIVATE -march=native)
endif()
if(RADIALINIT_SANITIZE)
  # float-cast-overflow (an out-of-range double -> int cast) is not part of GCC's -fsanitize=undefined.
  set(RADIALINIT_SANITIZERS address,undefined,float-cast-overflow)
  target_compile_options(_core PRIVATE -fsanitize=${RADIALINIT_SANITIZERS} -fno-omit-frame-pointer
                                       -fno-sanitize-recover=undefined,float-cast-overflow)
  target_link_options(_core PRIVATE -fsanitize=${RADIALINIT_SANITIZERS})
endif()

install(TARGETS _core LIBRARY DESTINATION radialinit)
