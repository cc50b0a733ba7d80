#include "render/egl_window.hpp"

#include <cstdlib>
#include <cstring>
#include <sstream>

#include <EGL/eglext.h>

#include "sim/core/error.hpp"

namespace cabsim::render {

namespace {
std::string egl_error_text() {
  std::ostringstream s;
  s << "EGL error 0x" << std::hex << eglGetError();
  return s.str();
}

bool has_extension(const char* list, const char* name) {
  if (!list) return false;
  const std::size_t n = std::strlen(name);
  for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += n)
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  return false;
}

EGLDisplay device_display() {
  auto query_devices = reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
  auto query_string = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(eglGetProcAddress("eglQueryDeviceStringEXT"));
  if (!query_devices || !query_string) return EGL_NO_DISPLAY;
  EGLDeviceEXT devices[16];
  EGLint count = 0;
  if (!query_devices(16, devices, &count)) return EGL_NO_DISPLAY;
  for (EGLint i = 0; i < count; ++i) {
    // Mesa's software device is listed too; the device platform is for a real GPU.
    if (!has_extension(query_string(devices[i], EGL_EXTENSIONS), "EGL_NV_device_cuda")) continue;
    EGLDisplay d = eglGetPlatformDisplay(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
    if (d != EGL_NO_DISPLAY && eglInitialize(d, nullptr, nullptr)) return d;
  }
  return EGL_NO_DISPLAY;
}

EGLDisplay surfaceless_display() {
  EGLDisplay d = eglGetPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  if (d != EGL_NO_DISPLAY && eglInitialize(d, nullptr, nullptr)) return d;
  return EGL_NO_DISPLAY;
}
}  // namespace

EglContext create_egl_context() {
  EglContext c;
  const char* forced = std::getenv("CABSIM_EGL_PLATFORM");
  const std::string want = forced ? forced : "";
  if (want.empty() || want == "device") {
    c.display = device_display();
    c.platform = "device";
  }
  if (c.display == EGL_NO_DISPLAY && want != "device") {
    c.display = surfaceless_display();
    c.platform = "surfaceless";
  }
  if (c.display == EGL_NO_DISPLAY)
    throw RuntimeFailure("cannot open an EGL display (platform " + (want.empty() ? std::string("device or surfaceless") : want) +
                         "): " + egl_error_text());
  if (!eglBindAPI(EGL_OPENGL_API)) throw RuntimeFailure("EGL cannot bind the OpenGL API: " + egl_error_text());

  const EGLint config_attributes[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT,
                                      EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8, EGL_BLUE_SIZE, 8,
                                      EGL_DEPTH_SIZE, 24, EGL_NONE};
  EGLConfig config = nullptr;
  EGLint configs = 0;
  if (!eglChooseConfig(c.display, config_attributes, &config, 1, &configs) || configs < 1) {
    const EGLint any_surface[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_SURFACE_TYPE, 0, EGL_NONE};
    if (!eglChooseConfig(c.display, any_surface, &config, 1, &configs) || configs < 1)
      throw RuntimeFailure("EGL offers no OpenGL configuration: " + egl_error_text());
  }
  const EGLint compatibility[] = {EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_COMPATIBILITY_PROFILE_BIT,
                                  EGL_NONE};
  c.context = eglCreateContext(c.display, config, EGL_NO_CONTEXT, compatibility);
  if (c.context == EGL_NO_CONTEXT) c.context = eglCreateContext(c.display, config, EGL_NO_CONTEXT, nullptr);
  if (c.context == EGL_NO_CONTEXT) throw RuntimeFailure("cannot create an OpenGL context on EGL: " + egl_error_text());
  if (!eglMakeCurrent(c.display, EGL_NO_SURFACE, EGL_NO_SURFACE, c.context))
    throw RuntimeFailure("cannot make the EGL context current without a surface: " + egl_error_text());
  return c;
}

void destroy_egl_context(EglContext& c) {
  if (c.display == EGL_NO_DISPLAY) return;
  eglMakeCurrent(c.display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  if (c.context != EGL_NO_CONTEXT) eglDestroyContext(c.display, c.context);
  // The display is not terminated: EGL displays are shared process-wide and another renderer
  // may still use it.
  c.context = EGL_NO_CONTEXT;
  c.display = EGL_NO_DISPLAY;
}

bool EglGraphicsWindow::makeCurrentImplementation() {
  return eglMakeCurrent(egl_.display, EGL_NO_SURFACE, EGL_NO_SURFACE, egl_.context) == EGL_TRUE;
}

bool EglGraphicsWindow::releaseContextImplementation() {
  return eglMakeCurrent(egl_.display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT) == EGL_TRUE;
}

}  // namespace cabsim::render
