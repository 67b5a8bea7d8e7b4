# Fault suite (tests/faults/fault_suite.py): SIGKILLs, concurrent writers, corruption, foreign
# and never-ending paths, file-size limits against calibrate and batch on a 1500-sphere cell.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME faults
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/fault_suite.py
                   $<TARGET_FILE:dempc> ${CMAKE_CURRENT_BINARY_DIR}/work)
  set_tests_properties(faults PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
else()
  message(STATUS "fault suite skipped: no python3 interpreter (install python3)")
endif()
