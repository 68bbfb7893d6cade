// A current OpenGL 3.3 core context for facet-view: a GLFW window (visible for the interactive
// viewer, hidden for a screenshot under Xvfb) or an EGL surfaceless context (Mesa, no display at
// all). The viewer always renders into its own framebuffer object, so both give the same pixels.
//
//   std::string problem;
//   auto ctx = facet::samples::GlContext::create(ContextKind::kAuto, false, 640, 480, "facet-view",
//                                                 &problem);
//   if (!ctx) { std::fprintf(stderr, "%s\n", problem.c_str()); return 1; }
//
// GL entry points come from libOpenGL (GLVND) with GL_GLEXT_PROTOTYPES: GLVND dispatches them to
// whichever context, GLX or EGL, is current, so no loader is needed.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "view_options.h"

struct GLFWwindow;

namespace facet::samples {

class GlContext {
 public:
  // kAuto: GLFW if it finds a display, else EGL surfaceless when `visible` is false.
  // Returns null with a message naming what failed.
  static std::unique_ptr<GlContext> create(ContextKind kind, bool visible, uint32_t width_px,
                                           uint32_t height_px, const char* title, std::string* problem);
  virtual ~GlContext() = default;
  virtual GLFWwindow* window() const { return nullptr; }  // null for EGL
  virtual void swap_buffers() {}
  virtual const char* kind_name() const = 0;              // "GLFW window" or "EGL surfaceless"
};

}  // namespace facet::samples
