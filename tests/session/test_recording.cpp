#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "sim/core/error.hpp"
#include "sim/session/recording.hpp"

using namespace cabsim;
using namespace cabsim::session;

TEST(Recording, RoundTripsInputsAndEventsInOrder) {
  const auto file = std::filesystem::temp_directory_path() / "cabsim_rec_roundtrip.cbrec";
  {
    RecordingWriter w(file, {{"version", 1}, {"note", "test"}});
    for (int i = 0; i < 123; ++i) {
      InputRecord r;
      r.step = i;
      r.input.steer = 0.001 * i;
      r.input.gear = i % 3 - 1;
      r.input.buttons = static_cast<std::uint16_t>(i);
      r.link_ok = i % 5 != 0;
      w.add_input(r);
      if (i == 60) w.add_event(ChunkType::set, {{"step", 61}, {"signal", "session/estop"}, {"value", 1}});
    }
    w.finish({{"steps", 123}});
  }
  const Recording rec = read_recording(file);
  EXPECT_TRUE(rec.complete);
  EXPECT_EQ(rec.header["note"], "test");
  ASSERT_EQ(rec.inputs.size(), 123u);
  EXPECT_EQ(rec.inputs[77].input.steer, 0.001 * 77);
  EXPECT_EQ(rec.inputs[77].input.gear, 77 % 3 - 1);
  EXPECT_EQ(rec.inputs[77].input.buttons, 77);
  EXPECT_FALSE(rec.inputs[75].link_ok);
  ASSERT_EQ(rec.events.size(), 1u);
  EXPECT_EQ(rec.events[0].step, 61);
}

TEST(Recording, RoundTripsChangesWithinAStep) {
  const auto file = std::filesystem::temp_directory_path() / "cabsim_rec_changes.cbrec";
  {
    RecordingWriter w(file, {{"version", 1}, {"externals", {"cab/frames"}}});
    for (int i = 0; i < 70; ++i) {
      InputRecord r;
      r.step = i;
      r.input.throttle = 0.01 * i;
      r.externals = {static_cast<double>(i)};
      if (i % 7 == 3) {
        DriverInput a = r.input, b = r.input;
        a.steer = 0.1;
        b.steer = -0.1;
        b.buttons = 5;
        r.changes = {{2, a, true}, {9, b, false}};
      }
      w.add_input(r);
    }
    w.finish({{"steps", 70}});
  }
  const Recording rec = read_recording(file);
  ASSERT_TRUE(rec.complete) << rec.damage;
  ASSERT_EQ(rec.inputs.size(), 70u);
  EXPECT_TRUE(rec.inputs[4].changes.empty());
  EXPECT_EQ(rec.inputs[4].externals.at(0), 4.0);
  const InputRecord& r = rec.inputs[66];
  ASSERT_EQ(r.changes.size(), 2u);
  EXPECT_EQ(r.changes[0].tick_in_step, 2);
  EXPECT_EQ(r.changes[0].input.steer, 0.1);
  EXPECT_EQ(r.changes[1].tick_in_step, 9);
  EXPECT_EQ(r.changes[1].input.buttons, 5);
  EXPECT_FALSE(r.changes[1].link_ok);
  EXPECT_EQ(r.externals.at(0), 66.0) << "the externals stay in place before the changes";
  EXPECT_EQ(rec.inputs[67].input.throttle, 0.67);
}

TEST(Recording, ChunksReachTheFileWithinASecondOfSteps) {
  // A killed process loses only what has not been flushed: at most kStepsPerChunk steps, which
  // is under a second at the default 10 ms external step.
  EXPECT_LE(RecordingWriter::kStepsPerChunk * 0.01, 1.0);
  const auto file = std::filesystem::temp_directory_path() / "cabsim_rec_flush.cbrec";
  RecordingWriter w(file, {{"version", 1}});
  for (std::size_t i = 0; i < RecordingWriter::kStepsPerChunk; ++i) w.add_input({static_cast<std::int64_t>(i), {}, true, {}, {}});
  // No finish: read while the writer is still open, as after a SIGKILL.
  const Recording rec = read_recording(file);
  EXPECT_EQ(rec.inputs.size(), RecordingWriter::kStepsPerChunk);
  EXPECT_FALSE(rec.complete);
}

TEST(Recording, NotARecordingIsAnInputError) {
  const auto file = std::filesystem::temp_directory_path() / "cabsim_rec_not.cbrec";
  std::ofstream(file) << "hello world, not a recording";
  EXPECT_THROW(read_recording(file), InputError);
  EXPECT_THROW(read_recording("/no/such/file.cbrec"), InputError);
}

// A device that is always full (/dev/full: every write that reaches it fails with ENOSPC): the
// writer says so at once, naming the file and the reason, where it used to lose the data in
// silence.
TEST(Recording, AFullDeviceIsAnErrorNamedAtOnce) {
  if (!std::filesystem::exists("/dev/full")) GTEST_SKIP() << "no /dev/full on this system";
  RecordingWriter w("/dev/full", {{"version", 1}});
  EXPECT_FALSE(w.ok()) << "the header's flush already fails";
  EXPECT_EQ(w.error(), "/dev/full: cannot write the recording: No space left on device");
  InputRecord r;
  for (int i = 0; i < 120; ++i, ++r.step) w.add_input(r);
  w.finish({{"steps", 120}});
  EXPECT_EQ(w.error(), "/dev/full: cannot write the recording: No space left on device") << "the first failure is kept";
}

TEST(Recording, AGoodFileStaysOk) {
  const auto file = std::filesystem::temp_directory_path() / "cabsim_rec_ok.cbrec";
  RecordingWriter w(file, {{"version", 1}});
  InputRecord r;
  for (int i = 0; i < 120; ++i, ++r.step) w.add_input(r);
  w.finish({{"steps", 120}});
  EXPECT_TRUE(w.ok());
  EXPECT_EQ(w.error(), "");
}
