// Every program's --version, and the exit codes README.md documents, on the real binaries.
#include <gtest/gtest.h>
#include <unistd.h>

#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "arena/version.h"
#include "arena_processes.h"

namespace arena::testing {
namespace {

struct Outcome {
  int status;
  std::string out;
};

class ProgramsTest : public ::testing::Test {
 protected:
  // runs a program of the build to completion: its exit status and stdout
  Outcome Run(const std::string& program, const std::vector<std::string>& args) {
    std::vector<std::string> argv = {std::string(ARENA_BIN_DIR) + "/" + program};
    argv.insert(argv.end(), args.begin(), args.end());
    launch::ChildProcess p(argv, (dir_.path() / (program + ".log")).string(), true);
    std::string out;
    char buffer[4096];
    for (ssize_t n; (n = ::read(p.stdout_fd(), buffer, sizeof buffer)) > 0;) out.append(buffer, size_t(n));
    return {p.Wait(120).value_or(-1), out};
  }
  std::string BadWorld() { return dir_.Write("bad.yaml", "map:\n  ascii: |\n    ###\n  resolution_m: -1\n").string(); }
  ScratchDir dir_;
};

TEST_F(ProgramsTest, EveryProgramPrintsTheProjectVersion) {
  std::vector<std::string> programs = {"arena-server", "arena-trial", "arena-controller"};
#ifdef ARENA_HAVE_BENCH
  programs.insert(programs.end(), {"arena-bench", "arena-net-bench", "arena-machine-probe"});
#endif
#ifdef ARENA_HAVE_RENDER
  programs.push_back("arena-demo");
#endif
  for (const std::string& program : programs) {
    const Outcome o = Run(program, {"--version"});
    EXPECT_EQ(o.status, 0) << program;
    EXPECT_EQ(o.out, program + " " + kVersion + "\n") << program;
  }
}

#ifdef ARENA_HAVE_BENCH
// bench/curve sets robot count and map size apart: 20 robots on the map of 500
TEST_F(ProgramsTest, TheBenchmarkPutsRobotsOnTheMapOfAnotherCount) {
  const Outcome o =
      Run("arena-bench", {"--robots", "20", "--map-robots", "500", "--scenarios", "physics", "--min-seconds", "0.01",
                          "--map", std::string(ARENA_SOURCE_DIR) + "/maps/easy.png"});
  ASSERT_EQ(o.status, 0) << o.out;
  const size_t row = o.out.find("\nphysics,");
  ASSERT_NE(row, std::string::npos) << o.out;
  const std::string line = o.out.substr(row + 1, o.out.find('\n', row + 1) - row - 1);
  EXPECT_EQ(line.substr(0, line.find(',', 8)), "physics,20") << line;
  EXPECT_EQ(line.substr(line.rfind(',')), ",500") << line;
  EXPECT_EQ(Run("arena-bench", {"--robots", "20", "--map-robots", "-1"}).status, 105) << "a negative map";
}

// bench/run's machine probe: a clock, the integer units, loads from memory slower than from the nearest
// cache, reads in order faster
TEST_F(ProgramsTest, TheMachineProbeTellsTheCacheFromMemory) {
  const Outcome o = Run("arena-machine-probe", {"--mib", "0.0625,256", "--min-seconds", "0.05"});
  ASSERT_EQ(o.status, 0) << o.out;
  std::map<std::string, double> value;  // by measure and working set
  std::istringstream rows(o.out);
  std::string row;
  std::getline(rows, row);
  EXPECT_EQ(row, "measure,working_set_mib,value");
  while (std::getline(rows, row)) {
    const size_t last = row.rfind(',');
    value[row.substr(0, last)] = std::stod(row.substr(last + 1));
  }
#if defined(__x86_64__) || defined(__aarch64__)
  ASSERT_EQ(value.count("clock_ghz,"), 1u) << o.out;
  EXPECT_GT(value["clock_ghz,"], 0.2) << o.out;
  EXPECT_LT(value["clock_ghz,"], 10) << o.out;
  // independent additions a cycle: 2 to 6 on today's cores, fewer with a sibling thread on the core
  // or when preempted between the two measures; none issues 16
  ASSERT_EQ(value.count("adds_per_cycle,"), 1u) << o.out;
  EXPECT_GT(value["adds_per_cycle,"], 0.25) << o.out;
  EXPECT_LT(value["adds_per_cycle,"], 16) << o.out;
#endif
  ASSERT_EQ(value.count("ns_per_load,0.0625") + value.count("ns_per_load,256") + value.count("read_gb_per_s,256"), 3u)
      << o.out;
  // 64 KiB stay in the first or second level; 256 MiB are beyond a core's last level (here 32 MiB)
  EXPECT_GT(value["ns_per_load,256"], 4 * value["ns_per_load,0.0625"]) << o.out;
  // read in order, the same 256 MiB come faster than a line per chased load
  EXPECT_GT(value["read_gb_per_s,256"], 4 * 64 / value["ns_per_load,256"]) << o.out;
  EXPECT_EQ(Run("arena-machine-probe", {"--mib", "0"}).status, 105) << "an empty working set";
}
#endif

TEST_F(ProgramsTest, ABadWorldFileExitsWithTwo) {
  EXPECT_EQ(Run("arena-server", {"--world", BadWorld(), "--port", "0"}).status, 2);
#ifdef ARENA_HAVE_RENDER
  EXPECT_EQ(Run("arena-demo", {"--world", BadWorld(), "--out", (dir_.path() / "demo").string()}).status, 2);
#endif
}

TEST_F(ProgramsTest, UsageErrorsExitWithCli11Codes) {
  EXPECT_EQ(Run("arena-server", {}).status, 106) << "--world is required";
  EXPECT_EQ(Run("arena-server", {"--world", BadWorld(), "--log-level", "loud"}).status, 105) << "not a level";
  EXPECT_EQ(Run("arena-controller", {"--server", "127.0.0.1:1", "--no-such-option"}).status, 109);
  EXPECT_EQ(Run("arena-trial", {"--custom", "two:cmd", "--out", (dir_.path() / "t").string()}).status, 2)
      << "a --custom that is not K:CMD";
}

TEST_F(ProgramsTest, AControllerWithNoServerExitsWithOne) {
  // port 1 on loopback: nothing listens there, the connection is refused
  EXPECT_EQ(Run("arena-controller", {"--server", "127.0.0.1:1"}).status, 1);
}

TEST_F(ProgramsTest, ATrialWithABadWorldFileExitsWithTwo) {
  EXPECT_EQ(Run("arena-trial", {"--world", BadWorld(), "--quiet", "--out", (dir_.path() / "t").string()}).status, 2);
}

TEST_F(ProgramsTest, ATrialWhoseServerCannotStartExitsWithOne) {
  // the world file loads, but 5,000 robots do not fit in its start zone: the server refuses to start
  const std::string world = std::string(ARENA_SOURCE_DIR) + "/maps/easy.yaml";
  EXPECT_EQ(Run("arena-trial", {"--world", world, "--robots", "5000", "--quiet", "--out", (dir_.path() / "t").string()})
                .status,
            1);
}

}  // namespace
}  // namespace arena::testing
