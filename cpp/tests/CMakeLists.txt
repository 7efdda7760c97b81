# C++ tests, run by ctest (CI: .ci/run). Each test executable returns non-zero
# on a failed check and prints what failed.
function(radialinit_test name)
  add_executable(${name} ${name}.cpp)
  target_include_directories(${name} PRIVATE "${PROJECT_SOURCE_DIR}/examples")  # synthetic_two_view.h
  target_link_libraries(${name} PRIVATE radialinit_core)
  radialinit_compile_options(${name})
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES TIMEOUT 300)
endfunction()

radialinit_test(test_core)              # every public solver, the estimators, the error paths
radialinit_test(test_polynomial)        # the Newton polisher of the Gröbner solvers
if(RADIALINIT_BENCHMARK_VARIANTS)
  radialinit_test(test_variants)        # the benchmark-only variants of this build
endif()

if(RADIALINIT_INSTALL)
  # Install into a scratch prefix and build the example as an outside project
  # against it (find_package(radialinit)): the installed headers are complete
  # and the exported target links.
  add_test(NAME install_and_link
           COMMAND "${CMAKE_COMMAND}"
                   "-DBUILD_DIR=${PROJECT_BINARY_DIR}"
                   "-DEXAMPLE_DIR=${PROJECT_SOURCE_DIR}/examples"
                   "-DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_and_link"
                   "-DEIGEN3_DIR=${Eigen3_DIR}"
                   "-DGENERATOR=${CMAKE_GENERATOR}"
                   "-DCXX=${CMAKE_CXX_COMPILER}"
                   "-DCONFIG=$<CONFIG>"
                   -P "${CMAKE_CURRENT_SOURCE_DIR}/install_and_link.cmake")
  set_tests_properties(install_and_link PROPERTIES TIMEOUT 600)
endif()
