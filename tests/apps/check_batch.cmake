# `dempc batch` with one unreachable phase: the others are designed and tabled, the exit status
# says one failed; `dempc table list|show` and `dempc surrogate show` (and its --plot) read
# what it wrote; a gap-node surrogate is built, shown and mapped.
# Arguments: -DDEMPC=<binary> -DDATA=<folder> -DOUT=<scratch folder>.
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})
include(${CMAKE_CURRENT_LIST_DIR}/helpers.cmake)

set(small --particles 1500 --no-cache --samples 48 --max-degree 6)
run(2 ${DEMPC} batch ${DATA}/batch_phases.json ${small} --table ${OUT}/table.json
    --surrogate ${OUT}/surrogate.json --out ${OUT}/summary.json)
require_text("${last_error}" "1 of 3 phases could not be designed")
file(READ ${OUT}/summary.json summary)
string(JSON designed LENGTH "${summary}" phases)
string(JSON failed_name GET "${summary}" failed 0 name)
string(JSON failed_error GET "${summary}" failed 0 error)
if(NOT designed EQUAL 2 OR NOT failed_name STREQUAL "rubbery")
  message(FATAL_ERROR "expected 2 designed phases and 'rubbery' failed:\n${summary}")
endif()
require_text("${failed_error}" "out of reach")
foreach(i 0 1)
  string(JSON nu_error GET "${summary}" phases ${i} calibration achieved nu_error)
  string(JSON E_error GET "${summary}" phases ${i} calibration achieved E_error)
  if(nu_error GREATER 1e-4 OR nu_error LESS -1e-4 OR E_error GREATER 1e-4 OR E_error LESS -1e-4)
    message(FATAL_ERROR "phase ${i} misses 1e-4: nu error ${nu_error}, E error ${E_error}")
  endif()
endforeach()

run(0 ${DEMPC} table list ${OUT})
require_text("${last_output}" "table.json: 2 phases")
require_text("${last_output}" "surrogate.json: not a calibration table")
run(0 ${DEMPC} table show ${OUT}/table.json alumina)
require_text("${last_output}" "alumina: E* =")
run(0 ${DEMPC} table show ${OUT}/table.json --json)
string(JSON shown LENGTH "${last_output}")
if(NOT shown EQUAL 2)
  message(FATAL_ERROR "table show --json printed ${shown} phases, expected 2")
endif()
run(2 ${DEMPC} table show ${OUT}/table.json rubbery)
require_text("${last_error}" "glass")  # the message lists the phases the table holds

# `dempc run` takes a phase from the table by name and reproduces its targets.
file(WRITE ${OUT}/scene.json "{ \"format\": \"dempc-scene\", \"version\": 1, \"units\": \"SI\",
  \"packing\": { \"particles\": 1500, \"seed\": 1 }, \"bonding\": { \"gap_ratio\": 0.4 },
  \"materials\": { \"glass\": { \"calibration\": \"table.json\" } }, \"matrix\": \"glass\" }")
run(0 ${DEMPC} run ${OUT}/scene.json -o ${OUT}/run.json)
file(READ ${OUT}/run.json report)
string(JSON nu GET "${report}" isotropic nu)
string(JSON E GET "${report}" isotropic E)
if(nu LESS 0.2059 OR nu GREATER 0.2061 OR E LESS 77.992e9 OR E GREATER 78.008e9)
  message(FATAL_ERROR "dempc run of the tabled glass gives E ${E} Pa, nu ${nu}")
endif()

run(0 ${DEMPC} surrogate show ${OUT}/surrogate.json --K 5 --gap 0.4)
require_text("${last_output}" "nu =")
run(2 ${DEMPC} surrogate show ${OUT}/surrogate.json --K 500 --gap 0.4)
require_text("${last_error}" "outside the training domain")
# The reachability map: an SVG through gnuplot, or a clear refusal without it.
refused("must end in .svg" ${DEMPC} surrogate show ${OUT}/surrogate.json --plot ${OUT}/reach.png)
find_program(GNUPLOT gnuplot)
if(GNUPLOT)
  run(0 ${DEMPC} surrogate show ${OUT}/surrogate.json --plot ${OUT}/reach.svg)
  file(READ ${OUT}/reach.svg svg)
  require_text("${svg}" "<svg")
  require_text("${svg}" "nu every 0.05")
  require_text("${svg}" "coordination Z every 1")
else()
  refused("needs gnuplot" ${DEMPC} surrogate show ${OUT}/surrogate.json --plot ${OUT}/reach.svg)
endif()

# A gap-node surrogate over a wide box: shown per node, refused between nodes, mapped by row.
run(0 ${DEMPC} surrogate build --particles 1500 --no-cache --surrogate-K 0.2 1e4
    --surrogate-gap 0.1 1 --gap-nodes 3 --node-K-samples 9 --max-degree 6
    --surrogate ${OUT}/nodes.json)
run(0 ${DEMPC} surrogate show ${OUT}/nodes.json --K 5 --gap 0.4)
require_text("${last_output}" "gap-node surrogate over K* in [0.2, 10000]")
require_text("${last_output}" "max over nodes: nu")
require_text("${last_output}" "at K* = 5, gap ratio 0.4: nu =")
run(2 ${DEMPC} surrogate show ${OUT}/nodes.json --K 5 --gap 0.45)
require_text("${last_error}" "gap_ratio = 0.45 is not a node of the surrogate (nodes: 0.1, 0.4, 1)")
if(GNUPLOT)
  run(0 ${DEMPC} surrogate show ${OUT}/nodes.json --plot ${OUT}/reach_nodes.svg)
  file(READ ${OUT}/reach_nodes.svg svg)
  require_text("${svg}" "linear between the gap nodes")
  require_text("${svg}" "coordination Z at each gap node")
endif()

# A second batch reads the surrogate instead of building it.
run(2 ${DEMPC} batch ${DATA}/batch_phases.json ${small} --surrogate ${OUT}/surrogate.json
    --out ${OUT}/again.json)
file(READ ${OUT}/again.json again)
string(JSON built GET "${again}" surrogate built_now)
if(built)
  message(FATAL_ERROR "the second batch rebuilt the surrogate")
endif()
