#pragma once
// Internal to render/: an OpenGL context on EGL without a display (STACK.md's recipe): the
// device platform when an NVIDIA EGL device is present, else Mesa's surfaceless platform; a
// compatibility-profile context made current with no surface; OSG sees it through a
// GraphicsWindowEmbedded whose make-current and release call EGL. Rendering goes to FBOs.
#include <string>

#include <EGL/egl.h>
#include <osgViewer/GraphicsWindow>

namespace cabsim::render {

struct EglContext {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  std::string platform;  // "device" or "surfaceless"
};

// Throws RuntimeFailure with EGL's error when no context can be made. CABSIM_EGL_PLATFORM=
// surfaceless|device forces a platform.
EglContext create_egl_context();
void destroy_egl_context(EglContext& c);

class EglGraphicsWindow : public osgViewer::GraphicsWindowEmbedded {
public:
  EglGraphicsWindow(osg::GraphicsContext::Traits* traits, const EglContext& egl)
      : osgViewer::GraphicsWindowEmbedded(traits), egl_(egl) {}
  bool makeCurrentImplementation() override;
  bool releaseContextImplementation() override;
  void swapBuffersImplementation() override {}

private:
  EglContext egl_;
};

}  // namespace cabsim::render
