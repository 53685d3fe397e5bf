// Failures, a map event and the radio model in arena-trial runs with real controller processes:
// lockstep runs repeat exactly, and another seed gives another run.
#include <gtest/gtest.h>

#include "arena_processes.h"

namespace arena::testing {
namespace {

using nlohmann::json;

json Trial(const ScratchDir& dir, const std::string& name, int seed) {
  const fs::path out = dir.path() / name;
  launch::ChildProcess p({std::string(ARENA_BIN_DIR) + "/arena-trial",
                          "--out",
                          out.string(),
                          "--quiet",
                          "--world",
                          std::string(ARENA_SOURCE_DIR) + "/maps/easy.yaml",
                          "--controller",
                          "ant",
                          "--robots",
                          "6",
                          "--seed",
                          std::to_string(seed),
                          "--window",
                          "20",
                          "--time-limit",
                          "90",
                          "--failures",
                          "{mean_time_to_failure_s: 15, repair_after_s: 5}",
                          "--map-events",
                          "[{time_s: 10, min_m: [10, 10], max_m: [12, 12]}]",
                          "--radio",
                          "{loss: 0.4, latency_ticks: 2}"},
                         (dir.path() / (name + ".log")).string());
  EXPECT_EQ(p.Wait(300).value_or(-1), 0) << name;
  return ReadJson(out / "metrics.json");
}

TEST(DisruptionsTrial, LockstepRunsWithFailuresADoorAndARadioRepeatExactly) {
  ScratchDir dir;
  const json a = Trial(dir, "a", 5), b = Trial(dir, "b", 5), other = Trial(dir, "other", 6);
  EXPECT_GT(a["disruptions"]["failures"].get<int>(), 0);
  EXPECT_GT(a["disruptions"]["repairs"].get<int>(), 0);
  EXPECT_EQ(a["disruptions"]["map_events_applied"], 1);
  EXPECT_GT(a["radio"]["lost"].get<int>(), 0);
  EXPECT_GT(a["radio"]["delivered"].get<int>(), 0);
  EXPECT_EQ(a["broken_robots"], 0) << "failed robots' controllers kept answering";
  for (const char* key : {"state_hash", "ticks", "deliveries_total", "crumbs_received", "disruptions", "radio"})
    EXPECT_EQ(a[key], b[key]) << key;
  EXPECT_NE(a["state_hash"], other["state_hash"]);
}

}  // namespace
}  // namespace arena::testing
