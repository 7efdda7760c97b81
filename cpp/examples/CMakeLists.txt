# The C++ example (two_view_example.cpp): built in this project's tree (then
# ctest runs it as `example_two_view`), or on its own against an installed
# radialinit, as any user project would:
#   cmake -S cpp/examples -B build-example -DCMAKE_PREFIX_PATH="<radialinit prefix>;<Eigen prefix>"
cmake_minimum_required(VERSION 3.18)
if(NOT TARGET radialinit::radialinit_core)
  project(radialinit_example LANGUAGES CXX)
  if(NOT CMAKE_BUILD_TYPE)
    set(CMAKE_BUILD_TYPE Release)
  endif()
  find_package(radialinit 0.1 REQUIRED)
endif()

add_executable(two_view_example two_view_example.cpp)
target_include_directories(two_view_example PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(two_view_example PRIVATE radialinit::radialinit_core)
if(TARGET radialinit_core)  # inside the radialinit build
  radialinit_compile_options(two_view_example)
  add_test(NAME example_two_view COMMAND two_view_example)
endif()
