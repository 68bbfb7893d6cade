# Samples: facet-talk (text to video), facet-view (GLFW/OpenGL viewer), engine_loop (plain C).
# They use only the public SDK headers: facet::sdk (facet/facet.hpp, facet/facet.h), facet::text
# (facet/text.h), facet::format's public headers (PNG encoding, the glTF animation writer), plus
# GLFW/OpenGL; ffmpeg is run as a program.

# facet-talk needs the text front-end (espeak-ng); sdk/text defines facet::text only when found.
if(TARGET facet::text)
  add_executable(facet-talk
    facet_talk/main.cpp
    facet_talk/talk_options.cpp
    facet_talk/frame_sink.cpp
    facet_talk/contact_sheet.cpp
    facet_talk/portable_animation.cpp)
  target_include_directories(facet-talk PRIVATE facet_talk common)
  find_package(Threads REQUIRED)
  target_link_libraries(facet-talk PRIVATE facet::sdk facet::text facet::format Threads::Threads)
  facet_set_warnings(facet-talk)
  install(TARGETS facet-talk RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
else()
  message(STATUS "facet-talk disabled: facet::text (espeak-ng) is not available")
endif()

# engine_loop: plain C against facet/facet.h, the shape of an engine plugin.
add_executable(facet-engine-loop engine_loop/engine_loop.c)
set_target_properties(facet-engine-loop PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON LINKER_LANGUAGE CXX)
target_link_libraries(facet-engine-loop PRIVATE facet::sdk)
if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(facet-engine-loop PRIVATE -Wall -Wextra -Wpedantic $<$<BOOL:${FACET_WERROR}>:-Werror>)
endif()
install(TARGETS facet-engine-loop RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# facet-view: GLFW + OpenGL 3.3 core viewer. GL entry points from libOpenGL (GLVND) with
# GL_GLEXT_PROTOTYPES; EGL (surfaceless, Mesa) for headless screenshots without a display.
find_package(glfw3 CONFIG QUIET)
set(OpenGL_GL_PREFERENCE GLVND)
find_package(OpenGL QUIET COMPONENTS OpenGL EGL)
if(TARGET facet::text AND TARGET glfw AND TARGET OpenGL::OpenGL)
  add_executable(facet-view
    facet_view/main.cpp
    facet_view/view_options.cpp
    facet_view/gl_context.cpp
    facet_view/avatar_renderer.cpp
    facet_view/speech_channel.cpp)
  target_include_directories(facet-view PRIVATE facet_view common)
  find_package(Threads REQUIRED)
  target_link_libraries(facet-view PRIVATE facet::sdk facet::text facet::format glfw OpenGL::OpenGL Threads::Threads)
  if(TARGET OpenGL::EGL)
    target_link_libraries(facet-view PRIVATE OpenGL::EGL)
    target_compile_definitions(facet-view PRIVATE FACET_VIEW_HAVE_EGL=1)
  endif()
  facet_set_warnings(facet-view)
  install(TARGETS facet-view RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
else()
  message(STATUS "facet-view disabled: needs facet::text (espeak-ng), GLFW 3 and OpenGL (GLVND libOpenGL)")
endif()
