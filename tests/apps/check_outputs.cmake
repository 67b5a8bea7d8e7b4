# Runs `dempc homogenize --vtk` and `dempc sweep` on small cells and checks that the result JSON,
# the .vtu files, the CSV, the summary and (when gnuplot is installed) the SVG plots are produced
# and well-formed. Arguments: -DDEMPC=<binary> -DDATA=<folder> -DOUT=<scratch folder>.
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})
include(${CMAKE_CURRENT_LIST_DIR}/helpers.cmake)

# One RVE with VTK output: counts in the .vtu headers match the result's sphere and bond counts.
run(0 ${DEMPC} homogenize ${DATA}/small_gp.json --vtk ${OUT}/rve -o ${OUT}/rve.json --all-rules)
foreach(f rve.json rve_spheres.vtu rve_bonds.vtu)
  require_file(${OUT}/${f})
endforeach()
file(READ ${OUT}/rve.json result)
string(JSON bonds GET "${result}" network bonds)
string(JSON rules LENGTH "${result}" rules)
if(NOT rules EQUAL 4)
  message(FATAL_ERROR "expected 4 pore rules in rve.json, got ${rules}")
endif()
file(READ ${OUT}/rve_bonds.vtu vtu)
string(REGEX MATCH "NumberOfCells=\"([0-9]+)\"" _ "${vtu}")
if(NOT CMAKE_MATCH_1 EQUAL bonds)
  message(FATAL_ERROR "rve_bonds.vtu has ${CMAKE_MATCH_1} cells, the result ${bonds} bonds")
endif()
foreach(f rve_spheres.vtu rve_bonds.vtu)
  file(READ ${OUT}/${f} vtu)
  foreach(tag VTKFile UnstructuredGrid Piece Points Cells DataArray)
    string(REGEX MATCHALL "<${tag}[ >]" opened "${vtu}")
    string(REGEX MATCHALL "</${tag}>" closed "${vtu}")
    list(LENGTH opened n_open)
    list(LENGTH closed n_close)
    if(NOT n_open EQUAL n_close OR n_open EQUAL 0)
      message(FATAL_ERROR "${f}: <${tag}> opened ${n_open} times, closed ${n_close}")
    endif()
  endforeach()
endforeach()

# Three placements of the inclusions: the mean and its standard error, free boundaries averaged.
run(0 ${DEMPC} homogenize ${DATA}/small_ga.json --realisations 3 --fbc -o ${OUT}/r3.json)
require_text("${last_output}" "mean of 3 realisations")
file(READ ${OUT}/r3.json r3)
string(JSON realisations GET "${r3}" realisations)
string(JSON se GET "${r3}" standard_error C11)
if(NOT realisations EQUAL 3 OR NOT se GREATER 0)
  message(FATAL_ERROR "r3.json: expected 3 realisations and a positive standard error:\n${r3}")
endif()
refused("--realisations" ${DEMPC} homogenize ${DATA}/small_ga.json --realisations 0)
# Both commands with rule options read them through one place: unknown names are refused naming
# the option and the allowed rules.
refused("--interface-rule: unknown interface rule \"glue\"" ${DEMPC} homogenize
        ${DATA}/small_ga.json --interface-rule glue)
refused("--pore-rule: unknown pore rule \"drill\" (allowed: \"centre\", \"contact\", \"segment\", \"fibre\")"
        ${DEMPC} sweep ${DATA}/small_sweep.json -o ${OUT}/bad_rule --pore-rule drill)

# A small sweep with free boundaries: JSON, CSV, summary, gnuplot scripts and plots.
run(0 ${DEMPC} sweep ${DATA}/small_sweep.json -o ${OUT}/sweep)
foreach(f sweep.json sweep.csv summary.txt ga.gp ga.dat ga_points.dat gp.gp)
  require_file(${OUT}/sweep/${f})
endforeach()
file(STRINGS ${OUT}/sweep/sweep.csv rows)
list(LENGTH rows n_rows)
if(NOT n_rows EQUAL 6)
  message(FATAL_ERROR "sweep.csv: expected a header and 5 rows, got ${n_rows} lines")
endif()
file(READ ${OUT}/sweep/summary.txt summary)
if(NOT summary MATCHES "DEM FBC, f geometric")
  message(FATAL_ERROR "summary.txt lacks the FBC rows:\n${summary}")
endif()
find_program(GNUPLOT gnuplot)
if(GNUPLOT)
  foreach(f ga_E.svg ga_nu.svg gp_E.svg gp_nu.svg)
    require_file(${OUT}/sweep/${f})
    file(READ ${OUT}/sweep/${f} svg)
    if(NOT svg MATCHES "<svg" OR NOT svg MATCHES "</svg>")
      message(FATAL_ERROR "${f} is not a complete SVG document")
    endif()
  endforeach()
else()
  message(STATUS "gnuplot not installed: plots not checked (scripts were)")
endif()
# A reference file with an unknown key is refused, naming the key (every JSON read is checked).
file(WRITE ${OUT}/bad_reference.json "{ \"format\": \"dempc-reference\", \"version\": 1,
  \"units\": \"GPa\", \"cases\": { \"small\": { \"fraction\": 0.3,
  \"tensors\": { \"continuum\": { \"C11\": 100, \"C12\": 30, \"C44\": 35, \"C13\": 1 } } } } }")
file(READ ${DATA}/small_ga.json scene)
string(REPLACE "\"matrix\":" "\"reference\": { \"file\": \"bad_reference.json\", \"case\": \"small\" },
  \"matrix\":" scene "${scene}")
file(WRITE ${OUT}/bad_reference_scene.json "${scene}")
execute_process(COMMAND ${DEMPC} homogenize ${OUT}/bad_reference_scene.json
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
string(FIND "${err}" "C13 is not a known key" at)
if(rc EQUAL 0 OR at EQUAL -1)
  message(FATAL_ERROR "a reference file with an unknown key was not refused (${rc}):\n${err}")
endif()
message(STATUS "dempc homogenize and sweep outputs are complete")
