# Runs facet-golden and compares its output byte for byte with the committed golden asset.
execute_process(COMMAND ${GOLDEN_EXE} --out ${OUT} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "facet-golden failed (${rc})")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${OUT} ${EXPECTED} RESULT_VARIABLE diff)
if(NOT diff EQUAL 0)
  message(FATAL_ERROR "regenerated asset ${OUT} differs from the committed ${EXPECTED}; if the change is intended, "
                      "regenerate it with: facet-golden --out tests/golden/facet_golden_v1.glb")
endif()
