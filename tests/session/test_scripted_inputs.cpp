#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "sim/core/error.hpp"
#include "sim/session/scripted_inputs.hpp"

using namespace cabsim;
using namespace cabsim::session;

namespace {
std::filesystem::path write(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / ("cabsim_inputs_" + name + ".csv");
  std::ofstream(p) << text;
  return p;
}
std::string error_of(const std::string& text) {
  try {
    load_scripted_inputs(write("bad", text));
  } catch (const InputError& e) {
    return e.what();
  }
  return "<no error>";
}
const std::string kHeader = "t,steer,throttle,brake,clutch,gear,handbrake\n";
}  // namespace

TEST(ScriptedInputs, ValuesHoldUntilTheNextRow) {
  ScriptedInputs in(load_scripted_inputs(write("hold", kHeader + "0,0,0.5,0,0,1,0\n2.0,0.25,0,1,0,1,1\n")));
  EXPECT_EQ(in.sample(0.0).throttle, 0.5);
  EXPECT_EQ(in.sample(1.99).throttle, 0.5);
  const DriverInput later = in.sample(2.0);
  EXPECT_EQ(later.throttle, 0.0);
  EXPECT_EQ(later.brake, 1.0);
  EXPECT_EQ(later.steer, 0.25);
  EXPECT_TRUE(later.pressed(CabButton::handbrake));
  EXPECT_EQ(in.sample(100.0).brake, 1.0);
}

TEST(ScriptedInputs, BadRowsNameTheLineAndWhat) {
  EXPECT_NE(error_of("t,steer\n").find(":1:1: header"), std::string::npos);
  EXPECT_NE(error_of(kHeader + "0,0,0,0,0,1,0\n1,0,1.5,0,0,1,0\n").find(":3:5: throttle = 1.5 is out of range"), std::string::npos)
      << error_of(kHeader + "0,0,0,0,0,1,0\n1,0,1.5,0,0,1,0\n");
  EXPECT_NE(error_of(kHeader + "0,abc,0,0,0,1,0\n").find(":2:3: steer 'abc' is not a finite number"), std::string::npos)
      << error_of(kHeader + "0,abc,0,0,0,1,0\n");
  EXPECT_NE(error_of(kHeader + "1,0,0,0,0,1,0\n0.5,0,0,0,0,1,0\n").find(":3:1: t must not"), std::string::npos);
  EXPECT_NE(error_of(kHeader + "0,0,0,0,0,1\n").find(":2:1: row has 6 fields, the header 7"), std::string::npos);
  EXPECT_NE(error_of(kHeader + "0,0,0,0,0,1.5,0\n").find("gear"), std::string::npos);
  EXPECT_NE(error_of(kHeader + "0,0,0,0,0,1,nan\n").find("finite"), std::string::npos);
  EXPECT_NE(error_of(kHeader).find("no input rows"), std::string::npos);
}
