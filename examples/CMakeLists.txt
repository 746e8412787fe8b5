# An example program built against an installed curvemesh:
#   cmake -S examples -B build-example -DCMAKE_PREFIX_PATH=<curvemesh's install prefix>
#   cmake --build build-example && build-example/mesh_part cad-samples/torus.step torus.msh
cmake_minimum_required(VERSION 3.16)
project(curvemesh_example LANGUAGES CXX)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(curvemesh 0.1 REQUIRED)

add_executable(mesh_part mesh_part.cpp)
target_link_libraries(mesh_part PRIVATE curvemesh::curvemesh)
# The helper process in which the volume stage runs TetGen, where this curvemesh is installed (also
# after the install tree was moved). Without it the library looks in the prefix it was built for.
target_compile_definitions(mesh_part PRIVATE CURVEMESH_TETGEN="$<TARGET_FILE:curvemesh::tetgen>")
