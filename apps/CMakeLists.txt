add_executable(curvemesh_app curvemesh.cpp app_support.cpp)
set_target_properties(curvemesh_app PROPERTIES OUTPUT_NAME curvemesh)
target_link_libraries(curvemesh_app PRIVATE curvemesh CLI11::CLI11)

# curvemesh-check: certify (and optionally measure against a CAD) an existing .msh file.
add_executable(curvemesh_check_app curvemesh_check.cpp app_support.cpp)
set_target_properties(curvemesh_check_app PROPERTIES OUTPUT_NAME curvemesh-check)
target_link_libraries(curvemesh_check_app PRIVATE curvemesh CLI11::CLI11)
