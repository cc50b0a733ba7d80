// The DIS room's pure parts: the PDU's bytes both ways, geodesy against published points, dead
// reckoning, the send thresholds, bad datagrams dropped and counted, the entity table.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "dis/dead_reckoning.hpp"
#include "dis/entities.hpp"
#include "dis/entity_types.hpp"
#include "dis/geodesy.hpp"
#include "dis/pdu.hpp"
#include "dis/sender.hpp"

namespace cabsim::dis {
namespace {

constexpr double kPi = 3.14159265358979323846;

EntityStatePdu sample_pdu() {
  EntityStatePdu p;
  p.exercise = 3;
  p.timestamp = dis_timestamp(12.5);
  p.id = {7, 42, 1001};
  p.force = 1;
  p.type = entity_type_of("light_utility_4x4");
  p.velocity_mps = {1.5f, -2.25f, 0.125f};
  p.location_m = {4201000.25, 172460.5, 4780100.75};
  p.orientation_rad = {0.5f, -0.25f, 0.125f};
  p.appearance = 0x00010000u;
  p.dead_reckoning = 4;
  p.acceleration_mps2 = {0.25f, 0.5f, -0.75f};
  p.angular_velocity_rad_s = {0.01f, -0.02f, 0.3f};
  p.marking = "CABSIM 1";
  p.capabilities = 0;
  return p;
}

TEST(DisPdu, EncodesTheStandardLayout) {
  const std::vector<std::uint8_t> b = encode(sample_pdu());
  ASSERT_EQ(b.size(), 144u);
  EXPECT_EQ(b[0], 7);   // protocol version
  EXPECT_EQ(b[1], 3);   // exercise
  EXPECT_EQ(b[2], 1);   // entity state
  EXPECT_EQ(b[3], 1);   // entity information family
  EXPECT_EQ(b[8] << 8 | b[9], 144);
  EXPECT_EQ(b[12] << 8 | b[13], 7);     // site, big-endian
  EXPECT_EQ(b[14] << 8 | b[15], 42);    // application
  EXPECT_EQ(b[16] << 8 | b[17], 1001);  // entity
  EXPECT_EQ(b[18], 1);                  // friendly
  EXPECT_EQ(b[20], 1);                  // platform
  EXPECT_EQ(b[21], 1);                  // land
  EXPECT_EQ(b[22] << 8 | b[23], 225);   // USA
  EXPECT_EQ(b[24], 6);
  EXPECT_EQ(b[25], 1);
  EXPECT_EQ(b[26], 1);
  // The location's x as a big-endian IEEE double at offset 48.
  std::uint64_t bits = 0;
  for (int k = 0; k < 8; ++k) bits = bits << 8 | b[48 + k];
  double x = 0.0;
  std::memcpy(&x, &bits, 8);
  EXPECT_EQ(x, 4201000.25);
  EXPECT_EQ(b[88], 4);   // DRM(R,V,W)
  EXPECT_EQ(b[128], 1);  // ASCII marking
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(&b[129]), 8), "CABSIM 1");
  EXPECT_EQ(b[137], 0);
}

TEST(DisPdu, RoundTripsEveryField) {
  const EntityStatePdu in = sample_pdu();
  const std::vector<std::uint8_t> b = encode(in);
  const Decoded d = decode(b.data(), b.size());
  ASSERT_TRUE(d.pdu) << describe(d.rejection);
  const EntityStatePdu& out = *d.pdu;
  EXPECT_EQ(out.exercise, in.exercise);
  EXPECT_EQ(out.timestamp, in.timestamp);
  EXPECT_EQ(out.id, in.id);
  EXPECT_EQ(out.force, in.force);
  EXPECT_EQ(out.type, in.type);
  EXPECT_EQ(out.velocity_mps, in.velocity_mps);
  EXPECT_EQ(out.location_m, in.location_m);
  EXPECT_EQ(out.orientation_rad, in.orientation_rad);
  EXPECT_EQ(out.appearance, in.appearance);
  EXPECT_EQ(out.dead_reckoning, in.dead_reckoning);
  EXPECT_EQ(out.acceleration_mps2, in.acceleration_mps2);
  EXPECT_EQ(out.angular_velocity_rad_s, in.angular_velocity_rad_s);
  EXPECT_EQ(out.marking, in.marking);
  EXPECT_EQ(out.capabilities, in.capabilities);
}

TEST(DisPdu, MarkingIsCutToElevenCharacters) {
  EntityStatePdu p = sample_pdu();
  p.marking = "A MUCH TOO LONG MARKING";
  const auto b = encode(p);
  EXPECT_EQ(b.size(), 144u);
  EXPECT_EQ(decode(b.data(), b.size()).pdu->marking, "A MUCH TOO ");
}

TEST(DisPdu, AcceptsAndSkipsVariableParameterRecords) {
  std::vector<std::uint8_t> b = encode(sample_pdu());
  b[19] = 2;
  b[8] = 0;
  b[9] = 144 + 32;
  b.resize(144 + 32, 0xAB);
  const Decoded d = decode(b.data(), b.size());
  ASSERT_TRUE(d.pdu) << describe(d.rejection);
  EXPECT_EQ(d.pdu->id, sample_pdu().id);
}

TEST(DisPdu, BadDatagramsAreRejectedWithTheirReason) {
  const std::vector<std::uint8_t> good = encode(sample_pdu());
  EXPECT_EQ(decode(good.data(), 5).rejection, Rejection::truncated);
  EXPECT_EQ(decode(good.data(), 143).rejection, Rejection::truncated);
  EXPECT_EQ(decode(nullptr, 0).rejection, Rejection::truncated);
  auto b = good;
  b[9] = 140;  // length field says 140
  EXPECT_EQ(decode(b.data(), b.size()).rejection, Rejection::length_mismatch);
  b = good;
  b[19] = 1;  // one record announced, none there
  EXPECT_EQ(decode(b.data(), b.size()).rejection, Rejection::length_mismatch);
  b = good;
  b.push_back(0);  // a byte more than the length says
  EXPECT_EQ(decode(b.data(), b.size()).rejection, Rejection::length_mismatch);
  b = good;
  b[0] = 6;  // IEEE 1278.1a-1998
  EXPECT_EQ(decode(b.data(), b.size()).rejection, Rejection::wrong_version);
  b = good;
  b[2] = 2;  // fire PDU
  EXPECT_EQ(decode(b.data(), b.size()).rejection, Rejection::not_entity_state);
  b = good;
  b[3] = 2;  // warfare family
  EXPECT_EQ(decode(b.data(), b.size()).rejection, Rejection::not_entity_state);

  EntityStatePdu p = sample_pdu();
  p.location_m[1] = std::numeric_limits<double>::quiet_NaN();
  b = encode(p);
  EXPECT_EQ(decode(b.data(), b.size()).rejection, Rejection::implausible);
  p = sample_pdu();
  p.location_m = {0.0, 0.0, 0.0};  // the Earth's centre
  b = encode(p);
  EXPECT_EQ(decode(b.data(), b.size()).rejection, Rejection::implausible);
  p = sample_pdu();
  p.location_m = {1e12, 0.0, 0.0};
  b = encode(p);
  EXPECT_EQ(decode(b.data(), b.size()).rejection, Rejection::implausible);
  p = sample_pdu();
  p.velocity_mps[0] = std::numeric_limits<float>::infinity();
  b = encode(p);
  EXPECT_EQ(decode(b.data(), b.size()).rejection, Rejection::implausible);
  p = sample_pdu();
  p.velocity_mps[0] = 1e5f;
  b = encode(p);
  EXPECT_EQ(decode(b.data(), b.size()).rejection, Rejection::implausible);
  p = sample_pdu();
  p.dead_reckoning = 200;
  b = encode(p);
  EXPECT_EQ(decode(b.data(), b.size()).rejection, Rejection::implausible);
}

TEST(DisPdu, TimestampIsRelativeTimePastTheHour) {
  EXPECT_EQ(dis_timestamp(0.0), 0u);
  EXPECT_EQ(dis_timestamp(1800.0), 1u << 31);  // half an hour: 2^30 units, shifted
  EXPECT_EQ(dis_timestamp(3600.0), 0u);
  EXPECT_EQ(dis_timestamp(1.0) & 1u, 0u);
}

TEST(DisGeodesy, OriginOfLatitudeAndLongitudeIsOnTheEquatorAtGreenwich) {
  const Eigen::Vector3d p = geodetic_to_ecef({0.0, 0.0, 0.0});
  EXPECT_NEAR(p.x(), 6378137.0, 1e-6);
  EXPECT_NEAR(p.y(), 0.0, 1e-6);
  EXPECT_NEAR(p.z(), 0.0, 1e-6);
  const Eigen::Vector3d pole = geodetic_to_ecef({90.0, 0.0, 0.0});
  EXPECT_NEAR(pole.z(), 6356752.314245, 1e-5);  // WGS-84 semi-minor axis
  EXPECT_NEAR(geodetic_to_ecef({0.0, 90.0, 100.0}).y(), 6378237.0, 1e-6);
}

// IOGP Guidance Note 7-2 (EPSG method 9602), the worked example on WGS 84:
// 53deg 48' 33.820" N, 2deg 07' 46.380" E, h 73.0 m -> X 3771793.968, Y 140253.342, Z 5124304.349 m.
TEST(DisGeodesy, MatchesThePublishedEpsgExample) {
  const Geodetic g{53.0 + 48.0 / 60.0 + 33.820 / 3600.0, 2.0 + 7.0 / 60.0 + 46.380 / 3600.0, 73.0};
  const Eigen::Vector3d p = geodetic_to_ecef(g);
  EXPECT_NEAR(p.x(), 3771793.968, 0.001);
  EXPECT_NEAR(p.y(), 140253.342, 0.001);
  EXPECT_NEAR(p.z(), 5124304.349, 0.001);
  const Geodetic back = ecef_to_geodetic(p);
  EXPECT_NEAR(back.lat_deg, g.lat_deg, 1e-9);
  EXPECT_NEAR(back.lon_deg, g.lon_deg, 1e-9);
  EXPECT_NEAR(back.alt_m, g.alt_m, 1e-3);
}

TEST(DisGeodesy, LocalFrameIsEastNorthUpAtTheOrigin) {
  const LocalFrame f({0.0, 0.0, 0.0});
  // At 0 N 0 E: east is ECEF +y, north +z, up +x.
  const Eigen::Vector3d e = f.to_ecef({10.0, 0.0, 0.0});
  EXPECT_NEAR(e.x(), 6378137.0, 1e-6);
  EXPECT_NEAR(e.y(), 10.0, 1e-9);
  EXPECT_NEAR(f.to_ecef({0.0, 5.0, 0.0}).z(), 5.0, 1e-9);
  EXPECT_NEAR(f.to_ecef({0.0, 0.0, 3.0}).x(), 6378140.0, 1e-6);
  const LocalFrame g({48.1, 11.6, 520.0});
  const Eigen::Vector3d local(123.0, -45.0, 6.0);
  EXPECT_LT((g.to_local(g.to_ecef(local)) - local).norm(), 1e-6);
  // Up at the origin is the ellipsoid normal: the geodetic height grows by its length.
  EXPECT_NEAR(ecef_to_geodetic(g.to_ecef({0.0, 0.0, 100.0})).alt_m, 620.0, 1e-3);
}

TEST(DisGeodesy, AttitudeRoundTripsThroughTheStandardsEulerAngles) {
  const LocalFrame f({48.1, 11.6, 520.0});
  for (const auto& rpy : {Eigen::Vector3d(0.0, 0.0, 0.0), Eigen::Vector3d(0.1, -0.2, 2.5), Eigen::Vector3d(-0.05, 0.3, -1.0)}) {
    const DisEuler e = f.attitude_to_dis(rpy.x(), rpy.y(), rpy.z());
    const Eigen::Vector3d back = f.attitude_from_dis(e);
    EXPECT_NEAR(back.x(), rpy.x(), 1e-9);
    EXPECT_NEAR(back.y(), rpy.y(), 1e-9);
    EXPECT_NEAR(back.z(), rpy.z(), 1e-9);
  }
  // At 0 N 0 E a vehicle level, heading north: its DIS body x is ECEF +z (north), its z (down)
  // is ECEF -x: psi 0, theta -90 deg (the nose up the z axis).
  const DisEuler north = LocalFrame({0.0, 0.0, 0.0}).attitude_to_dis(0.0, 0.0, kPi / 2);
  EXPECT_NEAR(north.theta, -kPi / 2, 1e-9);
}

KinematicState moving(int algorithm) {
  KinematicState s;
  s.position_m = {6378137.0, 0.0, 0.0};
  s.velocity_mps = {0.0, 10.0, 0.0};
  s.acceleration_mps2 = {0.0, 2.0, 0.0};
  s.angular_velocity_rad_s = {0.0, 0.0, 0.5};
  s.algorithm = algorithm;
  return s;
}

TEST(DisDeadReckoning, WorldAlgorithms) {
  EXPECT_EQ(dead_reckon(moving(1), 2.0).position_m, moving(1).position_m);
  EXPECT_NEAR(dead_reckon(moving(2), 2.0).position_m.y(), 20.0, 1e-9);
  EXPECT_NEAR(dead_reckon(moving(4), 2.0).position_m.y(), 24.0, 1e-9);  // + a t^2 / 2
  EXPECT_NEAR(dead_reckon(moving(5), 2.0).position_m.y(), 24.0, 1e-9);
  // R variants turn about body z at 0.5 rad/s: 1 rad in 2 s; F variants hold the attitude.
  EXPECT_NEAR(orientation_difference_rad(dead_reckon(moving(4), 2.0).body_to_world, Eigen::Matrix3d::Identity()), 1.0, 1e-9);
  EXPECT_NEAR(orientation_difference_rad(dead_reckon(moving(3), 2.0).body_to_world, Eigen::Matrix3d::Identity()), 1.0, 1e-9);
  EXPECT_EQ(dead_reckon(moving(5), 2.0).body_to_world, Eigen::Matrix3d::Identity());
  EXPECT_EQ(dead_reckon(moving(2), 2.0).body_to_world, Eigen::Matrix3d::Identity());
}

TEST(DisDeadReckoning, BodyAlgorithmsFollowTheTurn) {
  // FPB: no turn, the same straight line as FPW.
  EXPECT_LT((dead_reckon(moving(6), 2.0).position_m - dead_reckon(moving(2), 2.0).position_m).norm(), 1e-9);
  // RPB: a body moving at 10 m/s along its y and turning at 0.5 rad/s about z drives a circle of
  // radius 20 m: after half a turn (2 pi s) it is 40 m across, back on y = 0.
  KinematicState s = moving(7);
  const Extrapolated half = dead_reckon(s, kPi / 0.5);
  EXPECT_NEAR(half.position_m.y() - s.position_m.y(), 0.0, 1e-6);
  EXPECT_NEAR(std::abs(half.position_m.x() - s.position_m.x()), 40.0, 1e-6);
  // Against a fine numerical integration for RVB (body acceleration along y).
  s = moving(8);
  Eigen::Vector3d p = s.position_m;
  const double dt = 1e-4;
  for (int k = 0; k < 20000; ++k) {
    const double t = (k + 0.5) * dt;
    const Eigen::Matrix3d turn = Eigen::AngleAxisd(0.5 * t, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    p += turn * (s.velocity_mps + s.acceleration_mps2 * t) * dt;
  }
  EXPECT_LT((dead_reckon(s, 2.0).position_m - p).norm(), 1e-4);
  // FVB: body acceleration, no turn.
  EXPECT_NEAR(dead_reckon(moving(9), 2.0).position_m.y(), 24.0, 1e-9);
}

TEST(DisSender, SendsFirstThenOnThresholdsAndHeartbeat) {
  const LocalFrame frame({48.1, 11.6, 520.0});
  SendPolicy policy({1.0, 3.0, 5.0});
  OwnVehicle v;
  v.velocity_mps = {10.0, 0.0, 0.0};
  EXPECT_TRUE(policy.due(to_dis(frame, v), 0.0));
  policy.sent(to_dis(frame, v), 0.0);
  // Straight on at constant speed: dead reckoning is exact, only the heartbeat sends.
  for (double t = 0.1; t < 4.95; t += 0.1) {
    OwnVehicle now = v;
    now.position_m.x() = 10.0 * t;
    EXPECT_FALSE(policy.due(to_dis(frame, now), t)) << t;
  }
  OwnVehicle later = v;
  later.position_m.x() = 50.0;
  EXPECT_TRUE(policy.due(to_dis(frame, later), 5.0));
  // 1.2 m off the dead-reckoned track: due; 0.8 m: not.
  OwnVehicle off = v;
  off.position_m = {10.0, 1.2, 0.0};
  EXPECT_TRUE(policy.due(to_dis(frame, off), 1.0));
  off.position_m = {10.0, 0.8, 0.0};
  EXPECT_FALSE(policy.due(to_dis(frame, off), 1.0));
  // Turned 4 degrees without a yaw rate sent: due; 2 degrees: not.
  OwnVehicle turned = v;
  turned.position_m.x() = 10.0;
  turned.yaw_rad = 4.0 * kPi / 180.0;
  EXPECT_TRUE(policy.due(to_dis(frame, turned), 1.0));
  turned.yaw_rad = 2.0 * kPi / 180.0;
  EXPECT_FALSE(policy.due(to_dis(frame, turned), 1.0));
}

TEST(DisSender, KinematicsSurviveThePdu) {
  const LocalFrame frame({48.1, 11.6, 520.0});
  OwnVehicle v;
  v.position_m = {100.0, -50.0, 3.0};
  v.velocity_mps = {5.0, 2.0, 0.1};
  v.rates_rad_s = {0.01, 0.02, 0.3};
  v.roll_rad = 0.02;
  v.pitch_rad = -0.05;
  v.yaw_rad = 1.2;
  EntityStatePdu pdu;
  fill_kinematics(to_dis(frame, v), pdu);
  const auto bytes = encode(pdu);
  const KinematicState back = kinematics_of(*decode(bytes.data(), bytes.size()).pdu);
  EXPECT_LT((frame.to_local(back.position_m) - v.position_m).norm(), 1e-6);
  const Eigen::Vector3d rpy = frame.attitude_from_dis(euler_of(back.body_to_world));
  EXPECT_NEAR(rpy.z(), 1.2, 1e-6);
  EXPECT_NEAR(rpy.y(), -0.05, 1e-6);
  // Yaw rate left (vehicle z up) is DIS body z (down) negative.
  EXPECT_NEAR(back.angular_velocity_rad_s.z(), -0.3, 1e-6);
  EXPECT_EQ(back.algorithm, 4);
}

TEST(DisEntityTypes, ShippedKindsAndBack) {
  EXPECT_EQ(entity_type_of("light_utility_4x4"), (EntityType{1, 1, 225, 6, 1, 1, 0}));
  EXPECT_EQ(entity_type_of("truck_6x6"), (EntityType{1, 1, 225, 7, 12, 0, 0}));
  EXPECT_EQ(entity_type_of("carrier_8x8"), (EntityType{1, 1, 225, 2, 41, 1, 0}));
  EXPECT_EQ(entity_type_of("passenger_car"), (EntityType{1, 1, 78, 81, 70, 0, 0}));
  EXPECT_EQ(entity_type_of("hovercraft"), (EntityType{1, 1, 0, 0, 0, 0, 0}));
  EXPECT_EQ(vehicle_kind_of({1, 1, 225, 6, 1, 37, 3}), "light_utility_4x4");  // an M1116 is drawn as the HMMWV
  EXPECT_EQ(vehicle_kind_of({1, 2, 225, 1, 1, 0, 0}), "");
}

class DisEntityTableTest : public ::testing::Test {
protected:
  SignalTable signals;
  RemoteVehicles remote;
  LocalFrame frame{Geodetic{48.1, 11.6, 520.0}};
  EntityTableDef def{.own = {1, 1, 1}, .exercise = 1};
  EntityTable table{def, frame, signals, remote};

  std::vector<std::uint8_t> pdu_at(EntityId id, const Eigen::Vector3d& local, const Eigen::Vector3d& v_local) {
    OwnVehicle v;
    v.position_m = local;
    v.velocity_mps = v_local;
    EntityStatePdu p;
    p.exercise = 1;
    p.id = id;
    p.type = entity_type_of("truck_6x6");
    fill_kinematics(to_dis(frame, v), p);
    return encode(p);
  }
  void tick_to(double t) {
    while (time < t - 1e-9) {
      table.advance({tick, time, 0.01});
      time += 0.01;
      ++tick;
    }
  }
  double value(const std::string& name) { return signals.value(signals.resolve(name)); }
  double time = 0.0;
  std::int64_t tick = 0;
};

TEST_F(DisEntityTableTest, AnEntityIsDeadReckonedStaleAndRemoved) {
  const auto b = pdu_at({5, 6, 7}, {10.0, 20.0, 1.0}, {3.0, 0.0, 0.0});
  table.apply_datagram(b.data(), b.size(), 0.0);
  ASSERT_EQ(remote.size(), 1u);
  EXPECT_EQ(remote[0].signal_prefix, "dis/5_6_7");
  EXPECT_EQ(remote[0].vehicle_kind, "truck_6x6");
  tick_to(2.0);
  EXPECT_NEAR(value("dis/5_6_7/x"), 16.0, 1e-3);  // 10 m + 3 m/s x 2 s
  EXPECT_NEAR(value("dis/5_6_7/y"), 20.0, 1e-3);
  EXPECT_EQ(value("dis/entities"), 1.0);
  tick_to(7.0);
  EXPECT_EQ(value("dis/5_6_7/stale"), 1.0);
  EXPECT_NEAR(value("dis/5_6_7/x"), 28.0, 1e-3);  // held where it was at 6 s
  EXPECT_EQ(value("dis/entities"), 0.0);
  EXPECT_EQ(value("dis/5_6_7/in_world"), 1.0);
  tick_to(12.5);
  EXPECT_EQ(value("dis/5_6_7/in_world"), 0.0);
  const auto again = pdu_at({5, 6, 7}, {0.0, 0.0, 0.0}, {0.0, 0.0, 0.0});
  table.apply_datagram(again.data(), again.size(), 12.5);
  tick_to(12.6);
  EXPECT_EQ(value("dis/5_6_7/in_world"), 1.0);
  EXPECT_EQ(remote.size(), 1u);
  EXPECT_EQ(table.pdus_applied(), 2u);
  // The pose the bodies are put at, by tick: in the world until 12 s after the last PDU.
  ASSERT_EQ(table.size(), 1u);
  EXPECT_EQ(table.vehicle_kind(0), "truck_6x6");
  ASSERT_TRUE(table.pose_at(0, 13.0));
  EXPECT_NEAR((*table.pose_at(0, 13.0))[0], 0.0, 1e-3);
  EXPECT_FALSE(table.pose_at(0, 24.6));
}

TEST_F(DisEntityTableTest, OwnAndOtherExercisesAreIgnoredBadOnesCounted) {
  const auto own = pdu_at({1, 1, 1}, {0.0, 0.0, 0.0}, {0.0, 0.0, 0.0});
  table.apply_datagram(own.data(), own.size(), 0.0);
  auto other = pdu_at({2, 2, 2}, {0.0, 0.0, 0.0}, {0.0, 0.0, 0.0});
  other[1] = 9;  // exercise 9
  table.apply_datagram(other.data(), other.size(), 0.0);
  EXPECT_EQ(remote.size(), 0u);
  EXPECT_EQ(table.ignored_own_or_other_exercise(), 2u);
  auto bad = pdu_at({3, 3, 3}, {0.0, 0.0, 0.0}, {0.0, 0.0, 0.0});
  table.apply_datagram(bad.data(), 100, 0.0);
  bad[0] = 5;
  table.apply_datagram(bad.data(), bad.size(), 0.0);
  EXPECT_EQ(table.dropped().truncated, 1u);
  EXPECT_EQ(table.dropped().wrong_version, 1u);
  EXPECT_EQ(value("dis/pdus_dropped"), 2.0);
  EXPECT_EQ(remote.size(), 0u);
}

}  // namespace
}  // namespace cabsim::dis
