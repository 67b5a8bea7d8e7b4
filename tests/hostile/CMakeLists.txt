# Hostile inputs: every case of cases.json is refused with exit 1..125, a message naming the key,
# option or file, and nothing written (run_hostile.py; cases built by make_cases.py).
find_package(Python3 COMPONENTS Interpreter)
if(NOT Python3_Interpreter_FOUND)
  message(WARNING "python3 not found: the hostile-input suite (tests/hostile) is not registered")
  return()
endif()
add_test(NAME hostile
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/run_hostile.py
                 $<TARGET_FILE:dempc> ${CMAKE_CURRENT_SOURCE_DIR}/cases.json
                 --work ${CMAKE_CURRENT_BINARY_DIR}/work)
set_tests_properties(hostile PROPERTIES TIMEOUT 600)
# The packing-loader cases: coordinates, radii, spec, overlaps, empty packings, paths.
add_test(NAME hostile_packing
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/run_hostile.py
                 $<TARGET_FILE:dempc> ${CMAKE_CURRENT_SOURCE_DIR}/cases_packing.json
                 --work ${CMAKE_CURRENT_BINARY_DIR}/work_packing)
set_tests_properties(hostile_packing PROPERTIES TIMEOUT 600)
