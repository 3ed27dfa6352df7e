// The command-line tools, run as a user runs them: valve-eval's frames of a lock-step trial, and
// valve-vision on those frames, which must judge each one as the daemon's own camera pipeline did.
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "run_command.hpp"

namespace {

const std::string kBin = std::string(VALVED_BINARY_DIR) + "/bin/";
const std::string kScene = std::string(VALVED_SOURCE_DIR) + "/etc/scenes/paper.yaml";
// Named, so the tests run from any directory (the tools' default is ./etc/valved.yaml).
const std::string kConfig = " --config " + std::string(VALVED_SOURCE_DIR) + "/etc/valved.yaml";

}  // namespace

TEST(ValveVision, JudgesTheHeadFramesOfATrialAsTheDaemonDid) {
  // Trial 51 of seed 1: a lower valve whose lit LEDs the head camera sees small, near the image's
  // edge, with hand-fitted LED placement errors (the head's own square tolerance applies).
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(VALVED_BINARY_DIR) / "tools_test_frames";
  fs::remove_all(dir);
  const auto eval =
      testing_support::run_command(kBin + "valve-eval" + kConfig + " --scene " + kScene +
                                   " --trials 1 --first-trial 51 --seed 1 --max-sim-s 3 --out " +
                                   (dir / "out").string() + " --frames " + (dir / "f").string());
  ASSERT_NE(eval.exit_code, 2) << eval.output;
  std::vector<fs::path> head;
  for (const auto& e : fs::directory_iterator(dir / "f")) {
    if (e.path().filename().string().find("_c0_") != std::string::npos) head.push_back(e.path());
  }
  ASSERT_GE(head.size(), 2u);
  int found = 0;
  for (const fs::path& p : head) {
    const bool daemon_found = p.filename().string().find("_found") != std::string::npos;
    const auto r =
        testing_support::run_command(kBin + "valve-vision detect" + kConfig + " --camera head " + p.string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const bool tool_found = r.output.find("\"found\": true") != std::string::npos;
    EXPECT_EQ(tool_found, daemon_found) << p << ": " << r.output;
    found += tool_found ? 1 : 0;
  }
  EXPECT_GE(found, 1);
}

TEST(ValveVision, AnUnreadableImageIsAClearErrorAndExitTwo) {
  const auto r = testing_support::run_command(kBin + "valve-vision detect" + kConfig + " --camera head " +
                                              std::string(VALVED_SOURCE_DIR) + "/README.md");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("cannot read the image"), std::string::npos) << r.output;
}

TEST(ValveEval, BadArgumentsAreAClearErrorAndExitTwo) {
  const auto no_out = testing_support::run_command(kBin + "valve-eval" + kConfig + " --scene " + kScene +
                                                   " --trials 1 --seed 1");
  EXPECT_EQ(no_out.exit_code, 2);
  EXPECT_NE(no_out.output.find("--out"), std::string::npos) << no_out.output;
  const auto bad_targets =
      testing_support::run_command(kBin + "valve-eval" + kConfig + " --scene " + kScene +
                                   " --trials 1 --seed 1 --out /nonexistent --targets some");
  EXPECT_EQ(bad_targets.exit_code, 2);
  EXPECT_NE(bad_targets.output.find("--targets"), std::string::npos) << bad_targets.output;
}

TEST(ValveEval, AFamilyRunDrawsEachTrialAndReportsByCondition) {
  namespace fs = std::filesystem;
  const fs::path out = fs::path(VALVED_BINARY_DIR) / "tools_test_family";
  fs::remove_all(out);
  const std::string family = std::string(VALVED_SOURCE_DIR) + "/etc/scenes/families/plant.yaml";
  const auto r =
      testing_support::run_command(kBin + "valve-eval" + kConfig + " --family " + family +
                                   " --trials 2 --seed 7 --max-sim-s 2 --jobs 2 --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream summary(out / "summary.json");
  const std::string s((std::istreambuf_iterator<char>(summary)), std::istreambuf_iterator<char>());
  for (const char* key :
       {"\"family\": \"", "\"excluded_unreachable\": ", "\"excluded_unseen\": ", "\"trials\": 2"}) {
    EXPECT_NE(s.find(key), std::string::npos) << key << " in " << s;
  }
  std::ifstream csv(out / "by_condition.csv");
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header, "condition,bin,lo,hi,trials,successes,success_rate");
  std::map<std::string, long> trials_by_condition;
  while (std::getline(csv, line)) {
    const std::string condition = line.substr(0, line.find(','));
    // trials is the fifth field
    std::size_t at = 0;
    for (int i = 0; i < 4; ++i) at = line.find(',', at) + 1;
    trials_by_condition[condition] += std::stol(line.substr(at, line.find(',', at) - at));
  }
  for (const char* c : {"azimuth_deg", "height_m", "tilt_deg", "led_colour", "haze", "placement_error_mm"}) {
    EXPECT_EQ(trials_by_condition[c], 2) << c << ": every trial in one bin of each condition";
  }
  EXPECT_TRUE(fs::exists(out / "by_condition.png"));
}
