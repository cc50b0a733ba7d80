#include "render/hud.hpp"

#include <algorithm>
#include <cmath>

#include <osg/BlendFunc>
#include <osg/Depth>
#include <osg/Geode>

namespace cabsim::render {

namespace {

constexpr double kPi = 3.14159265358979323846;
const osg::Vec4 kSegmentOn(0.95f, 0.95f, 0.95f, 1.0f), kSegmentOff(0.18f, 0.18f, 0.18f, 1.0f);
const osg::Vec4 kLampOff(0.16f, 0.16f, 0.16f, 1.0f);
// $CABOUT lamp bits 0..6: indicators green, handbrake and oil red, ABS and engine amber, motion blue.
const std::array<osg::Vec4, 7> kLampOn = {osg::Vec4(0.1f, 0.95f, 0.2f, 1), osg::Vec4(0.1f, 0.95f, 0.2f, 1),
                                          osg::Vec4(0.95f, 0.1f, 0.1f, 1), osg::Vec4(1.0f, 0.7f, 0.0f, 1),
                                          osg::Vec4(0.95f, 0.1f, 0.1f, 1), osg::Vec4(1.0f, 0.7f, 0.0f, 1),
                                          osg::Vec4(0.2f, 0.4f, 1.0f, 1)};
const osg::Vec4 kNeedle(1.0f, 0.45f, 0.0f, 1.0f);

osg::ref_ptr<osg::Geometry> polygon(const std::vector<osg::Vec2>& corners, osg::Vec4Array* color, float z) {
  osg::ref_ptr<osg::Vec3Array> v = new osg::Vec3Array;
  for (const osg::Vec2& c : corners) v->push_back(osg::Vec3(c.x(), c.y(), z));
  osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
  g->setVertexArray(v);
  g->setColorArray(color, osg::Array::BIND_OVERALL);
  g->addPrimitiveSet(new osg::DrawArrays(GL_TRIANGLE_FAN, 0, static_cast<int>(v->size())));
  g->setUseDisplayList(false);
  g->setUseVertexBufferObjects(true);
  g->setDataVariance(osg::Object::DYNAMIC);
  return g;
}

osg::ref_ptr<osg::Vec4Array> colour(const osg::Vec4& c) {
  osg::ref_ptr<osg::Vec4Array> a = new osg::Vec4Array;
  a->push_back(c);
  return a;
}

// A bar from a to b, `w` wide.
std::vector<osg::Vec2> bar(osg::Vec2 a, osg::Vec2 b, float w) {
  osg::Vec2 d = b - a;
  d.normalize();
  const osg::Vec2 n(-d.y() * w / 2, d.x() * w / 2);
  return {a - n, b - n, b + n, a + n};
}

std::vector<osg::Vec2> disc(osg::Vec2 c, float r, int sides) {
  std::vector<osg::Vec2> p;
  for (int i = 0; i < sides; ++i) {
    const double a = 2 * kPi * i / sides;
    p.push_back(c + osg::Vec2(static_cast<float>(r * std::cos(a)), static_cast<float>(r * std::sin(a))));
  }
  return p;
}

// Seven segments a (top), b (top right), c (bottom right), d (bottom), e (bottom left),
// f (top left), g (middle); bit k set = segment k lit.
std::uint8_t glyph(int gear) {
  static const std::uint8_t digits[10] = {0x3f, 0x06, 0x5b, 0x4f, 0x66, 0x6d, 0x7d, 0x07, 0x7f, 0x6f};
  if (gear < 0) return 0x50;   // r: e, g
  if (gear == 0) return 0x54;  // n: c, e, g
  return digits[std::min(gear, 9)];
}

}  // namespace

HudLayer::Dial HudLayer::speed_dial(const HudSettings& s) { return {0.22, 0.22, 0.17, s.speed_max_kmh}; }
HudLayer::Dial HudLayer::rpm_dial(const HudSettings& s) { return {0.62, 0.22, 0.17, s.rpm_max}; }

double HudLayer::needle_angle(const Dial& dial, double value) {
  const double f = std::isfinite(value) ? std::clamp(value / dial.max_value, 0.0, 1.0) : 0.0;
  return (225.0 - 270.0 * f) * kPi / 180.0;
}

HudLayer::HudLayer(double aspect, const HudSettings& settings, osg::Program* program) : settings_(settings) {
  camera_ = new osg::Camera;
  camera_->setReferenceFrame(osg::Transform::ABSOLUTE_RF);
  camera_->setRenderOrder(osg::Camera::NESTED_RENDER);  // inside the channel's pass, so it is read back with it
  camera_->setProjectionMatrixAsOrtho2D(0.0, aspect, 0.0, 1.0);
  camera_->setViewMatrix(osg::Matrix::identity());
  camera_->setClearMask(0);
  camera_->setAllowEventFocus(false);
  osg::StateSet* ss = camera_->getOrCreateStateSet();
  ss->setAttributeAndModes(program);
  ss->setMode(GL_DEPTH_TEST, osg::StateAttribute::OFF | osg::StateAttribute::OVERRIDE);
  ss->setMode(GL_CULL_FACE, osg::StateAttribute::OFF | osg::StateAttribute::OVERRIDE);
  ss->setAttributeAndModes(new osg::Depth(osg::Depth::ALWAYS, 0.0, 1.0, false));
  ss->setAttributeAndModes(new osg::BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA));
  ss->setRenderBinDetails(100, "RenderBin");  // after everything in the scene

  osg::ref_ptr<osg::MatrixTransform> layout = new osg::MatrixTransform(osg::Matrix::scale(kScale, kScale, 1.0));
  camera_->addChild(layout);
  osg::ref_ptr<osg::Geode> back = new osg::Geode, front = new osg::Geode;
  // Painter's order inside the bin: panel, ticks, lamps and segments, then the needles on top.
  back->getOrCreateStateSet()->setRenderBinDetails(100, "RenderBin");
  front->getOrCreateStateSet()->setRenderBinDetails(101, "RenderBin");
  layout->addChild(back);
  back->addDrawable(polygon({{0.02f, 0.02f}, {0.98f, 0.02f}, {0.98f, 0.50f}, {0.02f, 0.50f}},
                            colour(osg::Vec4(0.04f, 0.04f, 0.05f, 0.6f)), 0));
  for (const Dial& d : {speed_dial(settings), rpm_dial(settings)}) {
    const osg::Vec2 c(static_cast<float>(d.cx), static_cast<float>(d.cy));
    back->addDrawable(polygon(disc(c, static_cast<float>(d.radius), 40), colour(osg::Vec4(0.1f, 0.1f, 0.12f, 0.9f)), 0));
    for (int i = 0; i <= 10; ++i) {
      const double a = needle_angle(d, d.max_value * i / 10.0);
      const osg::Vec2 u(static_cast<float>(std::cos(a)), static_cast<float>(std::sin(a)));
      back->addDrawable(polygon(bar(c + u * static_cast<float>(0.82 * d.radius), c + u * static_cast<float>(d.radius), 0.008f),
                                colour(osg::Vec4(0.85f, 0.85f, 0.85f, 1)), 0));
    }
    osg::ref_ptr<osg::MatrixTransform> needle = new osg::MatrixTransform;
    osg::ref_ptr<osg::Geode> g = new osg::Geode;
    // Along +x from the hub; the transform turns it to the value's angle about the dial's centre.
    g->addDrawable(polygon({{-0.02f, -0.012f}, {static_cast<float>(0.9 * d.radius), -0.004f},
                            {static_cast<float>(0.9 * d.radius), 0.004f}, {-0.02f, 0.012f}},
                           colour(kNeedle), 0));
    needle->addChild(g);
    front->addChild(needle);
    (d.cx < 0.4 ? speed_needle_ : rpm_needle_) = needle;
  }
  layout->addChild(front);
  // The gear: seven segments in a 0.10 x 0.20 box at the right of the dials.
  const float x0 = 0.84f, x1 = 0.94f, y0 = 0.10f, ym = 0.20f, y1 = 0.30f, w = 0.018f;
  const std::array<std::pair<osg::Vec2, osg::Vec2>, 7> seg = {{{{x0, y1}, {x1, y1}},
                                                               {{x1, y1}, {x1, ym}},
                                                               {{x1, ym}, {x1, y0}},
                                                               {{x0, y0}, {x1, y0}},
                                                               {{x0, ym}, {x0, y0}},
                                                               {{x0, y1}, {x0, ym}},
                                                               {{x0, ym}, {x1, ym}}}};
  for (int k = 0; k < 7; ++k) {
    segment_colors_[k] = colour(kSegmentOff);
    segments_[k] = polygon(bar(seg[k].first, seg[k].second, w), segment_colors_[k], 0);
    back->addDrawable(segments_[k]);
  }
  // The lamps: a row of squares along the top of the panel.
  for (int k = 0; k < 7; ++k) {
    const float x = 0.06f + 0.12f * k, y = 0.44f, h = 0.025f;
    lamp_colors_[k] = colour(kLampOff);
    lamps_[k] = polygon({{x - h, y - h}, {x + h, y - h}, {x + h, y + h}, {x - h, y + h}}, lamp_colors_[k], 0);
    back->addDrawable(lamps_[k]);
  }
  set(Instruments{});
}

void HudLayer::set(const Instruments& in) {
  const Dial s = speed_dial(settings_), r = rpm_dial(settings_);
  auto turn = [](osg::MatrixTransform* t, const Dial& d, double value) {
    t->setMatrix(osg::Matrix::rotate(needle_angle(d, value), osg::Vec3(0, 0, 1)) *
                 osg::Matrix::translate(static_cast<float>(d.cx), static_cast<float>(d.cy), 0));
  };
  turn(speed_needle_.get(), s, std::abs(in.speed_mps) * 3.6);  // a speedometer shows the magnitude
  turn(rpm_needle_.get(), r, in.rpm);
  const std::uint8_t lit = glyph(in.gear);
  for (int k = 0; k < 7; ++k) {
    (*segment_colors_[k])[0] = (lit >> k) & 1 ? kSegmentOn : kSegmentOff;
    segment_colors_[k]->dirty();
    (*lamp_colors_[k])[0] = in.lamps >> k & 1 ? kLampOn[k] : kLampOff;
    lamp_colors_[k]->dirty();
  }
}

}  // namespace cabsim::render
