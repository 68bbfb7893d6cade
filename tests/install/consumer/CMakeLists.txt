# A tiny application that uses only the installed Facet package (find_package(facet)), the way an
# engine or app outside this repository would. Built by tests/install/run_install_test.cmake.
cmake_minimum_required(VERSION 3.25)
project(facet_install_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

# Set by the test when the Facet build it installed had the text front-end.
option(FACET_CONSUMER_EXPECT_TEXT "Fail unless the package provides facet::text" OFF)

find_package(facet 0.1 CONFIG REQUIRED)
foreach(t facet::format facet::sdk)
  if(NOT TARGET ${t})
    message(FATAL_ERROR "find_package(facet) did not define ${t}")
  endif()
endforeach()
if(FACET_CONSUMER_EXPECT_TEXT AND NOT TARGET facet::text)
  message(FATAL_ERROR "find_package(facet) did not define facet::text although it was built")
endif()

add_executable(hello_frames hello_frames.cpp)
target_link_libraries(hello_frames PRIVATE facet::sdk facet::format)
if(TARGET facet::text)
  target_link_libraries(hello_frames PRIVATE facet::text)
  target_compile_definitions(hello_frames PRIVATE HELLO_FRAMES_WITH_TEXT=1)
endif()
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(hello_frames PRIVATE -Wall -Wextra -Werror)
endif()
