find_package(Catch2 2 REQUIRED)
include(Catch)

# One test executable per layer; each links only the layer it tests (and that layer's dependencies).
function(dem_add_test_layer layer)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/*.cpp)
  add_executable(test_${layer} ${CMAKE_CURRENT_SOURCE_DIR}/catch_main.cpp ${sources})
  target_link_libraries(test_${layer} PRIVATE Catch2::Catch2 ${ARGN})
  target_compile_definitions(test_${layer} PRIVATE DEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  catch_discover_tests(test_${layer} TEST_PREFIX "${layer}: " PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=passive")
endfunction()

dem_add_test_layer(core dem::core nlohmann_json::nlohmann_json)
dem_add_test_layer(surrogate dem::surrogate nlohmann_json::nlohmann_json)
dem_add_test_layer(calibrate dem::calibrate nlohmann_json::nlohmann_json)
if(TARGET dempc)
  add_subdirectory(apps)     # end-to-end checks of the program's outputs
  add_subdirectory(hostile)  # hostile inputs: refused cleanly, nothing written
  add_subdirectory(faults)   # kills, concurrency, corruption and disk errors
  if(DEM_WITH_MPI)
    add_subdirectory(mpi)    # the MPI task farm and the distributed engines (label mpi)
  endif()
endif()
if(DEM_PYTHON_MODULE)
  add_subdirectory(python)  # pytest suites of the Python module and its examples
else()
  # One visible, skipped test that says why the Python suites did not run.
  add_test(NAME python_module COMMAND sh -c "echo 'Python tests skipped: ${DEM_PYTHON_WHY_NOT}'; exit 77")
  set_tests_properties(python_module PROPERTIES SKIP_RETURN_CODE 77)
endif()

# The folders are the architecture: each layer and each folder of core includes only what
# cmake/check_layering.cmake allows it; the second test shows the check refuses each violation.
add_test(NAME layering COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                               -P ${PROJECT_SOURCE_DIR}/cmake/check_layering.cmake)
add_test(NAME layering_rules
         COMMAND ${CMAKE_COMMAND} -DCHECK=${PROJECT_SOURCE_DIR}/cmake/check_layering.cmake
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/layering_rules
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layering_rules.cmake)
