# facet::sdk — the runtime. Sources: every sdk/src/*.cpp (several people add files here).
file(GLOB FACET_SDK_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(glm REQUIRED)
find_package(Threads REQUIRED)   # Avatar::create decodes the images on several threads
add_library(facet_sdk ${FACET_SDK_SOURCES})
add_library(facet::sdk ALIAS facet_sdk)
set_target_properties(facet_sdk PROPERTIES EXPORT_NAME sdk OUTPUT_NAME facet)
target_include_directories(facet_sdk PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(facet_sdk PUBLIC facet::format PRIVATE Eigen3::Eigen glm::glm Threads::Threads)
facet_set_warnings(facet_sdk)
# No fused multiply-adds from contraction: the kernels compiled for AVX-512 (which brings FMA) and
# the portable paths on CPUs with FMA must compute the texel coordinates with the same roundings
# as the SSE2 / AVX2 ones, so that every path gives the same pixels.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(facet_sdk PRIVATE -ffp-contract=off)
endif()
if(NOT FACET_SDK_SIMD)
  target_compile_definitions(facet_sdk PRIVATE FACET_SDK_NO_SIMD)
endif()
install(TARGETS facet_sdk EXPORT facetTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
foreach(sub text tools bench)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
