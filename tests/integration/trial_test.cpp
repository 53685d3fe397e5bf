// arena-trial end to end: a real server and real controller processes.
#include <gtest/gtest.h>
#include <signal.h>

#include <set>

#include "arena_processes.h"

namespace arena::testing {
namespace {

using nlohmann::json;

class TrialTest : public ::testing::Test {
 protected:
  // runs arena-trial to completion; its exit status
  int Trial(const std::vector<std::string>& args, const fs::path& out) {
    std::vector<std::string> argv = {std::string(ARENA_BIN_DIR) + "/arena-trial", "--out", out.string(), "--quiet"};
    argv.insert(argv.end(), args.begin(), args.end());
    launch::ChildProcess p(argv, (dir_.path() / "trial.log").string());
    return p.Wait(300).value_or(-1);
  }
  std::string Maps(const std::string& name) { return std::string(ARENA_SOURCE_DIR) + "/maps/" + name + ".yaml"; }
  ScratchDir dir_;
};

TEST_F(TrialTest, AShortTrialWritesMetricsAndAPicture) {
  const fs::path out = dir_.path() / "directed";
  ASSERT_EQ(Trial({"--world", Maps("easy"), "--controller", "directed", "--robots", "3", "--seed", "2", "--window",
                   "20", "--video"},
                  out),
            0);
  const json m = ReadJson(out / "metrics.json");
  EXPECT_EQ(m["controller"], "directed");
  EXPECT_EQ(m["robots"], 3);
  EXPECT_EQ(m["seed"], 2);
  EXPECT_EQ(m["mode"], "lockstep");
  EXPECT_EQ(m["end_reason"], "goal_window");
  ASSERT_TRUE(m["time_to_first_goal_s"].is_number());
  EXPECT_LT(m["time_to_first_goal_s"].get<double>(), 40.0) << "Directed heads straight for the goal";
  EXPECT_NEAR(m["simulated_s"].get<double>(), m["time_to_first_goal_s"].get<double>() + 20.0, 0.11);
  EXPECT_GE(m["deliveries"].get<int>(), 0);
  EXPECT_EQ(m["per_robot"].size(), 3u);
  EXPECT_EQ(m["broken_robots"], 0);
  for (const auto& r : m["per_robot"]) {
    EXPECT_EQ(r["controller"], "directed");
    EXPECT_GT(r["report"]["ticks"].get<double>(), 100);
  }
  EXPECT_TRUE(m.contains("random_walk_fraction"));
#ifdef ARENA_HAVE_RENDER
  EXPECT_GT(fs::file_size(out / "final.png"), 1000u);
  EXPECT_GT(fs::file_size(out / "run.avi"), 10000u) << "the server's --video";
#endif
}

TEST_F(TrialTest, LockstepAntTrialsRepeatExactlyWithCrumbsCrossingUdp) {
  std::vector<json> runs;
  for (int i = 0; i < 2; ++i) {
    const fs::path out = dir_.path() / ("ant" + std::to_string(i));
    ASSERT_EQ(
        Trial({"--world", Maps("easy"), "--controller", "ant", "--robots", "6", "--seed", "5", "--window", "30"}, out),
        0);
    runs.push_back(ReadJson(out / "metrics.json"));
  }
  EXPECT_GT(runs[0]["crumb_channel"]["datagrams_heard"].get<int>(), 0) << "crumbs went over UDP";
  EXPECT_GT(runs[0]["crumbs_received"].get<double>(), 0);
  for (const char* key : {"state_hash", "ticks", "deliveries", "deliveries_total", "time_to_first_goal_s",
                          "crumbs_received", "crumbs_sent", "random_walk_fraction"})
    EXPECT_EQ(runs[0][key], runs[1][key]) << key;
  // a different seed is a different run
  const fs::path other = dir_.path() / "ant-other";
  ASSERT_EQ(
      Trial({"--world", Maps("easy"), "--controller", "ant", "--robots", "6", "--seed", "6", "--window", "30"}, other),
      0);
  EXPECT_NE(ReadJson(other / "metrics.json")["state_hash"], runs[0]["state_hash"]);
}

// lockstep is exact, so how the controllers are housed, how their lines travel and how many
// threads sense change nothing: K robots' controllers in one process over one Unix-domain
// connection, one process per robot over shared memory, and the sensors read on 2 threads, give
// the run of one TCP process per robot on one thread
TEST_F(TrialTest, PackedControllersAndSensingThreadsRepeatTheOneProcessPerRobotRun) {
  const std::vector<std::string> ant = {"--world", Maps("easy"), "--controller", "ant", "--robots", "6",
                                        "--seed",  "5",          "--window",     "30"};
  auto run = [&](const std::string& name, std::vector<std::string> extra) {
    extra.insert(extra.begin(), ant.begin(), ant.end());
    const fs::path out = dir_.path() / name;
    EXPECT_EQ(Trial(extra, out), 0) << name;
    return ReadJson(out / "metrics.json");
  };
  const json alone = run("alone", {"--transport", "tcp", "--threads", "1"});
  const json packed = run("packed", {"--robots-per-process", "4", "--threads", "2"});
  const json shared = run("shared", {"--transport", "shm"});
  EXPECT_EQ(alone["commands"].size(), 6u);
  EXPECT_EQ(packed["commands"].size(), 2u) << "6 robots, 4 to a process";
  EXPECT_GT(alone["crumbs_received"].get<double>(), 0) << "crumbs crossed between processes";
  for (const char* key : {"state_hash", "ticks", "deliveries", "deliveries_total", "time_to_first_goal_s",
                          "crumbs_received", "crumbs_sent", "random_walk_fraction"}) {
    EXPECT_EQ(packed[key], alone[key]) << key;
    EXPECT_EQ(shared[key], alone[key]) << key;
  }
}

// protocol/PROTOCOL.md section 8: the metrics fields that may differ between two lockstep runs
// of the same seed (clocks, the run id, the machine's ports and paths, what UDP and the session
// queues did); every other field of metrics.json is the same
const std::regex kVaryingMetrics(
    R"(^/(run|wall_s|real_time_factor|trial_wall_s|tick_work_ms/.*|tick_lateness_ms/.*|commands/.*|problems/.*|)"
    R"(sessions/.*|crumb_channel/(datagrams_heard|fetches|malformed_dropped|foreign_run_dropped)|)"
    R"(per_robot/[0-9]+/report/datagrams_fetched)$)");

TEST_F(TrialTest, SameSeedLockstepRunsAgreeOnEveryDeterministicMetric) {
  std::vector<json> runs;
  for (int i = 0; i < 2; ++i) {
    const fs::path out = dir_.path() / ("same-seed-" + std::to_string(i));
    ASSERT_EQ(
        Trial({"--world", Maps("easy"), "--controller", "ant", "--robots", "5", "--seed", "11", "--window", "20"}, out),
        0);
    runs.push_back(ReadJson(out / "metrics.json").flatten());
  }
  size_t compared = 0;
  std::set<std::string> keys;
  for (const auto& run : runs)
    for (const auto& [key, value] : run.items()) keys.insert(key);
  for (const auto& key : keys) {
    if (std::regex_match(key, kVaryingMetrics)) continue;
    ++compared;
    EXPECT_EQ(runs[0].value(key, json()), runs[1].value(key, json())) << key;
  }
  EXPECT_GT(compared, 100u) << "the per-robot fields and reports are compared too";
  for (const char* key : {"/state_hash", "/per_robot/0/report/crumbs_received", "/crumb_channel/datagrams_stored"})
    EXPECT_TRUE(keys.count(key)) << key;
}

TEST_F(TrialTest, BadArgumentsFailWithAMessage) {
  EXPECT_NE(Trial({"--world", "/no/such/world.yaml"}, dir_.path() / "x"), 0);
  EXPECT_NE(Trial({"--world", Maps("easy"), "--robots", "2", "--custom", "3:true"}, dir_.path() / "y"), 0);
  std::ifstream log(dir_.path() / "trial.log");
  const std::string text((std::istreambuf_iterator<char>(log)), {});
  EXPECT_NE(text.find("--custom asks for 3 robots of 2"), std::string::npos) << text;
}

TEST_F(TrialTest, AFailingControllerMakesTheTrialFailButKeepsTheMetrics) {
  const fs::path out = dir_.path() / "failing";
  EXPECT_NE(Trial({"--world", Maps("easy"), "--controller", "directed", "--robots", "2", "--window", "5",
                   "--time-limit", "30", "--custom", "1:/bin/sh -c 'exit 3'"},
                  out),
            0);
  const json m = ReadJson(out / "metrics.json");
  EXPECT_EQ(m["controller_failures"], 1);
  EXPECT_EQ(m["robots_claimed"], 1);
}

void ExpectNoProcessLeft(const fs::path& out) {
  // children die with the launcher (PR_SET_PDEATHSIG) or are ended by it
  for (int i = 0; i < 50 && !ProcessesMentioning(out.string()).empty(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_TRUE(ProcessesMentioning(out.string()).empty());
}

TEST_F(TrialTest, KillingTheLauncherLeavesNoProcessBehind) {
  for (int signo : {SIGKILL, SIGTERM, SIGINT}) {
    const fs::path out = dir_.path() / ("killed-" + std::to_string(signo));
    // realtime, so the trial is still running when the signal comes
    launch::ChildProcess trial(
        {std::string(ARENA_BIN_DIR) + "/arena-trial", "--out", out.string(), "--quiet", "--world", Maps("easy"),
         "--controller", "ant", "--robots", "4", "--mode", "realtime", "--time-limit", "600"},
        (dir_.path() / "killed.log").string());
    // arena-trial, its watchdog (a fork of it) and the server mention the out directory
    for (int i = 0; i < 100 && ProcessesMentioning(out.string()).size() < 3; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    ASSERT_GE(ProcessesMentioning(out.string()).size(), 3u) << "the server and controllers run";
    ::kill(trial.pid(), signo);
    const auto status = trial.Wait(20);
    ASSERT_TRUE(status);
    EXPECT_NE(*status, 0);
    ExpectNoProcessLeft(out);
    if (signo != SIGKILL) {
      EXPECT_TRUE(fs::exists(out / "metrics.json")) << "an interrupted trial still writes metrics";
    }
  }
}

// the easy map with two robots placed inside the goal zone and a noise of its own
std::string GoalStartWorld() {
  return "map:\n  image: " + std::string(ARENA_SOURCE_DIR) +
         "/maps/easy.png\n  resolution_m: 0.1001\n"
         "zones:\n  - {name: home, min_m: [0.0, 0.0], max_m: [5.0, 5.0]}\n"
         "  - {name: goal, min_m: [28.33, 28.33], max_m: [33.33, 33.33]}\n"
         "robots:\n  poses: [[30.5, 30.5, 0.785], [31.5, 30.0, 0.785]]\n  max_speed_mps: 4.0\n"
         "noise:\n  position_variance_m2: 0.25\n";
}

TEST_F(TrialTest, TheWorldFilesCountPosesAndNoiseReachTheTrial) {
  const fs::path world = dir_.path() / "goal_start.yaml";
  std::ofstream(world) << GoalStartWorld();
  const fs::path out = dir_.path() / "poses";
  ASSERT_EQ(Trial({"--world", world.string(), "--controller", "directed", "--window", "5"}, out), 0);
  const json m = ReadJson(out / "metrics.json");
  EXPECT_EQ(m["robots"], 2) << "the count of the world's poses";
  EXPECT_EQ(m["noise"]["position_variance_m2"], 0.25);
  EXPECT_EQ(m["noise_variance"], 0.25) << "the label says what ran";
  EXPECT_EQ(m["team"], "directed x2");
  ASSERT_TRUE(m["time_to_first_goal_s"].is_number());
  EXPECT_LE(m["time_to_first_goal_s"].get<double>(), 0.2) << "the robots start in the goal zone";
  // --robots and --noise-variance override the world file: random poses in the home zone
  const fs::path overridden = dir_.path() / "overridden";
  ASSERT_EQ(Trial({"--world", world.string(), "--controller", "directed", "--window", "5", "--robots", "3",
                   "--noise-variance", "0"},
                  overridden),
            0);
  const json o = ReadJson(overridden / "metrics.json");
  EXPECT_EQ(o["robots"], 3);
  EXPECT_EQ(o["noise"]["position_variance_m2"], 0.0);
  ASSERT_TRUE(o["time_to_first_goal_s"].is_number());
  EXPECT_GT(o["time_to_first_goal_s"].get<double>(), 3.0) << "from the home zone, 30 m away";
}

TEST_F(TrialTest, ACustomControllerThatNeverJoinsIsABrokenRobot) {
  // the custom controller exits 0 at once without joining; its robot never moves
  const fs::path out = dir_.path() / "never-joined";
  EXPECT_EQ(Trial({"--world", Maps("easy"), "--controller", "directed", "--robots", "3", "--window", "5",
                   "--time-limit", "30", "--start-timeout", "2", "--custom", "1:true"},
                  out),
            0);
  const json m = ReadJson(out / "metrics.json");
  EXPECT_EQ(m["team"], "directed x2 + custom x1");
  EXPECT_EQ(m["controller"], "directed");
  EXPECT_EQ(m["robots_claimed"], 2);
  EXPECT_EQ(m["broken_robots"], 1);
  EXPECT_EQ(m["unclaimed_robots"], json::array({0})) << "the built-in controllers claim their own indices, 1 and 2";
  const json& r = m["per_robot"][0];
  EXPECT_TRUE(r["broken"].get<bool>());
  EXPECT_EQ(r["broken_reason"], "unclaimed");
  EXPECT_EQ(r["broken_tick"], 0);
  std::ifstream log(dir_.path() / "trial.log");
  const std::string text((std::istreambuf_iterator<char>(log)), {});
  EXPECT_NE(text.find("1 robot(s) never claimed ([0])"), std::string::npos) << text;
}

TEST_F(TrialTest, KillingTheLauncherEndsWhatACustomCommandStarted) {
  // the custom command starts a helper of its own, then becomes a controller
  const std::string seconds = std::to_string(7000 + ::getpid() % 1000) + ".5";
  const std::string helper = std::string("sleep") + '\0' + seconds;  // its /proc cmdline
  const std::string custom = "1:sleep " + seconds + " & exec " + std::string(ARENA_BIN_DIR) +
                             "/arena-controller --type directed --server {server} --robot {robot}";
  for (int signo : {SIGKILL, SIGTERM}) {
    const fs::path out = dir_.path() / ("custom-killed-" + std::to_string(signo));
    launch::ChildProcess trial(
        {std::string(ARENA_BIN_DIR) + "/arena-trial", "--out", out.string(), "--quiet", "--world", Maps("easy"),
         "--controller", "directed", "--robots", "2", "--mode", "realtime", "--time-limit", "600", "--custom", custom},
        (dir_.path() / "custom-killed.log").string());
    for (int i = 0; i < 100 && ProcessesMentioning(helper).empty(); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    ASSERT_EQ(ProcessesMentioning(helper).size(), 1u) << "the custom command's helper runs";
    ::kill(trial.pid(), signo);
    ASSERT_TRUE(trial.Wait(20));
    for (int i = 0; i < 50 && !ProcessesMentioning(helper).empty(); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    EXPECT_TRUE(ProcessesMentioning(helper).empty()) << "signal " << signo;
    ExpectNoProcessLeft(out);
    for (int pid : ProcessesMentioning(helper)) ::kill(pid, SIGKILL);
  }
}

}  // namespace
}  // namespace arena::testing
