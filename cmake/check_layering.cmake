# The folders are the architecture. Fails when a file includes a folder its layer may not see:
#   apps -> calibrate -> core, calibrate -> surrogate; surrogate knows no DEM; core sees nothing
#   above it; farm (the MPI ranks) moves bytes, sees only core's base (its error types) and is
#   used by calibrate and apps; apps -> distributed (the PETSc engine, MPI builds) -> core: only
#   apps include it, and it includes neither JSON nor the layers beside it. Inside core, each
#   sub-folder sees only the folders below it in this table (files directly in core/ are the base
#   every folder sees, and see only each other):
#     packing    base
#     network    base, packing
#     elasticity base
#     statics    base, packing, network, elasticity
#     explicit   base, packing, network, elasticity        (never statics: two separate engines)
#     rve        base, packing, network, elasticity, statics
#     continuum  base, elasticity, rve/inclusion_geometry  (never the bond network)
#     io         everything in core
#   and only core/io/ includes nlohmann (JSON is an edge of core, not part of an engine).
# Run as: cmake -DSOURCE_DIR=<tree> -P check_layering.cmake
cmake_policy(SET CMP0057 NEW)  # if(... IN_LIST ...)
set(violations "")

# Appends "<file>: <include line>" to `violations` for every line of `file` that matches `regex`
# (and not the optional third argument, an exception).
function(forbid file regex)
  file(STRINGS ${file} hits REGEX "${regex}")
  foreach(hit ${hits})
    if(ARGC GREATER 2 AND hit MATCHES "${ARGV2}")
      continue()
    endif()
    list(APPEND violations "${file}: ${hit}")
  endforeach()
  set(violations "${violations}" PARENT_SCOPE)
endfunction()

# Layers of the tree.
file(GLOB_RECURSE core_files ${SOURCE_DIR}/core/*.hpp ${SOURCE_DIR}/core/*.cpp)
file(GLOB_RECURSE surrogate_files ${SOURCE_DIR}/surrogate/*.hpp ${SOURCE_DIR}/surrogate/*.cpp)
file(GLOB_RECURSE calibrate_files ${SOURCE_DIR}/calibrate/*.hpp ${SOURCE_DIR}/calibrate/*.cpp)
file(GLOB_RECURSE farm_files ${SOURCE_DIR}/farm/*.hpp ${SOURCE_DIR}/farm/*.cpp)
file(GLOB_RECURSE distributed_files ${SOURCE_DIR}/distributed/*.hpp
     ${SOURCE_DIR}/distributed/*.cpp)
foreach(f ${core_files})
  forbid(${f} "#include \"(calibrate|surrogate|farm|apps|distributed)/")
endforeach()
foreach(f ${surrogate_files})
  forbid(${f} "#include \"(core|calibrate|farm|apps|distributed)/")
endforeach()
foreach(f ${farm_files})
  forbid(${f} "#include \"(calibrate|surrogate|apps|distributed|core/[a-z_]+/)")
endforeach()
foreach(f ${calibrate_files})
  forbid(${f} "#include \"(apps|distributed)/")
endforeach()
foreach(f ${distributed_files})
  forbid(${f} "#include \"(calibrate|surrogate|apps)/")
  forbid(${f} "#include [<\"]nlohmann/")
endforeach()

# Folders inside core: what each may include (besides its own folder and the base).
set(core_folders packing network elasticity statics explicit rve continuum io)
set(allowed_packing "")
set(allowed_network "packing")
set(allowed_elasticity "")
set(allowed_statics "packing;network;elasticity")
set(allowed_explicit "packing;network;elasticity")
set(allowed_rve "packing;network;elasticity;statics")
set(allowed_continuum "elasticity")
set(allowed_io "${core_folders}")

foreach(f ${core_files})
  file(RELATIVE_PATH rel ${SOURCE_DIR}/core ${f})
  string(REGEX MATCH "^[a-z_]+/" folder "${rel}")
  string(REPLACE "/" "" folder "${folder}")
  if(NOT folder)
    # The base: no sub-folder at all.
    forbid(${f} "#include \"core/[a-z_]+/")
    continue()
  endif()
  if(NOT folder IN_LIST core_folders)
    list(APPEND violations "${f}: core/${folder}/ is not a folder of the layering table")
    continue()
  endif()
  foreach(other ${core_folders})
    if(NOT other STREQUAL folder AND NOT other IN_LIST allowed_${folder})
      if(folder STREQUAL "continuum" AND other STREQUAL "rve")
        # The continuum sees the inclusions' geometry only, not the bond network built on them.
        forbid(${f} "#include \"core/rve/" "core/rve/inclusion_geometry\\.hpp\"")
      else()
        forbid(${f} "#include \"core/${other}/")
      endif()
    endif()
  endforeach()
  if(NOT folder STREQUAL "io")
    forbid(${f} "#include [<\"]nlohmann/")
  endif()
endforeach()
# What the continuum may see of rve/ must itself see only the base.
forbid(${SOURCE_DIR}/core/rve/inclusion_geometry.hpp "#include \"core/[a-z_]+/")

if(violations)
  string(REPLACE ";" "\n" violations "${violations}")
  message(FATAL_ERROR "layering violations:\n${violations}")
endif()
message(STATUS "layering: every include stays within its layer's table")
