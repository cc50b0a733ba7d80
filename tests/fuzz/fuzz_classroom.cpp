// The classroom's samples as a cab's recording keeps them (the arrivals' JSON bodies, read back
// in a replay) and as the checks see them before anything uses them: a malformed body is a JSON
// error the replay reports and skips; a well-formed one is checked field by field. Nothing else
// may happen: no crash, no other exception, no sanitizer finding.
#include <nlohmann/json.hpp>

#include "classroom/samples.hpp"
#include "fuzz_support.hpp"
#include "sim/core/json_number.hpp"

using namespace cabsim;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text = fuzz::text_of(data, size);
  nlohmann::json body;
  try {
    body = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception&) {
    return 0;
  }
  try {
    if (!body.is_object()) return 0;
    for (const auto& j : body.value("states", nlohmann::json::array())) {
      const classroom::EntityState s = classroom::entity_state_from_json(j);
      (void)classroom::check(s);
      (void)classroom::to_json(s).dump();
    }
    for (const auto& n : body.value("new", nlohmann::json::array())) (void)classroom::check_cab_id(n.at("id").get<std::string>());
    if (body.contains("command")) {
      const auto& c = body["command"];
      (void)classroom::check(classroom::Command{c.at("target").get<std::string>(), json_integer<std::uint32_t>(c.at("version")),
                                                json_integer<std::uint64_t>(c.at("number")), c.at("action").get<std::string>()});
    }
  } catch (const nlohmann::json::exception&) {
  }
  return 0;
}
