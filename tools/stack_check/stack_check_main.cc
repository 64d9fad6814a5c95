// bazel run //tools/stack_check -- [--out=PATH] [--size=N]
// Renders a MuJoCo scene headless, filters it with LibTorch, writes a PNG
// with OpenCV, and prints one JSON line. Exit 1 on any failure.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "core/flag_checks.h"
#include "core/torch_runtime.h"
#include "tools/stack_check/stack_check.h"

ABSL_FLAG(std::string, out, "", "PNG to write (default: reports/stack_check.png in the workspace)");
ABSL_FLAG(int, size, 256, "image side in pixels");

int main(int argc, char** argv) {
  absl::ParseCommandLine(argc, argv);
  carnet::ExitOnFlagErrors("stack_check", {carnet::FlagInRange("size", absl::GetFlag(FLAGS_size), 16, 4096)});
  std::string out = absl::GetFlag(FLAGS_out);
  const char* workspace = std::getenv("BUILD_WORKSPACE_DIRECTORY");
  if (out.empty()) out = std::string(workspace ? workspace : ".") + "/reports/stack_check.png";
  else if (out[0] != '/' && workspace) out = std::string(workspace) + "/" + out;
  carnet::SetTorchThreads(2);
  auto result = carnet::RunStackCheck(out, absl::GetFlag(FLAGS_size));
  if (!result.ok()) {
    std::fprintf(stderr, "stack_check: %s\n", std::string(result.status().message()).c_str());
    return 1;
  }
  std::printf(
      "{\"ok\": true, \"libtorch\": \"%s\", \"mujoco\": %d, \"size\": %d, \"render_mean\": %.2f, "
      "\"render_stddev\": %.2f, \"edge_mean\": %.4f, \"png\": \"%s\"}\n",
      carnet::TorchVersion().c_str(), result->mujoco_version, result->width, result->render_mean,
      result->render_stddev, result->edge_mean, result->png_path.c_str());
  return 0;
}
