# `dempc continuum` on one scene and on a sweep, then `dempc sweep` reading the continuum table it
# wrote; bad options and a broken table are refused by name.
# Arguments: -DDEMPC=<binary> -DDATA=<folder> -DOUT=<scratch folder>.
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})
include(${CMAKE_CURRENT_LIST_DIR}/helpers.cmake)

# One scene: two resolutions and their extrapolation, with the scene's phase moduli.
run(0 ${DEMPC} continuum ${DATA}/small_ga.json --fraction 0.4 --resolution 8 16 -o ${OUT}/one.json)
require_text("${last_output}" "extrapolated")
file(READ ${OUT}/one.json one)
string(JSON format GET "${one}" format)
string(JSON solutions LENGTH "${one}" solutions)
string(JSON scheme GET "${one}" scheme)
string(JSON c11 GET "${one}" C11_GPa)
if(NOT format STREQUAL "dempc-continuum-result" OR NOT solutions EQUAL 2 OR
   NOT scheme STREQUAL "spectral" OR c11 LESS 140 OR c11 GREATER 150)
  message(FATAL_ERROR "unexpected continuum result:\n${one}")
endif()

# A sweep: the table, then the DEM sweep measured against it.
file(WRITE ${OUT}/gp.json "{ \"format\": \"dempc-scene\", \"version\": 1, \"units\": \"SI\",
  \"packing\": { \"particles\": 1500, \"seed\": 1 },
  \"materials\": { \"glass\": { \"E_star\": 1.0e11, \"K_star\": 5.7, \"E\": 78.0e9, \"nu\": 0.206 } },
  \"matrix\": \"glass\", \"inclusions\": { \"kind\": \"pore\", \"fraction\": 0.2 } }")
file(WRITE ${OUT}/sweep.json "{ \"format\": \"dempc-sweep\", \"version\": 1,
  \"continuum\": \"${OUT}/table.json\",
  \"series\": [
    { \"name\": \"ga\", \"scene\": \"${DATA}/small_ga.json\", \"fractions\": [0.0, 0.2, 0.4] },
    { \"name\": \"gp\", \"scene\": \"${OUT}/gp.json\", \"fractions\": [0.2] } ] }")
run(0 ${DEMPC} continuum --sweep ${OUT}/sweep.json --resolution 8 16 -o ${OUT}/table.json)
file(READ ${OUT}/table.json table)
string(JSON ga_cells LENGTH "${table}" series ga cells)
string(JSON gp_scheme GET "${table}" series gp scheme)
if(NOT ga_cells EQUAL 3 OR NOT gp_scheme STREQUAL "rotated")
  message(FATAL_ERROR "unexpected continuum table:\n${table}")
endif()
run(0 ${DEMPC} sweep ${OUT}/sweep.json -o ${OUT}/sweep --no-plots)
file(READ ${OUT}/sweep/summary.txt summary)
require_text("${summary}" "DEM vs continuum (FFT spectral")
require_text("${summary}" "DEM vs continuum (FFT rotated")
file(READ ${OUT}/sweep/sweep.json result)
string(JSON compared GET "${result}" series 0 continuum compared)
string(JSON rows LENGTH "${result}" series 0 continuum rows)
if(NOT compared OR NOT rows EQUAL 3)
  message(FATAL_ERROR "sweep.json: expected the G/A series compared at 3 fractions")
endif()

# Refusals.
run(2 ${DEMPC} continuum ${DATA}/small_ga.json --resolution 15)
require_text("${last_error}" "resolutions must be ascending even numbers")
run(2 ${DEMPC} continuum ${DATA}/small_ga.json --resolution 8 1024)
require_text("${last_error}" "--resolution 1024 needs about")
run(2 ${DEMPC} continuum ${DATA}/small_ga.json --scheme fast)
require_text("${last_error}" "--scheme")
run(2 ${DEMPC} continuum ${DATA}/small_gp.json)
require_text("${last_error}" "materials.glass has no continuum moduli")
run(105 ${DEMPC} continuum)
require_text("${last_error}" "give a scene file or --sweep")
run(2 ${DEMPC} continuum --sweep ${OUT}/sweep.json)
require_text("${last_error}" "--out")
file(WRITE ${OUT}/table.json "{ \"format\": \"dempc-reference\", \"version\": 1 }")
run(2 ${DEMPC} sweep ${OUT}/sweep.json -o ${OUT}/sweep2 --no-plots)
require_text("${last_error}" "format")
message(STATUS "dempc continuum: scene, sweep table and sweep comparison checked")
