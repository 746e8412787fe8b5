add_executable(curvemesh_app curvemesh.cpp app_support.cpp triangle_cli.cpp)
set_target_properties(curvemesh_app PROPERTIES OUTPUT_NAME curvemesh)
target_link_libraries(curvemesh_app PRIVATE curvemesh CLI11::CLI11)

# curvemesh-check: certify (and optionally measure against a CAD) an existing .msh file.
add_executable(curvemesh_check_app curvemesh_check.cpp app_support.cpp)
set_target_properties(curvemesh_check_app PROPERTIES OUTPUT_NAME curvemesh-check)
target_link_libraries(curvemesh_check_app PRIVATE curvemesh CLI11::CLI11)

# curvemesh-tetgen: the process in which the volume stage runs TetGen (src/volume/tetgen_process.cpp).
add_executable(curvemesh_tetgen_app curvemesh_tetgen.cpp)
set_target_properties(curvemesh_tetgen_app PROPERTIES OUTPUT_NAME curvemesh-tetgen)
target_include_directories(curvemesh_tetgen_app PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_include_directories(curvemesh_tetgen_app SYSTEM PRIVATE ${TETGEN_INCLUDE_DIR})
target_link_libraries(curvemesh_tetgen_app PRIVATE ${TETGEN_LIBRARY})
add_dependencies(curvemesh_volume curvemesh_tetgen_app)
