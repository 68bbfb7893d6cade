cmake_minimum_required(VERSION 3.25)
project(facet VERSION 0.1.0 LANGUAGES C CXX)

# Facet: multi-view talking-head avatars as glTF assets (see README.md).
# Layers: format <- sdk <- exporter; samples use only the public sdk headers.

option(FACET_BUILD_EXPORTER "Build the exporter (needs OpenCV, Ceres)" ON)
option(FACET_BUILD_SAMPLES "Build the samples (needs GLFW, espeak-ng)" ON)
option(FACET_BUILD_TESTS "Build the tests" ON)
option(FACET_BUILD_FUZZERS "Build libFuzzer harnesses (clang only)" OFF)
option(FACET_WERROR "Treat warnings as errors" OFF)
option(FACET_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FACET_SDK_SIMD "Build the SDK's SSE2 / AVX2 kernels (OFF: only the portable paths other CPUs run)" ON)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)

include(GNUInstallDirs)
include(cmake/FacetWarnings.cmake)

if(FACET_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(FACET_BUILD_TESTS)
  enable_testing()
endif()

add_subdirectory(format)
add_subdirectory(sdk)
if(FACET_BUILD_EXPORTER)
  add_subdirectory(exporter)
endif()
if(FACET_BUILD_SAMPLES AND EXISTS ${PROJECT_SOURCE_DIR}/samples/CMakeLists.txt)
  add_subdirectory(samples)
endif()
if(FACET_BUILD_TESTS OR FACET_BUILD_FUZZERS)
  add_subdirectory(tests)
endif()

include(cmake/FacetInstall.cmake)
