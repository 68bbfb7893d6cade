# External consumers of the golden asset, run through Node (label "consumer"):
#   - Khronos glTF-Validator: 0 errors, 0 warnings (infos about our extension are expected)
#   - three.js GLTFLoader: loads the file, sees every morph target by name
#   - glTF-Transform: reads the document (meshes, targets, images, cameras)
# The Node packages come from package.json here (scripts/setup runs npm install). A missing
# node_modules makes the tests SKIP with a message (exit code 77), not fail.
find_program(FACET_NODE_EXE node)
set(golden ${FACET_TEST_DATA_DIR}/golden/facet_golden_v1.glb)
if(NOT FACET_NODE_EXE)
  message(STATUS "node not found: tests/consumers are not registered (install Node.js, then run scripts/setup)")
  return()
endif()
foreach(script gltf_validator three_loader gltf_transform)
  add_test(NAME consumer.${script} COMMAND ${FACET_NODE_EXE} ${CMAKE_CURRENT_SOURCE_DIR}/${script}.mjs ${golden}
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(consumer.${script} PROPERTIES LABELS "consumer" SKIP_RETURN_CODE 77)
endforeach()
# The Draco variant through the Khronos validator as well (three.js would need its Draco decoder).
add_test(NAME consumer.gltf_validator_draco
  COMMAND sh -c "\"$1\" --out \"$2\" --draco >/dev/null && exec \"$3\" \"$4\" \"$2\""
          facet_draco $<TARGET_FILE:facet-golden> ${CMAKE_CURRENT_BINARY_DIR}/draco.glb ${FACET_NODE_EXE}
          ${CMAKE_CURRENT_SOURCE_DIR}/gltf_validator.mjs
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(consumer.gltf_validator_draco PROPERTIES LABELS "consumer" SKIP_RETURN_CODE 77)
