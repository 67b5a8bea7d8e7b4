# pytest suites of the dempc Python module, one ctest per file, run with the interpreter the
# module was built for; skipped (exit 77) with the reason when numpy or pytest is missing.
set(DEM_PYTHON_TEST_ENV
    "PYTHONPATH=${CMAKE_BINARY_DIR}/python" "DEMPC_PYTHONPATH=${CMAKE_BINARY_DIR}/python"
    "DEMPC_SOURCE_DIR=${PROJECT_SOURCE_DIR}" "XDG_CACHE_HOME=${CMAKE_CURRENT_BINARY_DIR}/cache"
    "OMP_WAIT_POLICY=passive" "MPLBACKEND=Agg")
if(TARGET dempc)
  list(APPEND DEM_PYTHON_TEST_ENV "DEMPC_CLI=$<TARGET_FILE:dempc>")
endif()
foreach(suite api cli_equality examples)
  add_test(NAME python_${suite}
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/run_pytest.py
                   ${CMAKE_CURRENT_SOURCE_DIR}/test_${suite}.py
                   --basetemp=${CMAKE_CURRENT_BINARY_DIR}/tmp_${suite}
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(python_${suite} PROPERTIES ENVIRONMENT "${DEM_PYTHON_TEST_ENV}"
                       SKIP_RETURN_CODE 77 TIMEOUT 300 LABELS python)
endforeach()
