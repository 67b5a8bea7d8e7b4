# dempc pack convert: the README's round trip on the bundled Yade file (dempc -> LAMMPS -> dempc
# bit-identical), every foreign form there and back, scenes naming foreign files directly (same
# stiffness as the converted JSON), the overlap warning, and refusals naming line and option.
include(${CMAKE_CURRENT_LIST_DIR}/helpers.cmake)
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})

run(0 ${DEMPC} pack convert ${PACKINGS}/yade_2k.txt --out ${OUT}/P.json)
require_text("${last_output}" "\"from\": \"yade\"")
foreach(to lammps pfc csv yade)
  run(0 ${DEMPC} pack convert ${OUT}/P.json --to ${to} --out ${OUT}/P.${to})
  run(0 ${DEMPC} pack convert ${OUT}/P.${to} --out ${OUT}/P2.${to}.json)
  require_text("${last_output}" "\"from\": \"${to}\"")
  execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${OUT}/P.json ${OUT}/P2.${to}.json
                  RESULT_VARIABLE differ)
  if(differ)
    message(FATAL_ERROR "dempc -> ${to} -> dempc is not bit-identical")
  endif()
endforeach()
run(0 ${DEMPC} pack convert ${OUT}/P.json --to binary --out ${OUT}/P.bin)

# A scene naming the Yade file, one naming the LAMMPS file and one naming the converted JSON
# give the same stiffness tensor.
macro(scene name packing)
  file(WRITE ${OUT}/${name}.scene.json "{\"format\": \"dempc-scene\", \"version\": 1, \"units\": \"SI\",
    \"packing\": ${packing}, \"bonding\": {\"gap_ratio\": 0.4},
    \"materials\": {\"glass\": {\"E_star\": 1.0e11, \"K_star\": 5.6}}, \"matrix\": \"glass\"}")
endmacro()
scene(yade "{\"file\": \"${PACKINGS}/yade_2k.txt\"}")
scene(yade_named "{\"file\": \"${PACKINGS}/yade_2k.txt\", \"format\": \"yade\"}")
scene(json "{\"file\": \"P.json\"}")
scene(lammps "{\"file\": \"P.lammps\", \"format\": \"lammps\"}")
foreach(name yade yade_named json lammps)
  run(0 ${DEMPC} run ${OUT}/${name}.scene.json --out ${OUT}/${name}.result.json)
  file(READ ${OUT}/${name}.result.json result)
  string(JSON stiffness_${name} GET "${result}" stiffness)
endforeach()
foreach(name yade_named json lammps)
  if(NOT stiffness_${name} STREQUAL stiffness_yade)
    message(FATAL_ERROR "scene on ${name} differs from the Yade file:\n${stiffness_${name}}")
  endif()
endforeach()

# The CSV in mm needs its cell and scale: on the command line or in the scene.
run(0 ${DEMPC} pack convert ${PACKINGS}/plain_500_mm.csv --cell 1.5 1.5 1.5 --scale 1e-3
    --out ${OUT}/csv.json)
scene(csv "{\"file\": \"${PACKINGS}/plain_500_mm.csv\", \"cell\": [1.5, 1.5, 1.5], \"scale\": 1e-3}")
scene(csv_json "{\"file\": \"csv.json\"}")
foreach(name csv csv_json)
  run(0 ${DEMPC} run ${OUT}/${name}.scene.json --out ${OUT}/${name}.result.json)
  file(READ ${OUT}/${name}.result.json result)
  string(JSON stiffness_${name} GET "${result}" stiffness)
endforeach()
if(NOT stiffness_csv STREQUAL stiffness_csv_json)
  message(FATAL_ERROR "scene on the mm CSV differs from its converted JSON")
endif()

# The PFC export overlaps a little: read, with the largest overlap reported and a warning.
run(0 ${DEMPC} pack convert ${PACKINGS}/pfc_500.csv --out ${OUT}/pfc.json)
require_text("${last_error}" "warning: packing file")
require_text("${last_error}" "within the accepted 0.1")
require_text("${last_output}" "\"overlapping_pairs\"")

# Refusals: nothing written, the line, the option or the key named.
file(WRITE ${OUT}/bad.data "t\n\n2 atoms\n0 1 xlo xhi\n0 1 ylo yhi\n0 1 zlo zhi\n\nAtoms # sphere\n\n1 1 0.2 1 0.5 0.5\n")
refused("line 10: has 6 columns" ${DEMPC} pack convert ${OUT}/bad.data --out ${OUT}/bad.json)
refused("states no periodic cell" ${DEMPC} pack convert ${PACKINGS}/plain_500_mm.csv --out ${OUT}/bad.json)
refused("--cell takes 3 numbers" ${DEMPC} pack convert ${PACKINGS}/plain_500_mm.csv --cell 1 2 3 4
        --out ${OUT}/bad.json)
refused("--from must be one of" ${DEMPC} pack convert ${OUT}/P.json --from xyz --out ${OUT}/bad.json)
refused("--to must name a format" ${DEMPC} pack convert ${OUT}/P.json --to auto --out ${OUT}/bad.json)
refused("do not give one" ${DEMPC} pack convert ${OUT}/P.json --cell 1 1 1 --out ${OUT}/bad.json)
if(EXISTS ${OUT}/bad.json)
  message(FATAL_ERROR "a refused conversion wrote its output")
endif()
scene(bad_format "{\"file\": \"P.json\", \"format\": \"gro\"}")
refused("packing.format must be one of" ${DEMPC} run ${OUT}/bad_format.scene.json)
scene(bad_scale "{\"file\": \"P.json\", \"scale\": -1}")
refused("scale" ${DEMPC} run ${OUT}/bad_scale.scene.json)
refused("--particles is required" ${DEMPC} pack --out ${OUT}/bad.json)
