add_executable(curvemesh_app curvemesh.cpp)
set_target_properties(curvemesh_app PROPERTIES OUTPUT_NAME curvemesh)
target_link_libraries(curvemesh_app PRIVATE curvemesh CLI11::CLI11)
