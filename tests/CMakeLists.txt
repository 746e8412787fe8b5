# Every tests/test_<module>_<topic>.cpp becomes its own executable test_<module>_<topic>,
# linked against the whole library and GoogleTest; ctest labels it with <module>.
find_package(GTest REQUIRED)
include(GoogleTest)

# Where the shared real-world corpus lives; tests skip cleanly when it is absent.
set(CURVEMESH_CAD_REAL_DIR "${CMAKE_SOURCE_DIR}/../shared/cad-real" CACHE PATH "Real CAD corpus")
get_filename_component(CURVEMESH_CAD_REAL_DIR "${CURVEMESH_CAD_REAL_DIR}" ABSOLUTE)

file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(source ${test_sources})
  get_filename_component(name ${source} NAME_WE)
  string(REGEX REPLACE "^test_([a-z]+)_.*$" "\\1" module ${name})
  add_executable(${name} ${source})
  # A module's tests link only that module, so one stage builds and tests on its own.
  if(TARGET curvemesh_${module})
    set(lib curvemesh_${module})
  else()
    set(lib curvemesh)
  endif()
  target_link_libraries(${name} PRIVATE ${lib} curvemesh_occt GTest::gtest GTest::gtest_main)  # tests build OCCT shapes
  if(module STREQUAL "curving" OR module STREQUAL "optimize")  # their tests certify meshes with quality (a stage above)
    target_link_libraries(${name} PRIVATE curvemesh_quality)
  endif()
  if(NOT TARGET curvemesh_${module})  # end-to-end tests run the apps
    add_dependencies(${name} curvemesh_app)
    if(TARGET curvemesh_check_app)
      add_dependencies(${name} curvemesh_check_app)
    endif()
  endif()
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/src)
  target_compile_definitions(${name} PRIVATE
    CURVEMESH_CAD_REAL_DIR="${CURVEMESH_CAD_REAL_DIR}"
    CURVEMESH_SAMPLES_DIR="${CMAKE_SOURCE_DIR}/cad-samples"
    CURVEMESH_BINARY_DIR="${CMAKE_BINARY_DIR}"
    CURVEMESH_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  gtest_discover_tests(${name} PROPERTIES LABELS ${module} DISCOVERY_TIMEOUT 60)
endforeach()

# Fuzz test of the CLI: deterministic mutations of the cad-samples and the corpus's small files
# (tests/fuzz_cli.py); fails on any signal, undocumented exit code, overrun of --time-limit, file
# left after a failure, or failure without a message. Without the corpus it mutates the samples only.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME fuzz_cli
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_cli.py --bin $<TARGET_FILE:curvemesh_app>
                   --samples ${CMAKE_SOURCE_DIR}/cad-samples --corpus ${CURVEMESH_CAD_REAL_DIR}
                   --cases 300 --seed 20261217 --jobs 2 --time-limit 6)
  set_tests_properties(fuzz_cli PROPERTIES LABELS fuzz TIMEOUT 1200)
endif()

# The stage graph (README, Layout): no stage includes a later one; and the check fails when one does.
add_test(NAME StageOrder.NoIncludeOfALaterStage
         COMMAND bash ${CMAKE_SOURCE_DIR}/scripts/check-stage-order.sh ${CMAKE_SOURCE_DIR})
add_test(NAME StageOrder.CheckFailsOnUpwardIncludes
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_stage_order_test.sh)
set_tests_properties(StageOrder.NoIncludeOfALaterStage StageOrder.CheckFailsOnUpwardIncludes
                     PROPERTIES LABELS layout)

# Install and package (cmake/install.cmake): the build installed to a temporary prefix runs, and
# examples/ builds against it with find_package(curvemesh) and writes a certified mesh. Both need the
# whole build (cpack builds what is missing first).
add_test(NAME Install.ExampleAgainstInstalledPrefix
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${CMAKE_COMMAND} ${CMAKE_BINARY_DIR}
                 ${CMAKE_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/cad-samples/torus.step "${CMAKE_CXX_COMPILER_LAUNCHER}")
# cpack -G DEB: the packages declare the Debian packages their binaries need, and their files run.
add_test(NAME Install.DebianPackages
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package_test.sh ${CMAKE_CPACK_COMMAND} ${CMAKE_BINARY_DIR}
                 ${CMAKE_SOURCE_DIR}/cad-samples/torus.step)
set_tests_properties(Install.ExampleAgainstInstalledPrefix Install.DebianPackages PROPERTIES LABELS install TIMEOUT 600)
# The packages on a fresh Debian 12 (scripts/fresh-debian-check.sh): a debootstrapped bookworm chroot
# installs them with apt, runs curvemesh and the Python module, and builds examples/ against them.
# Skipped (77) when not root, without debootstrap or network, unless CURVEMESH_FRESH_DEBIAN=required.
add_test(NAME FreshDebian.PackagesInstallAndRunOnBookworm
         COMMAND bash ${CMAKE_SOURCE_DIR}/scripts/fresh-debian-check.sh ${CMAKE_BINARY_DIR} ${CMAKE_CPACK_COMMAND})
set_tests_properties(FreshDebian.PackagesInstallAndRunOnBookworm PROPERTIES LABELS fresh-debian TIMEOUT 1500
                     SKIP_RETURN_CODE 77)
# Both run cpack, which first builds its preinstall target in this build tree.
set_tests_properties(Install.DebianPackages FreshDebian.PackagesInstallAndRunOnBookworm PROPERTIES RESOURCE_LOCK cpack)

# --partitions (tests/test_partitions.py): Gmsh's Python API reads the partitioned files back. The
# samples: also determinism, binary and 2.2 files, the VTU array, the Python module and the errors;
# three corpus files (skipped, exit 77, without the corpus).
if(Python3_Interpreter_FOUND)
  set(partition_args ${CMAKE_CURRENT_SOURCE_DIR}/test_partitions.py --bin $<TARGET_FILE:curvemesh_app>)
  if(CURVEMESH_PYTHON)
    list(APPEND partition_args --python-path ${CMAKE_BINARY_DIR}/python)
  endif()
  add_test(NAME Partitions.SamplesReadBackByGmsh
           COMMAND ${Python3_EXECUTABLE} ${partition_args} --samples ${CMAKE_SOURCE_DIR}/cad-samples/two_boxes.step)
  add_test(NAME Partitions.CorpusReadBackByGmsh
           COMMAND ${Python3_EXECUTABLE} ${partition_args} ${CURVEMESH_CAD_REAL_DIR}/cube_cylinder_2solids.step
                   ${CURVEMESH_CAD_REAL_DIR}/box_cyl_hole.stp ${CURVEMESH_CAD_REAL_DIR}/model1_trimmed_28f.igs)
  set_tests_properties(Partitions.SamplesReadBackByGmsh Partitions.CorpusReadBackByGmsh
                       PROPERTIES LABELS "io;partitions" TIMEOUT 600 SKIP_RETURN_CODE 77)
endif()

# The Python module (python/): a certified mesh as numpy arrays, meshio round trip, errors.
if(CURVEMESH_PYTHON)
  add_test(NAME Python.MeshAsNumpyArraysCertifiedOnTheCad
           COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${CMAKE_BINARY_DIR}/python
                   ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_python_module.py
                   ${CMAKE_SOURCE_DIR}/cad-samples/torus.step)
  set_tests_properties(Python.MeshAsNumpyArraysCertifiedOnTheCad PROPERTIES LABELS python TIMEOUT 300)
endif()
