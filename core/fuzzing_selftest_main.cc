// A reader with one planted bug, for core/fuzzing_selftest.sh: the driver
// must find it from a seed that does not trigger it, and keep the input.
#include <cstdlib>
#include <stdexcept>
#include <thread>

#include "absl/flags/flag.h"
#include "core/fuzzing.h"

ABSL_FLAG(std::string, bug, "crash", "crash | throw | hang | empty: what the planted bug does");

int main(int argc, char** argv) {
  carnet::fuzz::Target target;
  target.name = "selftest";
  target.text_members = {"spec.json"};
  target.dictionary = {"\"bug\""};
  target.seeds = [](const std::string&) -> absl::StatusOr<std::vector<carnet::fuzz::Bundle>> {
    return std::vector<carnet::fuzz::Bundle>{{{"spec.json", "{\"name\": \"town\", \"size\": 64}"}}};
  };
  target.run = [](const carnet::fuzz::Bundle& input, const std::string&) -> absl::Status {
    const std::string& text = input.count("spec.json") ? input.at("spec.json") : std::string();
    if (text.find("\"bug\"") == std::string::npos) {
      return text.size() < 10 ? absl::InvalidArgumentError("too short") : absl::OkStatus();
    }
    const std::string bug = absl::GetFlag(FLAGS_bug);
    if (bug == "throw") throw std::runtime_error("planted");
    if (bug == "hang") std::this_thread::sleep_for(std::chrono::seconds(30));
    if (bug == "empty") return absl::InvalidArgumentError("");
    std::abort();
  };
  return carnet::fuzz::FuzzMain(argc, argv, target);
}
