# Installs the libraries as a CMake package: find_package(facet) gives facet::format and facet::sdk
# (and facet::text when it was built). Each library adds itself to the export set facetTargets.
include(CMakePackageConfigHelpers)
set(FACET_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/facet)
install(EXPORT facetTargets NAMESPACE facet:: DESTINATION ${FACET_INSTALL_CMAKEDIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/facetConfig.cmake.in
  ${PROJECT_BINARY_DIR}/facetConfig.cmake INSTALL_DESTINATION ${FACET_INSTALL_CMAKEDIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/facetConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/facetConfig.cmake ${PROJECT_BINARY_DIR}/facetConfigVersion.cmake
  DESTINATION ${FACET_INSTALL_CMAKEDIR})
