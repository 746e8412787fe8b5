# The Python module: build/python/curvemesh/ is an importable package (the extension _curvemesh and
# __init__.py); installed into Debian's dist-packages with the tools.
pybind11_add_module(_curvemesh curvemesh_python.cpp)
target_link_libraries(_curvemesh PRIVATE curvemesh_pipeline)
set(CURVEMESH_PYTHON_PACKAGE_DIR ${CMAKE_BINARY_DIR}/python/curvemesh)
set_target_properties(_curvemesh PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CURVEMESH_PYTHON_PACKAGE_DIR})
configure_file(curvemesh/__init__.py ${CURVEMESH_PYTHON_PACKAGE_DIR}/__init__.py COPYONLY)
set(CURVEMESH_PYTHON_INSTALL_DIR lib/python3/dist-packages/curvemesh CACHE STRING
    "Where the Python package is installed, relative to the prefix (Debian's layout)")
install(TARGETS _curvemesh LIBRARY DESTINATION ${CURVEMESH_PYTHON_INSTALL_DIR} COMPONENT runtime)
install(FILES curvemesh/__init__.py DESTINATION ${CURVEMESH_PYTHON_INSTALL_DIR} COMPONENT runtime)
