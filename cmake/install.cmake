# Install rules, the CMake package (find_package(curvemesh) -> curvemesh::curvemesh) and the Debian
# packages made by `cpack -G DEB`: curvemesh (the tools) and curvemesh-dev (headers, the static
# module libraries, the CMake files).
#
# The module libraries are installed as they are built (static, one per stage) and exported as
# curvemesh::<stage>; curvemesh::curvemesh links them all. A static library's private dependencies
# (OCCT for cad and surface, CHOLMOD for curving) reach the consumer's link line only, through the
# export, so its compile line gets no OCCT or SuiteSparse include path.
include(CMakePackageConfigHelpers)

set(CURVEMESH_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/curvemesh)
get_property(curvemesh_modules GLOBAL PROPERTY CURVEMESH_MODULES)
set_target_properties(curvemesh_occt PROPERTIES EXPORT_NAME occt)
set_target_properties(curvemesh_tetgen_app PROPERTIES EXPORT_NAME tetgen)

install(TARGETS curvemesh_app curvemesh_check_app RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
install(TARGETS curvemesh_tetgen_app EXPORT curvemeshTargets RUNTIME DESTINATION ${CURVEMESH_HELPER_DIR} COMPONENT runtime)
install(FILES LICENSE README.md DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT runtime)

install(TARGETS ${curvemesh_modules} curvemesh curvemesh_occt EXPORT curvemeshTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev)
install(DIRECTORY include/curvemesh DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev)
install(EXPORT curvemeshTargets NAMESPACE curvemesh:: DESTINATION ${CURVEMESH_CMAKE_DIR} COMPONENT dev)
configure_package_config_file(cmake/curvemeshConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/curvemeshConfig.cmake
                              INSTALL_DESTINATION ${CURVEMESH_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/curvemeshConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)  # 0.x: a minor release may change the API
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/curvemeshConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/curvemeshConfigVersion.cmake
        DESTINATION ${CURVEMESH_CMAKE_DIR} COMPONENT dev)

# The package installs where the build was configured to (CMAKE_INSTALL_PREFIX, /usr for a Debian
# package): the library looks for curvemesh-tetgen there.
set(CPACK_PACKAGE_NAME curvemesh)
set(CPACK_PACKAGE_CONTACT "curvemesh developers <curvemesh@users.noreply.github.com>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "CAD (STEP/IGES) to certified curved quadratic tetrahedral meshes")
set(CPACK_PACKAGING_INSTALL_PREFIX ${CMAKE_INSTALL_PREFIX})
set(CPACK_GENERATOR DEB)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL runtime dev)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME curvemesh)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SECTION science)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SHLIBDEPS ON)  # dpkg-shlibdeps: libocct-*, libtbb12, libcholmod3, libmetis5, ...
# The module is built for this python3's ABI, returns numpy arrays and converts them to meshio's Mesh
# (to_meshio: without python3-meshio a fresh Debian 12 raises ModuleNotFoundError).
if(CURVEMESH_PYTHON)
  math(EXPR next_minor "${Python3_VERSION_MINOR} + 1")
  set(CPACK_DEBIAN_RUNTIME_PACKAGE_DEPENDS
      "python3 (>= ${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}), python3 (<< ${Python3_VERSION_MAJOR}.${next_minor}), python3-numpy, python3-meshio")
endif()
set(CPACK_DEBIAN_DEV_PACKAGE_NAME curvemesh-dev)
set(CPACK_DEBIAN_DEV_PACKAGE_SECTION libdevel)
# What curvemeshConfig.cmake finds (find_dependency) and the static libraries link.
set(CPACK_DEBIAN_DEV_PACKAGE_DEPENDS
    "curvemesh (= ${PROJECT_VERSION}), libocct-foundation-dev, libocct-modeling-data-dev, libocct-modeling-algorithms-dev, libocct-data-exchange-dev, libocct-ocaf-dev, libocct-visualization-dev, libtbb-dev, libeigen3-dev, libcgal-dev, libsuitesparse-dev, libmetis-dev, nlohmann-json3-dev")
include(CPack)
