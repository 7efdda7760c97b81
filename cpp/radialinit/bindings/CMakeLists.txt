# The extension module radialinit._core: the bindings, linked with radialinit_core.
# Its file lands at the top of the build tree (build/_core.cpython-*.so), where
# pip's install step and the source-tree symlink plugin/radialinit/_core*.so expect it.
file(GLOB RADIALINIT_BINDING_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
pybind11_add_module(_core ${RADIALINIT_BINDING_SOURCES})
target_link_libraries(_core PRIVATE radialinit_core)
set_target_properties(_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}")
radialinit_compile_options(_core)
if(SKBUILD)  # into the wheel's radialinit/ package
  install(TARGETS _core LIBRARY DESTINATION radialinit)
endif()
