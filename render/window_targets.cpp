#include "render/window_targets.hpp"

#include <cstdlib>
#include <vector>

#include <osgViewer/GraphicsWindow>

#include "sim/core/error.hpp"

// Last: X.h's macros (Success, None, Status) clash with Eigen and others.
#include <osgViewer/api/X11/GraphicsWindowX11>

namespace cabsim::render {

namespace {
std::string display_or_environment(const std::string& name) {
  if (!name.empty()) return name;
  const char* d = std::getenv("DISPLAY");
  return d ? d : "";
}

osg::ref_ptr<osg::GraphicsContext> open_window(const std::string& display, const std::string& title, int x, int y,
                                               int width, int height, bool decorated, bool vsync) {
  if (display.empty()) throw RuntimeFailure("cannot open the live display's window: no X display (DISPLAY is not set)");
  osg::ref_ptr<osg::GraphicsContext::Traits> traits = new osg::GraphicsContext::Traits;
  traits->setScreenIdentifier(display);
  traits->setUndefinedScreenDetailsToDefaultScreen();
  traits->x = x;
  traits->y = y;
  traits->width = width;
  traits->height = height;
  traits->windowDecoration = decorated;
  traits->windowName = title;
  traits->doubleBuffer = true;
  traits->vsync = vsync;
  traits->red = traits->green = traits->blue = 8;
  traits->depth = 24;
  traits->supportsResize = false;  // a channel's viewport is fixed to its calibrated pixels
  osg::ref_ptr<osg::GraphicsContext> gc = osg::GraphicsContext::createGraphicsContext(traits.get());
  if (!gc || !gc->valid())
    throw RuntimeFailure("cannot open a " + std::to_string(width) + "x" + std::to_string(height) + " OpenGL (GLX) window on X display '" +
                         display + "'");
  return gc;
}
}  // namespace

namespace {
// A window closed by the user (the window manager's WM_DELETE_WINDOW) is seen in one of three
// ways: osgViewer took the close from the window's event queue and closed the window; the close
// is still in that queue; or the message still waits on one of the window's X connections.
// Measured on Xvfb, a close sent seconds into a session: with the first way alone about one in
// three was never seen (the window stayed); with all three, 12 of 12.
bool close_queued(osg::GraphicsContext& context) {
  auto* window = dynamic_cast<osgViewer::GraphicsWindow*>(&context);
  osgGA::EventQueue::Events events;
  if (!window || !window->getEventQueue()->copyEvents(events)) return false;
  for (const auto& e : events) {
    const osgGA::GUIEventAdapter* event = e->asGUIEventAdapter();
    if (event && event->getEventType() == osgGA::GUIEventAdapter::CLOSE_WINDOW) return true;
  }
  return false;
}

// The close message itself on either of the window's X connections (others are put back).
bool close_pending(osg::GraphicsContext& context) {
  auto* x11 = dynamic_cast<osgViewer::GraphicsWindowX11*>(&context);
  if (!x11 || !x11->getDisplay()) return false;
  for (Display* display : {x11->getDisplay(), x11->getEventDisplay()}) {
    if (!display) continue;
    (void)XPending(display);  // reads what the server has sent: without it a close was still missed
    const Atom delete_window = XInternAtom(display, "WM_DELETE_WINDOW", True);
    std::vector<XEvent> others;  // put back as they were, for osgViewer
    XEvent event;
    bool close = false;
    while (!close && XCheckTypedWindowEvent(display, x11->getWindow(), ClientMessage, &event)) {
      close = delete_window != 0 && static_cast<Atom>(event.xclient.data.l[0]) == delete_window;
      if (!close) others.push_back(event);
    }
    for (auto it = others.rbegin(); it != others.rend(); ++it) XPutBackEvent(display, &*it);
    if (close) return true;
  }
  return false;
}
}  // namespace

bool WindowTargets::closed() const {
  for (const auto& w : windows)
    if (!w->valid() || !w->isRealized() || close_queued(*w) || close_pending(*w)) return true;
  return false;
}

WindowTargets open_windows(const calibration::CabDef& cab, WindowLayout layout, const std::string& x_display,
                           int channel_width, int channel_height, bool vsync) {
  if (channel_width < 16 || channel_height < 16 || channel_width > 8192 || channel_height > 8192)
    throw InputError("display channel size " + std::to_string(channel_width) + "x" + std::to_string(channel_height) +
                     " is out of range; allowed 16..8192 each way");
  WindowTargets t;
  const int n = static_cast<int>(cab.screens.size());
  if (layout == WindowLayout::one_window) {
    auto gc = open_window(display_or_environment(x_display), "cabsim", 0, 0, channel_width * n, channel_height, true, vsync);
    t.windows.push_back(gc);
    for (int i = 0; i < n; ++i) t.channels.push_back({gc, i * channel_width, 0, channel_width, channel_height});
    return t;
  }
  for (int i = 0; i < n; ++i) {
    const calibration::ScreenDef& s = cab.screens[static_cast<std::size_t>(i)];
    const std::string display = display_or_environment(s.display.empty() ? x_display : s.display);
    // Placed where the calibration says: borderless, so that a frame does not shift the picture.
    const std::array<int, 4> r = s.window.value_or(std::array<int, 4>{i * channel_width, 0, channel_width, channel_height});
    auto gc = open_window(display, "cabsim " + s.name, r[0], r[1], r[2], r[3], !s.window, vsync);
    t.windows.push_back(gc);
    t.channels.push_back({gc, 0, 0, r[2], r[3]});
  }
  return t;
}

WindowTargets open_view_window(const std::string& x_display, const std::string& title, int width, int height, bool vsync) {
  if (width < 16 || height < 16 || width > 8192 || height > 8192)
    throw InputError("display view size " + std::to_string(width) + "x" + std::to_string(height) +
                     " is out of range; allowed 16..8192 each way");
  WindowTargets t;
  auto gc = open_window(display_or_environment(x_display), title, 0, 0, width, height, true, vsync);
  t.windows.push_back(gc);
  t.channels.push_back({gc, 0, 0, width, height});
  return t;
}

}  // namespace cabsim::render
