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

# dempc pack convert: foreign packings there and back bit for bit, scenes naming them directly.
add_test(NAME apps_pack_convert
         COMMAND ${CMAKE_COMMAND} -DDEMPC=$<TARGET_FILE:dempc>
                 -DPACKINGS=${PROJECT_SOURCE_DIR}/data/packings
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/pack_convert
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_pack_convert.cmake)
set_tests_properties(apps_pack_convert PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=passive" TIMEOUT 300)

# dempc bench --peer yade on a 1000-sphere cell: Yade's converged C (all six columns, its own
# convergence test) must agree with dempc's exact C within 1e-4 of the largest diagonal entry.
# Both run the same linear network, so the difference is Yade's residual (stop at a spread of
# 1e-5 over 100 steps) plus the O(strain) = 1e-6 nonlinearity of its finite one-step strain.
# Exit 77 (skipped) where yade is not installed (.ci/install --peers installs it).
add_test(NAME peer_yade
         COMMAND dempc bench --peer yade --peer-scene ${CMAKE_CURRENT_SOURCE_DIR}/data/peer_1k.json
                 --peer-runs 1 --peer-max-difference 1e-4
                 --peer-out ${CMAKE_CURRENT_BINARY_DIR}/peer_yade.json)
set_tests_properties(peer_yade PROPERTIES LABELS peer SKIP_RETURN_CODE 77 TIMEOUT 600
                                          ENVIRONMENT "OMP_WAIT_POLICY=passive")
# Yade's SpherePack.load reads dempc's Yade text to the last bit (skipped without yade).
add_test(NAME peer_yade_packing
         COMMAND sh -c "command -v yade >/dev/null || { echo 'peer_yade_packing skipped: yade not \
found on PATH (.ci/install --peers installs it)'; exit 77; }; exec \"$@\""
                 sh ${CMAKE_COMMAND} -DDEMPC=$<TARGET_FILE:dempc>
                 -DPACKINGS=${PROJECT_SOURCE_DIR}/data/packings
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/yade_packing
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_yade_packing.cmake)
set_tests_properties(peer_yade_packing PROPERTIES LABELS peer SKIP_RETURN_CODE 77 TIMEOUT 300)
# A column outside 1..6 is refused by name, before Yade is looked for (so this runs everywhere).
add_test(NAME peer_yade_bad_columns
         COMMAND dempc bench --peer yade --peer-columns 1,7
                 --peer-out ${CMAKE_CURRENT_BINARY_DIR}/peer_bad.json)
set_tests_properties(peer_yade_bad_columns PROPERTIES LABELS peer
                     PASS_REGULAR_EXPRESSION "--peer-columns: '7' is not a column 1..6")

# dempc export --to lammps|pfc: the inputs carry the table's numbers and the packing exactly;
# a law the target does not take, an unknown phase or law, a parameter out of range are refused
# by name with nothing written.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME apps_export_files
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_export_files.py
                   $<TARGET_FILE:dempc> ${CMAKE_CURRENT_SOURCE_DIR}/data
                   ${CMAKE_CURRENT_BINARY_DIR}/export_files)
  set_tests_properties(apps_export_files PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=passive"
                                                    TIMEOUT 300)
  # dempc batch with per-phase contact laws: each phase as calibrate --law gives it alone; bad
  # per-phase laws refused by name (about 5 s on 2 cores).
  add_test(NAME apps_batch_laws
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_batch_laws.py
                   $<TARGET_FILE:dempc> ${CMAKE_CURRENT_SOURCE_DIR}/data
                   ${CMAKE_CURRENT_BINARY_DIR}/batch_laws)
  set_tests_properties(apps_batch_laws PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=passive"
                                                  TIMEOUT 300)
  # The Yade judge (tests/apps/peer_yade_export.py): dempc export -> yade on a 2k packing, and a
  # Yade-made packing and law -> dempc; Yade's converged C, E, nu within 1e-4 of dempc's both
  # ways. Exit 77 (skipped) where yade is not installed (.ci/install --peers installs it).
  add_test(NAME peer_yade_export
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/peer_yade_export.py
                   $<TARGET_FILE:dempc> ${CMAKE_CURRENT_SOURCE_DIR}/data/yade_cohfrict_2k.json
                   glass_yade ${CMAKE_CURRENT_BINARY_DIR}/peer_yade_export)
  set_tests_properties(peer_yade_export PROPERTIES LABELS peer SKIP_RETURN_CODE 77 TIMEOUT 900
                                                   ENVIRONMENT "OMP_WAIT_POLICY=passive")
endif()
# The ceramic range on the bundled 20k packing: nu = 0.31, 0.33 and -0.05 by calibrate
# --free-gap, each verified by an independent dempc run (about 15 s on 2 cores).
add_test(NAME apps_ceramic_reach
         COMMAND ${CMAKE_COMMAND} -DDEMPC=$<TARGET_FILE:dempc>
                 -DDATA=${CMAKE_CURRENT_SOURCE_DIR}/data
                 -DPACKING=${PROJECT_SOURCE_DIR}/data/packings/random_20k_seed1.json
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/ceramic_reach
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_reach.cmake)
set_tests_properties(apps_ceramic_reach
                     PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=passive" TIMEOUT 300)
