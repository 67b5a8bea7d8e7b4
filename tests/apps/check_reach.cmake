# `dempc calibrate --free-gap` on the bundled 20k packing reaches the edges of the ceramic range
# (zirconia nu = 0.31, a nitride 0.33, an auxetic -0.05), and an independent `dempc run` of a
# scene with each phase's calibrated local parameters gives E and nu within 1e-4.
# Arguments: -DDEMPC=<binary> -DDATA=<tests/apps/data> -DPACKING=<packing> -DOUT=<scratch>.
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})
include(${CMAKE_CURRENT_LIST_DIR}/helpers.cmake)

run(0 ${DEMPC} calibrate --phases ${DATA}/ceramic_reach_phases.json --packing ${PACKING}
    --no-cache --out ${OUT}/summary.json)
require_text("${last_error}" "note: K* < 1, shear stiffer than normal")
file(READ ${OUT}/summary.json summary)
# name, the accepted E interval (target +- 1e-4 E) and nu interval (target +- 1e-4).
set(phases "zirconia|1.9998e11|2.0002e11|0.3099|0.3101"
           "nitride|2.9997e11|3.0003e11|0.3299|0.3301"
           "auxetic|4.9995e10|5.0005e10|-0.0501|-0.0499")
set(i 0)
foreach(row IN LISTS phases)
  string(REPLACE "|" ";" fields "${row}")
  list(GET fields 0 name)
  list(GET fields 1 E_lo)
  list(GET fields 2 E_hi)
  list(GET fields 3 nu_lo)
  list(GET fields 4 nu_hi)
  string(JSON got_name GET "${summary}" phases ${i} name)
  if(NOT got_name STREQUAL name)
    message(FATAL_ERROR "phase ${i} is '${got_name}', expected '${name}'")
  endif()
  foreach(key E_star K_star gap_ratio radius_factor)
    string(JSON ${key} GET "${summary}" phases ${i} local ${key})
  endforeach()
  file(WRITE ${OUT}/${name}.json "{\"format\": \"dempc-scene\", \"version\": 1, \"units\": \"SI\",
  \"packing\": {\"file\": \"${PACKING}\"},
  \"bonding\": {\"gap_ratio\": ${gap_ratio}, \"interface_rule\": \"matrix\"},
  \"materials\": {\"m\": {\"E_star\": ${E_star}, \"K_star\": ${K_star},
                          \"radius_factor\": ${radius_factor}}},
  \"matrix\": \"m\", \"solver\": {\"type\": \"static\", \"load_cases\": \"all\"}}\n")
  run(0 ${DEMPC} run ${OUT}/${name}.json --out ${OUT}/${name}_run.json)
  file(READ ${OUT}/${name}_run.json result)
  string(JSON E GET "${result}" isotropic E)
  string(JSON nu GET "${result}" isotropic nu)
  if(E LESS E_lo OR E GREATER E_hi OR nu LESS nu_lo OR nu GREATER nu_hi)
    message(FATAL_ERROR "${name}: dempc run of the calibrated parameters gives E = ${E}, "
                        "nu = ${nu}; expected E in [${E_lo}, ${E_hi}], nu in [${nu_lo}, ${nu_hi}]")
  endif()
  message(STATUS "${name}: K* = ${K_star}, gap ${gap_ratio}: E = ${E}, nu = ${nu}")
  math(EXPR i "${i} + 1")
endforeach()
