add_executable(curvemesh_cli curvemesh.cpp)
set_target_properties(curvemesh_cli PROPERTIES OUTPUT_NAME curvemesh)
target_link_libraries(curvemesh_cli PRIVATE curvemesh CLI11::CLI11)
