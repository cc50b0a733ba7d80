#pragma once
// Internal to render/: the instrument overlay (HUD) for desk setups and instructor views. An
// orthographic camera nested in the scene (drawn inside the channel's own pass, after the scene,
// without depth test): speedometer and tachometer dials with needles, the gear as a seven-segment
// glyph (R, N, 1..9), and a row of lamps in $CABOUT's order (CONTRACT): indicator left, right,
// handbrake, ABS, low oil pressure, engine fault, motion engaged (the indicators flash because
// their bits do: the vehicle's flasher relay, sim/vehicle/flasher.hpp, lights them).
//
// Coordinates: the overlay spans 0..aspect across and 0..1 up, so it keeps its shape on any
// channel size; the instruments are laid out in units of kScale of that (the panel fills the
// lower left 0.98 x 0.50 of those units), so the middle of the view stays clear. Drawn with shaders/hud.*; text is deliberately absent (no font files needed).
#include <array>
#include <vector>

#include <osg/Camera>
#include <osg/Geometry>
#include <osg/MatrixTransform>

#include "render/channel_renderer.hpp"

namespace cabsim::render {

class HudLayer {
public:
  HudLayer(double aspect, const HudSettings& settings, osg::Program* program);
  osg::Camera* camera() const { return camera_.get(); }
  void set(const Instruments& instruments);

  static constexpr double kScale = 0.55;
  // Layout, in layout units (overlay units / kScale), for tests and for placing the layer.
  struct Dial {
    double cx, cy, radius, max_value;
  };
  static Dial speed_dial(const HudSettings& s);  // km/h
  static Dial rpm_dial(const HudSettings& s);
  // The needle's angle (radians from +x, counter-clockwise) for a value: 225 deg at 0, sweeping
  // clockwise through 270 deg to the dial's maximum.
  static double needle_angle(const Dial& dial, double value);

private:
  osg::ref_ptr<osg::Camera> camera_;
  HudSettings settings_;
  osg::ref_ptr<osg::MatrixTransform> speed_needle_, rpm_needle_;
  std::array<osg::ref_ptr<osg::Vec4Array>, 7> segment_colors_;
  std::array<osg::ref_ptr<osg::Vec4Array>, 7> lamp_colors_;
  std::array<osg::ref_ptr<osg::Geometry>, 7> segments_, lamps_;
};

}  // namespace cabsim::render
