# facet-validate and facet-golden (into <build>/bin).
add_executable(facet-validate facet_validate.cpp)
target_link_libraries(facet-validate PRIVATE facet::format)
facet_set_warnings(facet-validate)
add_executable(facet-golden facet_golden.cpp)
target_link_libraries(facet-golden PRIVATE facet::format)
facet_set_warnings(facet-golden)
install(TARGETS facet-validate facet-golden RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
