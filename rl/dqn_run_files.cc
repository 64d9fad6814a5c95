#include "rl/dqn_run_files.h"

#include <algorithm>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/image_strip.h"
#include "core/status_macros.h"
#include "rl/evaluation.h"

namespace carnet::rl {

using Json = nlohmann::json;

std::string CurveCsv(const std::vector<Json>& rows) {
  std::string out = "agent_step,mean_reward";
  for (const std::string& n : RewardTermNames()) absl::StrAppend(&out, ",", n);
  absl::StrAppend(&out, ",mean_length,mean_route_completion\n");
  for (const Json& r : rows) {
    absl::StrAppend(&out, r.at("agent_step").get<int64_t>(), ",", absl::StrFormat("%.6f", r.at("mean_reward").get<double>()));
    for (const std::string& n : RewardTermNames()) {
      absl::StrAppend(&out, ",", absl::StrFormat("%.6f", r.at("mean_terms").at(n).get<double>()));
    }
    absl::StrAppend(&out, ",", absl::StrFormat("%.3f", r.at("mean_length").get<double>()), ",",
                    absl::StrFormat("%.6f", r.at("mean_route_completion").get<double>()), "\n");
  }
  return out;
}

std::string EpisodesCsv(const std::vector<Json>& rows) {
  std::string out = "episode,end_step,reward,length,done_reason\n";
  for (const Json& r : rows) {
    absl::StrAppend(&out, r.at("episode").get<int64_t>(), ",", r.at("end_step").get<int64_t>(), ",",
                    absl::StrFormat("%.6f", r.at("reward").get<double>()), ",", r.at("length").get<int64_t>(), ",",
                    r.at("done_reason").get<std::string>(), "\n");
  }
  return out;
}

std::vector<Json> MetricsRows(const std::vector<Json>& curve, double lr) {
  std::vector<Json> rows;
  for (const Json& e : curve) {
    Json row = {{"stage", "dqn"},
                {"epoch", e.at("agent_step")},
                {"train_loss", nullptr},
                {"val_loss", nullptr},
                {"val_metric", e.at("mean_reward")},
                {"lr", lr},
                {"epoch_seconds", nullptr},
                {"mean_length", e.at("mean_length")},
                {"mean_route_completion", e.at("mean_route_completion")}};
    for (const auto& term : e.at("mean_terms").items()) row["reward_" + term.key()] = term.value();
    rows.push_back(row);
  }
  return rows;
}

absl::StatusOr<std::string> StripPng(const std::vector<std::vector<uint8_t>>& frames, int width, int height,
                                     int count) {
  if (frames.empty()) return absl::InvalidArgumentError("eval strip: no frames");
  count = std::max(1, std::min<int>(count, static_cast<int>(frames.size())));
  StripRow row;
  for (int i = 0; i < count; ++i) {
    const size_t index = count == 1 ? 0 : i * (frames.size() - 1) / (count - 1);
    row.images.push_back(cv::Mat(height, width, CV_8UC1, const_cast<uint8_t*>(frames[index].data())));
    row.captions.push_back(absl::StrCat("t=", index));
  }
  StripStyle style;
  style.color = true;  // the captions are yellow
  ASSIGN_OR_RETURN(const cv::Mat strip, ComposeStrip({row}, style));
  std::vector<uint8_t> png;
  if (!cv::imencode(".png", strip, png)) return absl::InternalError("eval strip: PNG encoding failed");
  return std::string(png.begin(), png.end());
}

}  // namespace carnet::rl
