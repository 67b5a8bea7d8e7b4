# The layering check must catch each rule's violation: builds a tiny tree per rule in WORK_DIR,
# with one forbidden include, and expects check_layering.cmake to fail naming that file; the
# clean tree must pass.
# Run as: cmake -DCHECK=<check_layering.cmake> -DWORK_DIR=<dir> -P check_layering_rules.cmake

# Writes a tree whose only content is `file` including `include`, runs the check on it and
# returns its exit code and output.
function(check_tree name file include code_var output_var)
  set(tree ${WORK_DIR}/${name})
  file(REMOVE_RECURSE ${tree})
  file(WRITE ${tree}/core/rve/inclusion_geometry.hpp "#include \"core/cell.hpp\"\n")
  file(WRITE ${tree}/core/cell.hpp "#pragma once\n")
  if(file)
    file(APPEND ${tree}/${file} "${include}\n")
  endif()
  execute_process(COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${tree} -P ${CHECK}
                  RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
  set(${code_var} ${code} PARENT_SCOPE)
  set(${output_var} "${out}${err}" PARENT_SCOPE)
endfunction()

check_tree(clean "" "" code out)
if(NOT code EQUAL 0)
  message(FATAL_ERROR "a tree that keeps every rule was refused:\n${out}")
endif()

# name; file; forbidden include
set(cases
  "core_above|core/statics/solver.cpp|#include \"calibrate/calibrator.hpp\""
  "surrogate_dem|surrogate/fit.cpp|#include \"core/cell.hpp\""
  "calibrate_apps|calibrate/run.cpp|#include \"apps/report.hpp\""
  "base_engine|core/parallel.hpp|#include \"core/statics/bond_operator.hpp\""
  "explicit_statics|core/explicit/bonds.cpp|#include \"core/statics/bond_operator.hpp\""
  "statics_explicit|core/statics/solver.cpp|#include \"core/explicit/bonds.hpp\""
  "continuum_network|core/continuum/voxels.cpp|#include \"core/network/bond_network.hpp\""
  "continuum_rve|core/continuum/voxels.cpp|#include \"core/rve/builder.hpp\""
  "geometry_network|core/rve/inclusion_geometry.hpp|#include \"core/network/bond_network.hpp\""
  "packing_network|core/packing/generator.cpp|#include \"core/network/bond_network.hpp\""
  "network_elasticity|core/network/bonds.cpp|#include \"core/elasticity/elastic_tensor.hpp\""
  "statics_rve|core/statics/solver.cpp|#include \"core/rve/builder.hpp\""
  "core_distributed|core/statics/solver.cpp|#include \"distributed/petsc_session.hpp\""
  "calibrate_distributed|calibrate/run.cpp|#include \"distributed/petsc_session.hpp\""
  "distributed_calibrate|distributed/solve.cpp|#include \"calibrate/calibrator.hpp\""
  "distributed_json|distributed/solve.cpp|#include <nlohmann/json.hpp>"
  "engine_io|core/rve/analysis.cpp|#include \"core/io/scene.hpp\""
  "json_outside_io|core/statics/solver.cpp|#include <nlohmann/json.hpp>"
  "unknown_folder|core/misc/thing.cpp|#include \"core/cell.hpp\"")
foreach(case ${cases})
  string(REPLACE "|" ";" parts "${case}")
  list(GET parts 0 name)
  list(GET parts 1 file)
  list(GET parts 2 include)
  check_tree(${name} ${file} "${include}" code out)
  if(code EQUAL 0 OR NOT out MATCHES "${file}")
    message(FATAL_ERROR "${name}: ${file} with ${include} was not refused:\n${out}")
  endif()
endforeach()
message(STATUS "layering check: the clean tree passes and each of the rules' violations is refused")
