# make_samples: writes the project's own STEP samples (committed next to it).
add_executable(make_samples make_samples.cpp)
target_link_libraries(make_samples PRIVATE curvemesh_cad curvemesh_occt TKSTEP TKXSBase TKPrim TKFillet TKOffset TKBool TKBO)
