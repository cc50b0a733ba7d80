#include <gtest/gtest.h>

#include "sim/session/session.hpp"
#include "sim/terrain/soil.hpp"

using namespace cabsim;

// The mud crossing: the wheels sink into the mud field as Bekker's pressure-sinkage says for
// their load, not at all on the road, and the mud's compaction resistance makes the driver open
// the throttle wider to hold the same speed.
TEST(SoilUnderTheWheels, MudSinksByBekkerAndResistsTheRoadDoesNot) {
  session::SessionOptions o;
  o.scenario_file = "content/scenarios/mud_crossing.toml";
  o.duration_s = 32.0;
  o.fast = true;
  o.quiet = true;
  session::Session s(o);
  const SignalTable& t = s.signals();
  const SignalId y = t.resolve("vehicle/y"), sink = t.resolve("wheel/0/sinkage"), fz = t.resolve("wheel/0/fz"),
                 surface = t.resolve("wheel/0/surface"), throttle = t.resolve("input/throttle"),
                 speed = t.resolve("vehicle/speed");
  struct Sample { double y, sink, fz, throttle, speed; int surface; };
  std::vector<Sample> samples;
  class Probe final : public Component {
  public:
    Probe(const SignalTable& t, std::vector<Sample>& out, SignalId y, SignalId sink, SignalId fz, SignalId surface,
          SignalId throttle, SignalId speed)
        : t_(t), out_(out), y_(y), sink_(sink), fz_(fz), surface_(surface), throttle_(throttle), speed_(speed) {}
    void on_external_step(const StepContext&) override {
      out_.push_back({t_.value(y_), t_.value(sink_), t_.value(fz_), t_.value(throttle_), t_.value(speed_),
                      static_cast<int>(t_.value(surface_))});
    }
  private:
    const SignalTable& t_;
    std::vector<Sample>& out_;
    SignalId y_, sink_, fz_, surface_, throttle_, speed_;
  };
  s.manager().add_component<Probe>(t, samples, y, sink, fz, surface, throttle, speed);
  s.run();

  const auto& surfaces = s.terrain().surfaces();
  const int mud = surfaces.index_of("mud"), asphalt = surfaces.index_of("asphalt_dry");
  terrain::SoilParams soil;
  const auto& p = *surfaces.at(mud).soil;
  soil.k_c = p.k_c_n_per_m_n1;
  soil.k_phi = p.k_phi_n_per_m_n2;
  soil.n = p.n_exponent;
  double road_throttle = 0, mud_throttle = 0;
  int road_n = 0, mud_n = 0;
  for (const Sample& m : samples) {
    if (m.surface == asphalt) {
      EXPECT_EQ(m.sink, 0.0) << "no sinkage on the road (y = " << m.y << ")";
    }
    // Firm ground beyond the field (grass, then the road), at the same target speed.
    if (m.y > 30.0 && m.sink == 0.0 && m.speed > 4.5) road_throttle += m.throttle, ++road_n;
    if (m.surface == mud && m.y > -50.0 && m.y < 0.0) {  // well inside the field, settled
      const vehicle::WheelPlace& wheel = s.vehicle().layout().front();  // the tyre the soil feels
      const double bekker = terrain::bekker_static_sinkage(soil, wheel.radius_m, wheel.width_m, m.fz);
      EXPECT_NEAR(m.sink, bekker, 0.3 * bekker) << "at y = " << m.y;
      mud_throttle += m.throttle, ++mud_n;
    }
  }
  ASSERT_GT(road_n, 20);
  ASSERT_GT(mud_n, 200) << "the vehicle should cross well into the mud";
  EXPECT_GT(mud_throttle / mud_n, 1.3 * road_throttle / road_n) << "mud must take more throttle than firm ground";
}

// The wheels leave ruts where they crossed the mud, as deep as they sank, with berms beside them,
// and none on the road they started from. The ruts stay in the terrain for the session.
TEST(SoilUnderTheWheels, TheCrossingLeavesRutsInTheMudOnly) {
  session::SessionOptions o;
  o.scenario_file = "content/scenarios/mud_crossing.toml";
  o.duration_s = 14.0;  // still in the field, past y = -45
  o.fast = true;
  o.quiet = true;
  session::Session s(o);
  s.run();
  const terrain::Terrain& t = s.terrain();
  ASSERT_NE(t.deformation(), nullptr);
  ASSERT_GT(t.deformation()->tiles(), 0u);
  const double track = s.vehicle().def().axles[0].track_m;
  const double sunk = s.signals().value(s.signals().resolve("wheel/0/sinkage"));
  const double y = s.signals().value(s.signals().resolve("vehicle/y"));
  ASSERT_GT(y, -40.0) << "the vehicle should be well into the field";
  ASSERT_LT(y, 15.0) << "and still in it";
  ASSERT_GT(sunk, 0.02);
  // Across the field at y = -45 (crossed long ago): the deepest point near each wheel's track.
  for (double side : {-0.5, 0.5}) {
    double deepest = 0.0, highest = 0.0;
    for (double x = side * track - 0.6; x <= side * track + 0.6; x += 0.01) {
      deepest = std::min(deepest, t.deformation()->delta(x, -45.0));
      highest = std::max(highest, t.deformation()->delta(x, -45.0));
    }
    EXPECT_NEAR(-deepest, sunk, 0.35 * sunk) << "rut at x = " << side * track;
    EXPECT_GT(highest, 0.002) << "berm beside the rut at x = " << side * track;
  }
  // The start on the road (y = -80) and the grass verge the vehicle never touched are untouched.
  for (double x = -2.0; x <= 2.0; x += 0.05) EXPECT_EQ(t.deformation()->delta(x, -79.0), 0.0);
  EXPECT_EQ(t.deformation()->delta(10.0, -45.0), 0.0);
}
