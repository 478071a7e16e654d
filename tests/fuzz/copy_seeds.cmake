# cmake -P copy_seeds.cmake: fills OUT with every .vol under SOURCE_DIR/scripts,
# the paper's scripts (PAPER) and the hand-written seeds (SEEDS). Globbed at
# run time, so scripts added later are picked up.
file(REMOVE_RECURSE "${OUT}")
file(MAKE_DIRECTORY "${OUT}")
file(GLOB_RECURSE scripts "${SOURCE_DIR}/scripts/*.vol")
foreach(f ${scripts})
  file(RELATIVE_PATH rel "${SOURCE_DIR}" "${f}")
  string(REPLACE "/" "_" flat "${rel}")
  configure_file("${f}" "${OUT}/${flat}" COPYONLY)
endforeach()
if(EXISTS "${PAPER}")
  configure_file("${PAPER}" "${OUT}/paper-scripts.vol" COPYONLY)
endif()
file(GLOB seeds "${SEEDS}/*")
foreach(f ${seeds})
  get_filename_component(name "${f}" NAME)
  configure_file("${f}" "${OUT}/seed_${name}" COPYONLY)
endforeach()
