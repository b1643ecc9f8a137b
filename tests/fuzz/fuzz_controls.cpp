// Fuzz entry function: the control-sequence reader of `sbmpc simulate --controls`
// (sbmpc::io::parse_controls, for the input sizes of the shipped models) and the
// result reader it accepts files from (sbmpc::io::parse_result). Every input must
// be read or rejected with a ScenarioError naming the field; a result that reads
// must round-trip through result_to_json() to the same text.
#include <cstddef>
#include <cstdint>
#include <sbmpc/io/result.hpp>
#include <string>
#include <string_view>

#include "fuzz_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace io = sbmpc::io;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  // The input size of one shipped model, chosen by the input's length (kinematic2d; both NPS
  // AUV II models; kinematic3d), so each input is parsed once as controls.
  constexpr int input_dims[] = {2, 5, 6};
  const int input_dim = input_dims[size % 3];
  try {
    const io::ControlSequence cs = io::parse_controls(text, input_dim);
    for (const auto& c : cs.controls)
      if (c.input.size() != input_dim) sbmpc::fuzz::property_failed("parse_controls: wrong input size");
  } catch (const io::ScenarioError& e) {
    sbmpc::fuzz::check_message(e.what());
  }
  std::string once;
  try {
    once = io::result_to_json(io::parse_result(text));
  } catch (const io::ScenarioError& e) {
    sbmpc::fuzz::check_message(e.what());
    return 0;
  }
  try {
    const std::string twice = io::result_to_json(io::parse_result(once));
    if (twice != once) sbmpc::fuzz::property_failed("result round trip changed the text", once + "\n" + twice);
  } catch (const io::ScenarioError& e) {
    sbmpc::fuzz::property_failed("a written result is rejected", std::string(e.what()) + "\n" + once);
  }
  return 0;
}
