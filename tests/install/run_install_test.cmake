cmake_minimum_required(VERSION 3.25)
# Driven by tests/install/CMakeLists.txt (cmake -P). Every step stops with a message that names
# what failed; the consumer's own output is shown.
foreach(v FACET_BINARY_DIR WORK_DIR CONSUMER_SOURCE_DIR GOLDEN_ASSET CXX_COMPILER GENERATOR)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "run_install_test.cmake: -D${v}=... is required")
  endif()
endforeach()
if(NOT CONFIG)
  set(CONFIG Release)
endif()

set(prefix ${WORK_DIR}/prefix)
set(consumer_build ${WORK_DIR}/consumer-build)
set(frames ${WORK_DIR}/frames)
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${frames})

function(run_step what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (exit ${rc}):\n${out}\n${err}")
  endif()
  set(step_output "${out}" PARENT_SCOPE)
endfunction()

# 1. Install.
run_step("cmake --install ${FACET_BINARY_DIR} (is every target built?)"
  ${CMAKE_COMMAND} --install ${FACET_BINARY_DIR} --prefix ${prefix} --config ${CONFIG})
file(GLOB_RECURSE config_files ${prefix}/*/facetConfig.cmake)
if(NOT config_files)
  message(FATAL_ERROR "no facetConfig.cmake under ${prefix}")
endif()

# 2. Configure and build the consumer against the prefix only.
run_step("configuring the consumer project"
  ${CMAKE_COMMAND} -S ${CONSUMER_SOURCE_DIR} -B ${consumer_build} -G ${GENERATOR}
    -DCMAKE_BUILD_TYPE=${CONFIG} -DCMAKE_CXX_COMPILER=${CXX_COMPILER}
    -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_FIND_PACKAGE_NO_PACKAGE_REGISTRY=ON
    -DFACET_CONSUMER_EXPECT_TEXT=${EXPECT_TEXT})
run_step("building the consumer project" ${CMAKE_COMMAND} --build ${consumer_build} --config ${CONFIG})
file(GLOB_RECURSE exe ${consumer_build}/hello_frames ${consumer_build}/hello_frames.exe)
if(NOT exe)
  message(FATAL_ERROR "the consumer build produced no hello_frames executable")
endif()
list(GET exe 0 exe)

# 3. Run it on the demo asset when the demo has been run, else on the golden asset.
set(asset ${GOLDEN_ASSET})
if(DEMO_ASSET AND EXISTS ${DEMO_ASSET})
  set(asset ${DEMO_ASSET})
endif()
run_step("hello_frames ${asset}" ${exe} ${asset} ${frames})
message(STATUS "hello_frames on ${asset}:\n${step_output}")

# 4. Three PNGs that exist, are PNGs, and differ from each other.
set(hashes "")
foreach(i 0 1 2)
  set(png ${frames}/frame_${i}.png)
  if(NOT EXISTS ${png})
    message(FATAL_ERROR "missing ${png}")
  endif()
  file(READ ${png} magic LIMIT 8 HEX)
  if(NOT magic STREQUAL "89504e470d0a1a0a")
    message(FATAL_ERROR "${png} is not a PNG (starts with ${magic})")
  endif()
  file(SHA256 ${png} h)
  if(h IN_LIST hashes)
    message(FATAL_ERROR "${png} is identical to an earlier frame: the poses made no difference")
  endif()
  list(APPEND hashes ${h})
endforeach()
message(STATUS "install test passed: three different frames in ${frames}")
