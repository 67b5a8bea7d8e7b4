# The dempc Python module: dempc/__init__.py and its C++ part dempc/_core, built into
# <build>/python so that PYTHONPATH=build/python imports it from the build tree.
set(DEM_PYTHON_DIR ${CMAKE_BINARY_DIR}/python/dempc)

# The report builders of `dempc run` and `dempc homogenize` live in apps/; the module compiles
# the same files so its reports are the commands' reports.
set(DEM_PYTHON_APP_SOURCES
    ${PROJECT_SOURCE_DIR}/apps/report.cpp ${PROJECT_SOURCE_DIR}/apps/explicit_report.cpp
    ${PROJECT_SOURCE_DIR}/apps/sample_builder.cpp ${PROJECT_SOURCE_DIR}/apps/rve_setup.cpp
    ${PROJECT_SOURCE_DIR}/apps/rve_report.cpp ${PROJECT_SOURCE_DIR}/apps/reference_io.cpp
    ${PROJECT_SOURCE_DIR}/apps/preflight.cpp ${PROJECT_SOURCE_DIR}/apps/scene_run.cpp)
file(GLOB DEM_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
pybind11_add_module(dempc_python MODULE NO_EXTRAS ${DEM_PYTHON_SOURCES} ${DEM_PYTHON_APP_SOURCES})
target_link_libraries(dempc_python PRIVATE dem::calibrate dem::surrogate dem::core
                      nlohmann_json::nlohmann_json)
target_compile_definitions(dempc_python PRIVATE DEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(dempc_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY
                                               ${DEM_PYTHON_DIR})

# The libraries go into a shared object: position-independent code. -fno-semantic-interposition
# keeps GCC inlining within each library as without -fPIC (the same code, the same results).
foreach(lib dem_core dem_surrogate dem_calibrate dem_farm)
  set_target_properties(${lib} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_compile_options(${lib} PRIVATE $<$<CXX_COMPILER_ID:GNU>:-fno-semantic-interposition>)
endforeach()

# The pure-Python part and the type stub, copied next to the extension.
set(DEM_PYTHON_FILES __init__.py __init__.pyi py.typed)
foreach(file ${DEM_PYTHON_FILES})
  configure_file(${CMAKE_CURRENT_SOURCE_DIR}/dempc/${file} ${DEM_PYTHON_DIR}/${file} COPYONLY)
endforeach()

# cmake --install: <prefix>/${DEM_PYTHON_INSTALL_DIR}/dempc (Debian's python3 searches
# /usr/local/lib/python3/dist-packages for the default prefix /usr/local).
set(DEM_PYTHON_INSTALL_DIR "lib/python3/dist-packages"
    CACHE STRING "Where cmake --install puts the dempc package, relative to the prefix")
install(TARGETS dempc_python LIBRARY DESTINATION ${DEM_PYTHON_INSTALL_DIR}/dempc)
list(TRANSFORM DEM_PYTHON_FILES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/dempc/)
install(FILES ${DEM_PYTHON_FILES} DESTINATION ${DEM_PYTHON_INSTALL_DIR}/dempc)
