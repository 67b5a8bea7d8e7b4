# Yade reads dempc's SpherePack text to the last bit: dempc writes the bundled LAMMPS 2k packing
# --to yade, Yade (SpherePack.load) reads it and writes every number back with Python's repr
# (shortest round trip), and dempc reads that file to the same JSON, byte for byte.
# The ctest skips it (exit 77) where yade is not on PATH.
include(${CMAKE_CURRENT_LIST_DIR}/helpers.cmake)
find_program(YADE yade REQUIRED)
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})
run(0 ${DEMPC} pack convert ${PACKINGS}/lammps_2k.data --out ${OUT}/P.json)
run(0 ${DEMPC} pack convert ${OUT}/P.json --to yade --out ${OUT}/P.txt)
file(WRITE ${OUT}/echo.py "from yade import pack
sp = pack.SpherePack()
sp.load('${OUT}/P.txt')
with open('${OUT}/by_yade.txt', 'w') as f:
    f.write('##PERIODIC:: %r %r %r\\n' % tuple(sp.cellSize))
    for c, r in sp:
        f.write('%r %r %r %r\\n' % (c[0], c[1], c[2], r))
print('YADE-READ', len(sp))
")
run(0 ${YADE} -n -x ${OUT}/echo.py)
require_text("${last_output}" "YADE-READ 2000")
run(0 ${DEMPC} pack convert ${OUT}/by_yade.txt --out ${OUT}/P2.json)
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${OUT}/P.json ${OUT}/P2.json
                RESULT_VARIABLE differ)
if(differ)
  message(FATAL_ERROR "the packing Yade read back differs from dempc's")
endif()
