# Runs a small `dempc bench --error` (N = 500 and 1000, two seeds, the explicit path at 500) and
# checks that its JSON, CSV and (when gnuplot is installed) SVG are produced and well-formed, that
# the error due to the solver tolerance falls as the tolerance tightens, and that --target-error
# recommends from the saved result (bench, homogenize) and refuses bad values naming the option.
# Arguments: -DDEMPC=<binary> -DSOURCE=<source tree> -DDATA=<tests/apps/data> -DOUT=<scratch>.
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})
include(${CMAKE_CURRENT_LIST_DIR}/helpers.cmake)

run(0 ${DEMPC} bench --error --sizes 500,1000 --seeds 2 --explicit-sizes 500 --explicit-seeds 1
    --scene ${SOURCE}/data/scenes/ga_50.json --out ${OUT}/eb.json --csv ${OUT}/eb.csv
    --plot ${OUT}/eb.svg)
foreach(f eb.json eb.csv eb.gp eb.dat)
  if(NOT EXISTS ${OUT}/${f})
    message(FATAL_ERROR "missing output ${OUT}/${f}")
  endif()
endforeach()

# JSON: format, references, and per static method (cell, rule, N) the solver error (against the
# same packing at the tightest tolerance), which must not grow as the tolerance tightens (rows of
# one method come in increasing tolerance order; the solver is deterministic) and must be larger
# at the loosest tolerance than at the tightest.
file(READ ${OUT}/eb.json doc)
string(JSON format GET "${doc}" format)
if(NOT format STREQUAL "dempc-error-bench")
  message(FATAL_ERROR "eb.json: format is '${format}'")
endif()
string(JSON C11 GET "${doc}" references ga_50 C11)
if(NOT C11 GREATER 1.6e11 OR NOT C11 LESS 1.7e11)
  message(FATAL_ERROR "eb.json: continuum C11 ${C11} Pa is not the issue's 168.8 GPa")
endif()
string(JSON rows LENGTH "${doc}" settings)
math(EXPR last "${rows} - 1")
set(previous_key "")
set(groups 0)
set(explicit_rows 0)
foreach(k RANGE ${last})
  string(JSON path GET "${doc}" settings ${k} path)
  if(NOT path STREQUAL "static")
    math(EXPR explicit_rows "${explicit_rows} + 1")
    continue()
  endif()
  string(JSON cell GET "${doc}" settings ${k} cell)
  string(JSON rule GET "${doc}" settings ${k} rule)
  string(JSON n GET "${doc}" settings ${k} particles)
  string(JSON tol GET "${doc}" settings ${k} tolerance)
  string(JSON se GET "${doc}" settings ${k} solver_error)
  string(JSON error GET "${doc}" settings ${k} error)
  string(JSON seeds GET "${doc}" settings ${k} seeds)
  if(NOT seeds EQUAL 2)
    message(FATAL_ERROR "row ${k}: ${seeds} seeds, asked for 2")
  endif()
  set(key "${cell}/${rule}/${n}")
  if(key STREQUAL previous_key)
    # Allow 1e-9 of noise where both are at rounding level.
    if(se LESS previous_se)
      if(previous_se GREATER 1e-9)
        message(FATAL_ERROR "${key}: solver error ${se} at tolerance ${tol} is below "
                            "${previous_se} at the tighter tolerance ${previous_tol}")
      endif()
    endif()
  else()
    if(NOT previous_key STREQUAL "" AND NOT previous_se GREATER first_se)
      message(FATAL_ERROR "${previous_key}: the solver error does not fall with the tolerance "
                          "(${previous_se} at the loosest, ${first_se} at the tightest)")
    endif()
    set(first_se ${se})
    math(EXPR groups "${groups} + 1")
  endif()
  set(previous_key "${key}")
  set(previous_se ${se})
  set(previous_tol ${tol})
endforeach()
if(NOT previous_se GREATER first_se)
  message(FATAL_ERROR "${previous_key}: the solver error does not fall with the tolerance")
endif()
# 2 sizes x (glass + at least the matrix, series and split interface rules).
if(groups LESS 8)
  message(FATAL_ERROR "eb.json: expected at least 8 static methods (2 N x glass + 3 rules), got "
                      "${groups}")
endif()
if(explicit_rows EQUAL 0)
  message(FATAL_ERROR "eb.json: no explicit rows")
endif()
string(JSON points LENGTH "${doc}" key_points)
string(JSON fits LENGTH "${doc}" scaling)
if(points EQUAL 0 OR fits EQUAL 0)
  message(FATAL_ERROR "eb.json: ${points} key points, ${fits} scaling fits")
endif()

# CSV: a header and one line per setting.
file(STRINGS ${OUT}/eb.csv lines)
list(LENGTH lines n_lines)
math(EXPR expected "${rows} + 1")
if(NOT n_lines EQUAL expected)
  message(FATAL_ERROR "eb.csv: ${n_lines} lines for ${rows} settings")
endif()
list(GET lines 0 header)
if(NOT header MATCHES "^cell,path,rule,particles,tolerance,seeds,error,")
  message(FATAL_ERROR "eb.csv: unexpected header ${header}")
endif()

find_program(GNUPLOT gnuplot)
if(GNUPLOT)
  file(READ ${OUT}/eb.svg svg)
  if(NOT svg MATCHES "<svg" OR NOT svg MATCHES "</svg>")
    message(FATAL_ERROR "eb.svg is not a complete SVG document")
  endif()
else()
  message(STATUS "gnuplot not installed: the plot was not checked (its script was)")
endif()

# Recommendations from the saved result.
run(0 ${DEMPC} bench --target-error 5% --error-bench ${OUT}/eb.json)
if(NOT last_output MATCHES "target error 5 % on E and nu")
  message(FATAL_ERROR "bench --target-error printed:\n${last_output}")
endif()
run(0 ${DEMPC} homogenize ${DATA}/small_ga.json --target-error 50% --error-bench ${OUT}/eb.json)
if(NOT last_output MATCHES "--target-error 50 %: picked N = [0-9]+ spheres and solver tolerance")
  message(FATAL_ERROR "homogenize --target-error printed:\n${last_output}")
endif()
# The shipped result (data/reference/error_bench.json), found from outside the source tree.
run(0 ${DEMPC} bench --target-error 1%)
if(NOT last_output MATCHES "data/reference/error_bench.json")
  message(FATAL_ERROR "bench --target-error 1% did not use the shipped result:\n${last_output}")
endif()
run(0 ${DEMPC} homogenize ${SOURCE}/data/scenes/ga_50.json --target-error 1%)
if(NOT last_output MATCHES "--target-error 1 %: picked N = [0-9]+ spheres")
  message(FATAL_ERROR "homogenize ga_50.json --target-error 1% printed:\n${last_output}")
endif()
# Out of reach: bench says so with the most accurate setting measured; homogenize refuses.
run(0 ${DEMPC} bench --target-error 1e-9 --error-bench ${OUT}/eb.json)
if(NOT last_output MATCHES "is not reached by any setting measured.*the most accurate is N = ")
  message(FATAL_ERROR "bench --target-error 1e-9 printed:\n${last_output}")
endif()
refused("not reached" ${DEMPC} homogenize ${DATA}/small_ga.json --target-error 1e-9
        --error-bench ${OUT}/eb.json)

# Bad values are refused, naming the option.
foreach(bad "0" "-1" "abc" "0%" "-0.5%" "150%" "1" "nan" "%" "0.5%%")
  refused("--target-error" ${DEMPC} bench --target-error=${bad} --error-bench ${OUT}/eb.json)
  refused("--target-error" ${DEMPC} homogenize ${DATA}/small_ga.json --target-error=${bad}
          --error-bench ${OUT}/eb.json)
  refused("--target-error" ${DEMPC} calibrate --name glass --E 78e9 --nu 0.206 --no-cache
          --target-error=${bad} --error-bench ${OUT}/eb.json)
endforeach()
# --target-error picks N and tolerance itself: giving them too is refused.
refused("--target-error" ${DEMPC} calibrate --name glass --E 78e9 --nu 0.206 --no-cache
        --target-error 1% --particles 1000 --error-bench ${OUT}/eb.json)
message(STATUS "dempc bench --error outputs are complete; --target-error picks and refuses")

# A saved result with a key the bench never writes is refused, naming the key.
file(READ ${OUT}/eb.json saved)
string(REPLACE "\"format\":" "\"colour\": \"blue\", \"format\":" saved "${saved}")
file(WRITE ${OUT}/eb_unknown_key.json "${saved}")
refused("colour is not a known key" ${DEMPC} bench --target-error 5%
        --error-bench ${OUT}/eb_unknown_key.json)
