cmake_minimum_required(VERSION 3.25)
project(curvemesh VERSION 0.1.0 LANGUAGES CXX)

# curvemesh: CAD (STEP/IGES) -> valid curved quadratic tetrahedral mesh.
# Layout: one static library per stage (core, bezier, cad, surface, volume, curving, quality, io, pipeline),
# thin apps/ on top, GoogleTest tests per module under tests/.

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(CURVEMESH_BUILD_TESTS "Build the GoogleTest suite" ON)
option(CURVEMESH_PYTHON "Build the Python module (pybind11)" ON)
# The stage libraries also go into the Python module, a shared object.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
include(GNUInstallDirs)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
find_package(TBB REQUIRED)  # core/parallel.h (oneTBB, also a dependency of OCCT)
set(CURVEMESH_OCCT_COMPONENTS FoundationClasses ModelingData ModelingAlgorithms Visualization ApplicationFramework DataExchange)
find_package(OpenCASCADE REQUIRED COMPONENTS ${CURVEMESH_OCCT_COMPONENTS})
find_package(CGAL REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_path(TETGEN_INCLUDE_DIR tetgen.h REQUIRED)
find_library(TETGEN_LIBRARY NAMES tet REQUIRED)
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_path(METIS_INCLUDE_DIR metis.h REQUIRED)  # io/partition.cpp (--partitions)
find_library(METIS_LIBRARY metis REQUIRED)

add_compile_options(-Wall -Wextra -Wno-unused-parameter)

set(CURVEMESH_OCCT_LIBS TKernel TKMath TKG2d TKG3d TKGeomBase TKBRep TKGeomAlgo TKTopAlgo TKPrim
    TKBO TKBool TKShHealing TKMesh TKXSBase TKSTEP TKSTEPBase TKSTEPAttr TKSTEP209 TKIGES)

# curvemesh_module(NAME DEPS...): a static library from src/NAME/*.cpp, installed and exported as
# curvemesh::NAME (cmake/install.cmake).
function(curvemesh_module name)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${name}/*.cpp)
  set(headers $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  if(sources)
    add_library(curvemesh_${name} STATIC ${sources})
    target_include_directories(curvemesh_${name} PUBLIC ${headers} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
    target_link_libraries(curvemesh_${name} PUBLIC ${ARGN})
  else()  # a stage with headers only (or not written yet)
    add_library(curvemesh_${name} INTERFACE)
    target_include_directories(curvemesh_${name} INTERFACE ${headers})
    target_link_libraries(curvemesh_${name} INTERFACE ${ARGN})
  endif()
  set_target_properties(curvemesh_${name} PROPERTIES EXPORT_NAME ${name})
  set_property(GLOBAL APPEND PROPERTY CURVEMESH_MODULES curvemesh_${name})
endfunction()

# Extra include directories that a module's users in this build need too (the installed headers
# include none of them).
function(curvemesh_module_includes name)
  get_target_property(kind curvemesh_${name} TYPE)
  set(scope PUBLIC)
  if(kind STREQUAL "INTERFACE_LIBRARY")
    set(scope INTERFACE)
  endif()
  foreach(dir ${ARGN})
    target_include_directories(curvemesh_${name} SYSTEM ${scope} $<BUILD_INTERFACE:${dir}>)
  endforeach()
endfunction()

# OpenCASCADE's headers and libraries, for the targets that compile against OCCT: cad, surface (which
# meshes OCCT faces through cad's private src/cad/occt_model.h), the tests and make_samples.
add_library(curvemesh_occt INTERFACE)
target_include_directories(curvemesh_occt SYSTEM INTERFACE $<BUILD_INTERFACE:${OpenCASCADE_INCLUDE_DIR}>)
target_link_libraries(curvemesh_occt INTERFACE ${CURVEMESH_OCCT_LIBS})
# OCC_CATCH_SIGNALS turns OCCT's signals into exceptions (src/cad/faults.h), as in OCCT's own build;
# every target that includes OCCT's headers sees the same definition of them.
target_compile_definitions(curvemesh_occt INTERFACE OCC_CONVERT_SIGNALS)

curvemesh_module(core Eigen3::Eigen Threads::Threads TBB::tbb)
curvemesh_module(bezier curvemesh_core)
curvemesh_module(cad curvemesh_core)
target_link_libraries(curvemesh_cad PRIVATE curvemesh_occt)
curvemesh_module(surface curvemesh_cad CGAL::CGAL)
target_link_libraries(curvemesh_surface PRIVATE curvemesh_occt)
curvemesh_module(volume curvemesh_core)
target_link_libraries(curvemesh_volume PRIVATE CGAL::CGAL)  # the 2D layer's core (boundary_layer_2d.cpp)
# TetGen itself runs in the helper apps/curvemesh_tetgen.cpp, installed in libexec/curvemesh/; the
# library looks for it next to the running executable, then as installed (relative to it, then in
# the configured prefix), then where this build puts it (VolumeOptions::tetgen_helper).
set(CURVEMESH_HELPER_DIR ${CMAKE_INSTALL_LIBEXECDIR}/curvemesh)
file(RELATIVE_PATH tetgen_from_bin ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_LIBEXECDIR}/curvemesh)
target_compile_definitions(curvemesh_volume PRIVATE CURVEMESH_TETGEN_HELPER="$<TARGET_FILE:curvemesh_tetgen_app>"
  CURVEMESH_TETGEN_FROM_BIN="${tetgen_from_bin}"
  CURVEMESH_TETGEN_INSTALLED="${CMAKE_INSTALL_FULL_LIBEXECDIR}/curvemesh/curvemesh-tetgen")
curvemesh_module(quality curvemesh_cad curvemesh_bezier)
curvemesh_module(curving curvemesh_cad curvemesh_bezier ${CHOLMOD_LIBRARY})
curvemesh_module_includes(curving ${CHOLMOD_INCLUDE_DIR})
curvemesh_module(optimize curvemesh_cad curvemesh_bezier curvemesh_curving curvemesh_quality)
curvemesh_module(io curvemesh_core curvemesh_bezier ${METIS_LIBRARY})
target_include_directories(curvemesh_io SYSTEM PRIVATE ${METIS_INCLUDE_DIR})
curvemesh_module(pipeline curvemesh_cad curvemesh_surface curvemesh_volume curvemesh_curving
                 curvemesh_optimize curvemesh_quality curvemesh_io nlohmann_json::nlohmann_json)

# One target for users and tests: everything.
add_library(curvemesh INTERFACE)
target_link_libraries(curvemesh INTERFACE curvemesh_pipeline)
target_compile_features(curvemesh INTERFACE cxx_std_17)
add_library(curvemesh::curvemesh ALIAS curvemesh)

add_subdirectory(apps)
add_subdirectory(cad-samples)
if(CURVEMESH_PYTHON)
  # Debian's python3 (its numpy and meshio), not another interpreter first on PATH.
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
  add_subdirectory(python)
endif()
include(cmake/install.cmake)

if(CURVEMESH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
