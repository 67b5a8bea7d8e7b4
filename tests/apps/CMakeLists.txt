# End-to-end checks of the dempc program's RVE commands (outputs produced and well-formed).
add_test(NAME apps_rve_outputs
         COMMAND ${CMAKE_COMMAND} -DDEMPC=$<TARGET_FILE:dempc>
                 -DDATA=${CMAKE_CURRENT_SOURCE_DIR}/data
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/rve_outputs
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_outputs.cmake)
set_tests_properties(apps_rve_outputs
                     PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=passive" TIMEOUT 300)

# Batch inverse design, tables and surrogates through the program.
add_test(NAME apps_batch
         COMMAND ${CMAKE_COMMAND} -DDEMPC=$<TARGET_FILE:dempc>
                 -DDATA=${CMAKE_CURRENT_SOURCE_DIR}/data
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/batch_outputs
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_batch.cmake)
set_tests_properties(apps_batch PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=passive" TIMEOUT 300)

# dempc bench --error on a small grid: JSON, CSV and SVG parse, solver errors fall with the
# tolerance; --target-error recommends from the result and refuses bad values.
add_test(NAME apps_error_bench
         COMMAND ${CMAKE_COMMAND} -DDEMPC=$<TARGET_FILE:dempc> -DSOURCE=${PROJECT_SOURCE_DIR}
                 -DDATA=${CMAKE_CURRENT_SOURCE_DIR}/data
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/error_bench
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_error_bench.cmake)
set_tests_properties(apps_error_bench
                     PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=passive" TIMEOUT 300)

# dempc continuum on a scene and a sweep; dempc sweep reads the continuum table it wrote.
add_test(NAME apps_continuum
         COMMAND ${CMAKE_COMMAND} -DDEMPC=$<TARGET_FILE:dempc>
                 -DDATA=${CMAKE_CURRENT_SOURCE_DIR}/data
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/continuum
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_continuum.cmake)
set_tests_properties(apps_continuum PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=passive" TIMEOUT 300)

# dempc pack: JSON and binary packings run alike; sizes and jams refused with the right blame.
add_test(NAME apps_pack
         COMMAND ${CMAKE_COMMAND} -DDEMPC=$<TARGET_FILE:dempc>
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/pack
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_pack.cmake)
set_tests_properties(apps_pack PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=passive" TIMEOUT 300)
