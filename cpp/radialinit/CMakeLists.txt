# radialinit_core: the solvers and the robust estimators as a static, position-
# independent library (the Python module links it; so can any C++ program).
# Every .cpp below radialinit/ except bindings/ is part of it: adding a solver is
# adding a file (re-run CMake to pick it up).
file(GLOB_RECURSE RADIALINIT_CORE_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
list(FILTER RADIALINIT_CORE_SOURCES EXCLUDE REGEX "/bindings/")

# radialinit/config.h: what this build contains (RADIALINIT_BENCHMARK_VARIANTS); included
# only where the variants are defined or listed (solvers/variants.h, registry.cpp).
if(RADIALINIT_BENCHMARK_VARIANTS)
  set(RADIALINIT_BENCHMARK_VARIANTS_VALUE 1)
else()
  set(RADIALINIT_BENCHMARK_VARIANTS_VALUE 0)
endif()
set(RADIALINIT_GENERATED_INCLUDE "${PROJECT_BINARY_DIR}/include")
configure_file(config.h.in "${RADIALINIT_GENERATED_INCLUDE}/radialinit/config.h" @ONLY)

add_library(radialinit_core STATIC ${RADIALINIT_CORE_SOURCES})
add_library(radialinit::radialinit_core ALIAS radialinit_core)
target_include_directories(radialinit_core PUBLIC
  "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>"
  "$<BUILD_INTERFACE:${RADIALINIT_GENERATED_INCLUDE}>"
  "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>")
target_link_libraries(radialinit_core PUBLIC "$<BUILD_INTERFACE:radialinit_eigen>" "$<INSTALL_INTERFACE:Eigen3::Eigen>")
target_compile_features(radialinit_core PUBLIC cxx_std_17)
# PIC: it is linked into the Python extension (a shared object), and may be into
# the users' shared libraries. Hidden visibility: its symbols are not re-exported
# from a shared object that links it (the extension module, or a user's).
set_target_properties(radialinit_core PROPERTIES
  POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON
  OUTPUT_NAME radialinit_core)
radialinit_compile_options(radialinit_core)
if(RADIALINIT_LTO)
  include(CheckIPOSupported)
  check_ipo_supported(RESULT ipo_ok OUTPUT ipo_why LANGUAGES CXX)
  if(ipo_ok)
    set_property(TARGET radialinit_core PROPERTY INTERPROCEDURAL_OPTIMIZATION ON)
  else()
    message(STATUS "radialinit: no link-time optimisation (${ipo_why})")
  endif()
endif()

if(RADIALINIT_INSTALL)
  include(CMakePackageConfigHelpers)
  # The public API (solvers.h, registry.h, estimate_two_view.h,
  # estimate_two_view_many.h) and every header they include; the ctest
  # `install_and_link` builds the example against the installed tree only.
  set(public_headers
    types.h
    solvers/solvers.h solvers/registry.h solvers/variants.h
    robust/estimate_two_view.h robust/estimate_two_view_many.h
    robust/epipolar_estimators.h robust/epipolar_residual.h robust/refine_epipolar.h
    robust/kernel_voting.h robust/ransac.h robust/sampling.h robust/relative_pose.h)
  foreach(h ${public_headers})
    get_filename_component(dir "${h}" DIRECTORY)
    install(FILES "${h}" DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/radialinit/${dir}")
  endforeach()
  install(FILES "${RADIALINIT_GENERATED_INCLUDE}/radialinit/config.h"
          DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/radialinit")
  install(TARGETS radialinit_core EXPORT radialinitTargets
          ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}")
  set(config_dir "${CMAKE_INSTALL_LIBDIR}/cmake/radialinit")
  install(EXPORT radialinitTargets NAMESPACE radialinit:: DESTINATION "${config_dir}")
  configure_package_config_file("${PROJECT_SOURCE_DIR}/cmake/radialinitConfig.cmake.in"
    "${PROJECT_BINARY_DIR}/radialinitConfig.cmake" INSTALL_DESTINATION "${config_dir}")
  write_basic_package_version_file("${PROJECT_BINARY_DIR}/radialinitConfigVersion.cmake"
    COMPATIBILITY SameMinorVersion)
  install(FILES "${PROJECT_BINARY_DIR}/radialinitConfig.cmake" "${PROJECT_BINARY_DIR}/radialinitConfigVersion.cmake"
          DESTINATION "${config_dir}")
endif()
