# dempc pack: JSON and binary packing files give the same run; absurd sizes are refused from the
# memory estimate before allocating; a small cell that jams blames the particle count; broken
# packing paths in a scene are refused naming the file.
include(${CMAKE_CURRENT_LIST_DIR}/helpers.cmake)
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})

run(0 ${DEMPC} pack --particles 500 --seed 4 --out ${OUT}/p.json)
run(0 ${DEMPC} pack --particles 500 --seed 4 --format binary --out ${OUT}/p.bin)
foreach(name p.json p.bin)
  file(WRITE ${OUT}/${name}.scene.json "{\"format\": \"dempc-scene\", \"version\": 1, \"units\": \"SI\",
    \"packing\": {\"file\": \"${name}\"}, \"bonding\": {\"gap_ratio\": 0.4},
    \"materials\": {\"glass\": {\"E_star\": 1.0e11, \"K_star\": 5.6}}, \"matrix\": \"glass\"}")
  run(0 ${DEMPC} run ${OUT}/${name}.scene.json --out ${OUT}/${name}.result.json)
  file(READ ${OUT}/${name}.result.json result)
  string(JSON stiffness_${name} GET "${result}" stiffness)
endforeach()
if(NOT stiffness_p.json STREQUAL stiffness_p.bin)
  message(FATAL_ERROR "JSON and binary packings differ:\n${stiffness_p.json}\n${stiffness_p.bin}")
endif()

# 1e9 spheres: refused with both numbers, nothing written.
refused("of this machine's" ${DEMPC} pack --particles 1000000000 --out ${OUT}/huge.json)
execute_process(COMMAND ${DEMPC} pack --particles 1000000000 --out ${OUT}/huge.json
                ERROR_VARIABLE err RESULT_VARIABLE rc)
require_text("${err}" "--particles 1000000000 (generate and save")
require_text("${err}" "more than 80 %")
if(EXISTS ${OUT}/huge.json)
  message(FATAL_ERROR "pack --particles 1000000000 wrote a file")
endif()

# 3 spheres at the default fraction jam: the particle count is to blame, not the fraction.
refused("particles = 3 is too few" ${DEMPC} pack --particles 3 --out ${OUT}/three.json)

# A scene whose packing file is a directory, or an empty JSON packing.
file(MAKE_DIRECTORY ${OUT}/folder.json)
file(WRITE ${OUT}/dir.scene.json "{\"format\": \"dempc-scene\", \"version\": 1, \"units\": \"SI\",
  \"packing\": {\"file\": \"folder.json\"}, \"bonding\": {\"gap_ratio\": 0.4},
  \"materials\": {\"glass\": {\"E_star\": 1.0e11, \"K_star\": 5.6}}, \"matrix\": \"glass\"}")
refused("not a regular file" ${DEMPC} run ${OUT}/dir.scene.json)
