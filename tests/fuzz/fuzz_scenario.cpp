// Fuzz entry function: the scenario parser (sbmpc::io::parse_scenario, the whole
// text entry point: JSON syntax, structure, model parameters, obstacles, world
// building and sbmpc::validate). Every input must either parse or be rejected
// with a ScenarioError naming the field; any other exception, a crash, a hang or
// a huge allocation is a bug. A scenario that parses must round-trip:
// parse_scenario(scenario_to_json(s)) succeeds and serializes to the same text.
#include <cstddef>
#include <cstdint>
#include <sbmpc/io/scenario.hpp>
#include <string>
#include <string_view>

#include "fuzz_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace io = sbmpc::io;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  std::string once;
  try {
    once = io::scenario_to_json(io::parse_scenario(text));
  } catch (const io::ScenarioError& e) {
    sbmpc::fuzz::check_message(e.what());
    return 0;
  }
  try {
    const std::string twice = io::scenario_to_json(io::parse_scenario(once));
    if (twice != once) sbmpc::fuzz::property_failed("scenario round trip changed the text", once + "\n" + twice);
  } catch (const io::ScenarioError& e) {
    sbmpc::fuzz::property_failed("a written scenario is rejected", std::string(e.what()) + "\n" + once);
  }
  return 0;
}
