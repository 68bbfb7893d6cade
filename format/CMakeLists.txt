# facet::format — the FACET_talking_head data model, glTF (.glb) read/write, semantic validation,
# image codecs, and the facet-validate / facet-golden tools.
#
# Dependencies: tinygltf (header only here: our own translation unit compiles it with Draco decode
# enabled, so the prebuilt TinyGLTF::TinyGLTF shared library, which lacks Draco, is NOT linked),
# Draco (decode and encode of the rigid primitive), nlohmann_json, GLM, stb (headers only; the
# stb_image / stb_image_write implementations are compiled privately with static linkage).
find_package(TinyGLTF CONFIG REQUIRED)
find_package(draco CONFIG REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(glm REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FACET_STB REQUIRED stb)

add_library(facet_format
  src/error.cpp
  src/image_codec.cpp
  src/glb_container.cpp
  src/draco_rigid.cpp
  src/json_fields.cpp
  src/gltf_reader.cpp
  src/gltf_writer.cpp
  src/glb_file.cpp
  src/tinygltf_draco.cpp
  src/validate.cpp
  src/synthetic_asset.cpp
  src/animation.cpp
  src/landmarks.cpp)
add_library(facet::format ALIAS facet_format)
set_target_properties(facet_format PROPERTIES EXPORT_NAME format OUTPUT_NAME facet_format)
target_compile_features(facet_format PUBLIC cxx_std_17)
target_include_directories(facet_format PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# tinygltf's header directory only (see above), and stb's headers.
get_target_property(FACET_TINYGLTF_INCLUDES TinyGLTF::TinyGLTF INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(facet_format PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${FACET_STB_INCLUDE_DIRS})
target_include_directories(facet_format SYSTEM PRIVATE ${FACET_TINYGLTF_INCLUDES})
target_link_libraries(facet_format PRIVATE draco::draco nlohmann_json::nlohmann_json glm::glm)
facet_set_warnings(facet_format)
# Fuzz builds: coverage-instrument the library (tests/fuzz) and give every program that links it
# the sanitizer runtimes.
if(FACET_BUILD_FUZZERS AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  target_compile_options(facet_format PRIVATE -fsanitize=fuzzer-no-link,address,undefined)
  target_link_options(facet_format INTERFACE $<BUILD_INTERFACE:-fsanitize=address,undefined>)
endif()

install(TARGETS facet_format EXPORT facetTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tools/CMakeLists.txt)
  add_subdirectory(tools)
endif()
