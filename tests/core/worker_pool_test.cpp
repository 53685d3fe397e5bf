#include "arena/core/worker_pool.h"

#include <gtest/gtest.h>

#include <chrono>
#include <ctime>
#include <stdexcept>
#include <thread>
#include <vector>

namespace arena {
namespace {

double ProcessCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

TEST(WorkerPool, EveryPartRunsOnceAJobHoweverFarApartTheJobsAre) {
  WorkerPool pool(3);
  ASSERT_EQ(pool.threads(), 3);
  // jobs back to back, a little apart, and after the workers went to sleep
  const std::vector<std::chrono::microseconds> gaps{std::chrono::microseconds(0), std::chrono::microseconds(20),
                                                    std::chrono::microseconds(3000)};
  const int jobs = 600;
  std::vector<std::vector<int>> runs(jobs, std::vector<int>(3, 0));
  for (int job = 0; job < jobs; ++job) {
    std::this_thread::sleep_for(gaps[job % gaps.size()]);
    pool.Run([&](int part) { ++runs[job][part]; });
    // Run returns once every part of its job has run, each exactly once
    for (int part = 0; part < 3; ++part) ASSERT_EQ(runs[job][part], 1) << "job " << job << " part " << part;
  }
}

TEST(WorkerPool, AWorkersExceptionReachesTheCallerAndThePoolGoesOn) {
  WorkerPool pool(2);
  EXPECT_THROW(pool.Run([](int part) {
    if (part == 1) throw std::runtime_error("part 1");
  }),
               std::runtime_error);
  int ran = 0;
  pool.Run([&](int part) {
    if (part == 1) ++ran;
  });
  EXPECT_EQ(ran, 1);
}

TEST(WorkerPool, IdleWorkersSleepInsteadOfHoldingTheCores) {
  WorkerPool pool(3);
  pool.Run([](int) {});
  // two workers polling for the next job through the whole wait would use about 2 x 0.3 s of CPU;
  // they sleep on a futex (on this machine's virtual cores, polling slows the other core's work)
  const double before = ProcessCpuSeconds();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const double used = ProcessCpuSeconds() - before;
  EXPECT_LT(used, 0.03) << "CPU seconds the idle pool used in 0.3 s";
}

}  // namespace
}  // namespace arena
