#pragma once
// Internal to render/: the live display's on-screen windows (live_display.hpp) and the part of
// which window each of the cab's channels is drawn into. Opened through osgViewer's own X11
// GraphicsWindow (GLX) on the thread that will draw (the render thread: the GL contexts are its);
// ChannelRenderer then draws the channels there instead of into FBOs.
#include <string>
#include <vector>

#include <osg/GraphicsContext>

#include "calibration/cab.hpp"

namespace cabsim::render {

struct ChannelViewport {
  osg::ref_ptr<osg::GraphicsContext> context;
  int x = 0, y = 0, width = 0, height = 0;  // pixels, GL convention (origin lower left)
};

struct WindowTargets {
  std::vector<osg::ref_ptr<osg::GraphicsContext>> windows;  // each window once
  std::vector<ChannelViewport> channels;                     // one per screen, in the cab file's order
  // True once the user has closed any of the windows (the window manager's close button).
  bool closed() const;
};

enum class WindowLayout {
  one_window,         // the channels side by side as viewports of one window
  window_per_screen,  // one borderless window per screen where its `display` and `window` keys say
};

// x_display: "" for $DISPLAY. One window: channel_width * screens x channel_height, decorated, at
// the top left of that display. Window per screen: each on the screen's `display` (else x_display)
// at its `window` rectangle (else channel-sized, side by side from the left). Throws
// RuntimeFailure naming the display when a window or its GL context cannot be had.
WindowTargets open_windows(const calibration::CabDef& cab, WindowLayout layout, const std::string& x_display,
                           int channel_width, int channel_height, bool vsync);
// One decorated window of one channel (an instructor's view: chase, fixed, free), titled `title`.
WindowTargets open_view_window(const std::string& x_display, const std::string& title, int width, int height, bool vsync);

}  // namespace cabsim::render
