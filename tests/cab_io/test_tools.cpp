// The cab tools in process: the scripted-inputs reader, cab-sim sending a CSV through a real UDP
// link and printing the $CABOUT lines it gets, typed commands, and `calibrate inputs`.
#include <gtest/gtest.h>

#include <CLI/CLI.hpp>

#include <atomic>
#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

#include "cab_io/cab_link.hpp"
#include "cab_io/cab_tools.hpp"
#include "cab_io/cli.hpp"
#include "sim/core/error.hpp"

using namespace cabsim;
using namespace cabsim::cab;
using namespace std::chrono_literals;

namespace {

const std::string kDrive = CABSIM_CAB_TEST_DATA "/short_drive.csv";

std::string csv_error(const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / "cabsim_cab_bad.csv";
  std::ofstream(path) << text;
  try {
    read_scripted_inputs(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(ScriptedInputs, ReadsRowsAsRawCounts) {
  const auto rows = read_scripted_inputs(kDrive);
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0].frame.clutch, 10000);
  EXPECT_EQ(rows[0].frame.buttons, static_cast<unsigned>(CabButton::ignition) | static_cast<unsigned>(CabButton::handbrake));
  EXPECT_EQ(rows[2].frame.steer, 2500);
  EXPECT_EQ(rows[2].frame.throttle, 4000);
  EXPECT_EQ(rows[3].frame.steer, -5000);
  EXPECT_EQ(rows[3].frame.gear, 2);
  EXPECT_DOUBLE_EQ(rows[3].t, 0.2);
}

TEST(ScriptedInputs, BadFilesNameLineColumnAndRange) {
  const std::string header = "t,steer,throttle,brake,clutch,gear,handbrake\n";
  EXPECT_NE(csv_error("t,steer\n0,0\n").find(":1:1: header must be"), std::string::npos);
  EXPECT_NE(csv_error(header + "0,0,0,0,0,1,0\n0.1,1.5,0,0,0,1,0\n").find(":3:5: steer = 1.5 is out of range; allowed [-1, 1]"),
            std::string::npos)
      << csv_error(header + "0,0,0,0,0,1,0\n0.1,1.5,0,0,0,1,0\n");
  EXPECT_NE(csv_error(header + "0,nan,0,0,0,1,0\n").find("not a finite number"), std::string::npos);
  EXPECT_NE(csv_error(header + "0,0,0,0,0,1.5,0\n").find("gear must be a whole number"), std::string::npos);
  EXPECT_NE(csv_error(header + "0,0,0,0,0,1\n").find("row has 6 fields, the header 7"), std::string::npos);
  EXPECT_NE(csv_error(header + "0,0,0,0,0,1,0,9\n").find("row has 8 fields, the header 7"), std::string::npos);
  EXPECT_NE(csv_error(header + "1,0,0,0,0,1,0\n0.5,0,0,0,0,1,0\n").find(":3:1: t must not go back in time"), std::string::npos);
  EXPECT_NE(csv_error(header).find("no input rows"), std::string::npos);
}

TEST(CabSim, SendsTheScriptAndPrintsWhatComesBack) {
  CabLink link(parse_link_uri("udp:127.0.0.1:0"));
  CabSimOptions options;
  options.to = "udp:127.0.0.1:" + std::to_string(link.local_port());
  options.csv = kDrive;
  options.rate_hz = 100.0;
  std::istringstream in;
  std::ostringstream out, err;
  std::thread sim([&] { run_cab_sim(options, in, out, err); });
  // The simulation side answers with $CABOUT once it hears the cab, and watches the script go by.
  bool saw_throttle = false;
  for (int i = 0; i < 200 && !(link.latest().has_frame && link.latest().frame.gear == 2); ++i) {
    std::this_thread::sleep_for(5ms);
    if (link.latest().frame.throttle == 4000) saw_throttle = true;
    if (link.latest().has_frame) link.send_line(encode_cabout({static_cast<std::uint16_t>(i), 123, 800, 1, 0, 0}));
  }
  sim.join();
  EXPECT_TRUE(saw_throttle);
  EXPECT_EQ(link.latest().frame.steer, -5000);
  EXPECT_GE(link.latest().stats.lines_ok, 15u) << "0.2 s of script at 100 Hz";
  EXPECT_EQ(link.latest().stats.lines_bad, 0u);
  EXPECT_EQ(link.latest().stats.seq_gaps, 0u);
  EXPECT_NE(out.str().find("$CABOUT,"), std::string::npos);
  EXPECT_EQ(out.str().find("bad"), std::string::npos) << out.str();
  EXPECT_NE(err.str().find("sent"), std::string::npos);
}

TEST(CabSim, InteractiveCommandsChangeWhatIsSent) {
  CabLink link(parse_link_uri("udp:127.0.0.1:0"));
  CabSimOptions options;
  options.to = "udp:127.0.0.1:" + std::to_string(link.local_port());
  options.linger_s = 0.05;
  std::istringstream in("throttle 0.5\ngear 3\npress horn\nsteer 7\nwheee\npress hron\n");
  std::ostringstream out, err;
  run_cab_sim(options, in, out, err);
  for (int i = 0; i < 100 && link.latest().frame.gear != 3; ++i) std::this_thread::sleep_for(5ms);
  EXPECT_EQ(link.latest().frame.throttle, 5000);
  EXPECT_EQ(link.latest().frame.gear, 3);
  EXPECT_TRUE(link.latest().frame.buttons & static_cast<unsigned>(CabButton::horn));
  EXPECT_EQ(link.latest().frame.steer, 0) << "7 is refused";
  EXPECT_NE(err.str().find("takes a number in [-1, 1]"), std::string::npos) << err.str();
  EXPECT_NE(err.str().find("unknown command 'wheee'"), std::string::npos);
  EXPECT_NE(err.str().find("did you mean 'horn'"), std::string::npos);
}

TEST(CabCommands, CalibrateInputsJoinsAnExistingCalibrateAndPrintsLiveValues) {
  CLI::App app;
  CLI::App* calibrate = app.add_subcommand("calibrate");
  calibrate->add_subcommand("pattern");  // the calibration room's
  register_cab_io_commands(app);
  ASSERT_NO_THROW(calibrate->get_subcommand("inputs"));
  ASSERT_NO_THROW(app.get_subcommand("cab-sim"));

  // A cab that sends half throttle to the port `calibrate inputs` listens on.
  const std::uint16_t port = [] {  // a free port: the system's pick for a socket closed again
    LinkTransport probe(parse_link_uri("udp:127.0.0.1:0"), TransportDef{}, {});
    return probe.local_port();
  }();
  std::atomic<bool> running{true};
  std::thread cab([&] {
    LinkTransport t(parse_link_uri("udp:127.0.0.1:" + std::to_string(port)), TransportDef{UdpRole::connect}, {});
    t.start();
    for (std::uint16_t seq = 0; running; ++seq) {
      t.send(encode_cabin({seq, 0, 5100, 0, 0, 1, 0}) + "\r\n");
      std::this_thread::sleep_for(10ms);
    }
  });
  std::ostringstream captured;
  auto* old = std::cout.rdbuf(captured.rdbuf());
  const std::vector<std::string> args = {"cabsim", "calibrate", "inputs", "--from", "udp:127.0.0.1:" + std::to_string(port),
                                         "--calibration", CABSIM_CALIBRATION_DIR "/cab_inputs.toml", "--duration", "0.4",
                                         "--rate", "20"};
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  try {
    app.parse(static_cast<int>(argv.size()), argv.data());
  } catch (...) {
    std::cout.rdbuf(old);
    running = false;
    cab.join();
    throw;
  }
  std::cout.rdbuf(old);
  running = false;
  cab.join();
  const std::string text = captured.str();
  // 5100 raw through the shipped 2 % dead zone: (0.51 - 0.02) / 0.98 = 0.5
  EXPECT_NE(text.find("5100"), std::string::npos) << text;
  EXPECT_NE(text.find("0.500"), std::string::npos) << text;
  EXPECT_NE(text.find("    ok"), std::string::npos) << text;
}
