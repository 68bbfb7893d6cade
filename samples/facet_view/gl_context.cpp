// GLFW and EGL surfaceless contexts (gl_context.h).
#include "gl_context.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#ifdef FACET_VIEW_HAVE_EGL
#include <EGL/egl.h>
#include <EGL/eglext.h>
#endif

namespace facet::samples {
namespace {

std::string g_glfw_error;

void on_glfw_error(int code, const char* description) {
  g_glfw_error = std::string(description ? description : "unknown") + " (GLFW error " + std::to_string(code) + ")";
}

class GlfwContext final : public GlContext {
 public:
  explicit GlfwContext(GLFWwindow* w) : window_(w) {}
  ~GlfwContext() override {
    glfwDestroyWindow(window_);
    glfwTerminate();
  }
  GLFWwindow* window() const override { return window_; }
  void swap_buffers() override { glfwSwapBuffers(window_); }
  const char* kind_name() const override { return "GLFW window"; }

 private:
  GLFWwindow* window_;
};

std::unique_ptr<GlContext> create_glfw(bool visible, uint32_t w, uint32_t h, const char* title, std::string* problem) {
  glfwSetErrorCallback(on_glfw_error);
  if (!glfwInit()) {
    *problem = "GLFW cannot start (" + g_glfw_error +
               "); is there a display? Headless: run under xvfb-run -a, or use --screenshot with --context egl";
    return nullptr;
  }
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_VISIBLE, visible ? GLFW_TRUE : GLFW_FALSE);
  glfwWindowHint(GLFW_RESIZABLE, GLFW_TRUE);
  GLFWwindow* win = glfwCreateWindow(static_cast<int>(w), static_cast<int>(h), title, nullptr, nullptr);
  if (!win) {
    *problem = "GLFW cannot open an OpenGL 3.3 core window (" + g_glfw_error + ")";
    glfwTerminate();
    return nullptr;
  }
  glfwMakeContextCurrent(win);
  glfwSwapInterval(visible ? 1 : 0);
  return std::make_unique<GlfwContext>(win);
}

#ifdef FACET_VIEW_HAVE_EGL
class EglContext final : public GlContext {
 public:
  EglContext(EGLDisplay d, EGLContext c) : display_(d), context_(c) {}
  ~EglContext() override {
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(display_, context_);
    eglTerminate(display_);
  }
  const char* kind_name() const override { return "EGL surfaceless"; }

 private:
  EGLDisplay display_;
  EGLContext context_;
};

std::string egl_error(const char* what) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%s failed (EGL error 0x%04x)", what, static_cast<unsigned>(eglGetError()));
  return buf;
}

std::unique_ptr<GlContext> create_egl(std::string* problem) {
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  const std::string ext = client ? client : "";
  if (ext.find("EGL_MESA_platform_surfaceless") == std::string::npos) {
    *problem = "EGL surfaceless is not available (no EGL_MESA_platform_surfaceless); run under xvfb-run -a instead";
    return nullptr;
  }
  auto get_platform_display =
      reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (!get_platform_display) {
    *problem = "EGL has no eglGetPlatformDisplayEXT";
    return nullptr;
  }
  EGLDisplay display = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  EGLint major = 0, minor = 0;
  if (display == EGL_NO_DISPLAY || !eglInitialize(display, &major, &minor)) {
    *problem = egl_error("eglInitialize on the surfaceless platform");
    return nullptr;
  }
  if (!eglBindAPI(EGL_OPENGL_API)) {
    *problem = egl_error("eglBindAPI(EGL_OPENGL_API)");
    eglTerminate(display);
    return nullptr;
  }
  const EGLint attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3,
                            EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
  EGLContext context = eglCreateContext(display, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, attribs);
  if (context == EGL_NO_CONTEXT) {
    *problem = egl_error("eglCreateContext (OpenGL 3.3 core, no config)");
    eglTerminate(display);
    return nullptr;
  }
  if (!eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context)) {
    *problem = egl_error("eglMakeCurrent without a surface");
    eglDestroyContext(display, context);
    eglTerminate(display);
    return nullptr;
  }
  return std::make_unique<EglContext>(display, context);
}
#endif

}  // namespace

std::unique_ptr<GlContext> GlContext::create(ContextKind kind, bool visible, uint32_t width_px, uint32_t height_px,
                                             const char* title, std::string* problem) {
#ifdef FACET_VIEW_HAVE_EGL
  if (kind == ContextKind::kEgl) return create_egl(problem);
  if (kind == ContextKind::kAuto && !visible) {
    const char* display = std::getenv("DISPLAY");
    const char* wayland = std::getenv("WAYLAND_DISPLAY");
    if ((!display || !*display) && (!wayland || !*wayland)) return create_egl(problem);
  }
#else
  if (kind == ContextKind::kEgl) {
    *problem = "this facet-view was built without EGL; run under xvfb-run -a instead";
    return nullptr;
  }
#endif
  return create_glfw(visible, width_px, height_px, title, problem);
}

}  // namespace facet::samples
