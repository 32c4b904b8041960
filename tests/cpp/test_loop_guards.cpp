// One thread at a time and no re-entrant stepping: a loop refuses a second thread and a hook
// that steps it (LoopBusyError) and goes on afterwards; the interrupt check stops a step
// between two ticks. Short hovers.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "paper_missions.hpp"
#include "spidar_robot.hpp"

namespace spidar {
namespace {

using testing::kUrdf;

using namespace test;

class LoopGuardTest : public ::testing::Test {
 protected:
  LoopGuardTest() { sc.duration = 1.0; }
  RobotModel model = RobotModel::from_urdf_file(kUrdf);
  Scenario sc;
};

TEST_F(LoopGuardTest, AHookThatStepsItsOwnLoopIsRefusedAndTheLoopGoesOn) {
  ClosedLoop* self = nullptr;
  std::string refused;
  int calls = 0;
  ClosedLoop loop(model, sc, hover_mission(), [&](ControlTick&) {
    ++calls;
    if (calls != 3) return;
    // Reads and the between-steps setters are allowed; stepping, resetting, draining are not.
    EXPECT_GE(self->time(), 0.0);
    self->set_cog_target(self->cog_target());
    for (auto call : {+[](ClosedLoop& l) { l.step(1); }, +[](ClosedLoop& l) { l.run(); },
                      +[](ClosedLoop& l) { l.reset(); }, +[](ClosedLoop& l) { l.take_log(); },
                      +[](ClosedLoop& l) { l.set_hook({}); }}) {
      try {
        call(*self);
        ADD_FAILURE() << "a re-entrant call was not refused";
      } catch (const LoopBusyError& e) {
        refused = e.what();
      }
    }
  });
  self = &loop;
  EXPECT_EQ(loop.step(5), 5);
  EXPECT_NE(refused.find("re-entrant"), std::string::npos) << refused;
  EXPECT_EQ(loop.ticks(), 5);  // the refused calls did not tick
  loop.run();                  // the loop steps on and its log has one row per tick
  EXPECT_EQ(loop.ticks(), 100);
  const ClosedLoopLog log = loop.log();
  for (int k = 1; k < log.time.size(); ++k) ASSERT_GT(log.time[k], log.time[k - 1]);
}

TEST_F(LoopGuardTest, ASecondThreadIsRefusedWhileTheFirstSteps) {
  std::atomic<bool> inside{false}, release{false};
  ClosedLoop loop(model, sc, hover_mission(), [&](ControlTick& tick) {
    if (tick.time < 0.1 || tick.time > 0.105) return;
    inside = true;
    while (!release) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  });
  std::thread first([&] { loop.run(); });
  while (!inside) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  EXPECT_THROW(loop.step(1), LoopBusyError);
  EXPECT_THROW(loop.reset(), LoopBusyError);
  EXPECT_THROW(loop.take_log(), LoopBusyError);
  EXPECT_THROW(loop.set_gains(loop.scenario().gains), LoopBusyError);
  try {
    loop.step(1);
  } catch (const LoopBusyError& e) {
    EXPECT_NE(std::string(e.what()).find("another thread"), std::string::npos) << e.what();
  }
  release = true;
  first.join();
  EXPECT_TRUE(loop.done());
  EXPECT_EQ(loop.ticks(), 100);
  loop.reset();  // free again
  EXPECT_EQ(loop.step(2), 2);
}

TEST_F(LoopGuardTest, TheInterruptCheckIsPolledByWallTimeAndItsExceptionPropagates) {
  sc.duration = 30.0;
  ClosedLoop loop(model, sc, hover_mission());
  int polls = 0;
  const auto t0 = std::chrono::steady_clock::now();
  loop.set_interrupt_check(
      [&] {
        ++polls;
        if (std::chrono::steady_clock::now() - t0 > std::chrono::milliseconds(200)) throw std::runtime_error("stop");
      },
      0.02);
  EXPECT_THROW(loop.run(), std::runtime_error);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(wall, 2.0);
  EXPECT_FALSE(loop.done());
  const int ticks = loop.ticks();
  EXPECT_GT(ticks, 0);
  EXPECT_LE(polls, wall / 0.02 + 2);  // by wall time, not every tick
  EXPECT_LT(polls, ticks);
  // Stopped between two ticks: the log has every tick that ran, and the loop steps on.
  EXPECT_EQ(loop.log().time.size(), ticks);
  loop.set_interrupt_check({});
  EXPECT_EQ(loop.step(3), 3);
  EXPECT_EQ(loop.ticks(), ticks + 3);
  EXPECT_THROW(loop.set_interrupt_check({}, -1.0), ModelError);
}

}  // namespace
}  // namespace spidar
