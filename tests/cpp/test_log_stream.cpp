// The log's own rate and its draining: a decimated row is its first tick's row of the full
// log with the peaks of its whole interval; the chunks of take_log, joined, are the log of
// one run; bad log rates are refused by name.
#include <gtest/gtest.h>

#include "paper_missions.hpp"
#include "spidar_robot.hpp"

namespace spidar {
namespace {

using testing::kUrdf;

class LogStreamTest : public ::testing::Test {
 protected:
  RobotModel model = RobotModel::from_urdf_file(kUrdf);

  // A short leg lift: on the ground (contact peaks), the phases change mid-run.
  Scenario ground() const {
    Scenario sc;
    sc.duration = 1.5;
    return sc;
  }
  // Lifted at 0.33 s: not on a row boundary of the decimated logs below.
  static Mission lift() { return test::leg_lift_mission(0.33, 0.5, 0.2); }
};

// Rows of `log` joined after `head` (the chunks of take_log in order).
void append(ClosedLoopLog& head, const ClosedLoopLog& tail) {
  auto join = [](auto& a, const auto& b) {
    using M = std::decay_t<decltype(a)>;
    M out(a.rows() + b.rows(), b.cols());
    if (a.rows()) out.topRows(a.rows()) = a;
    out.bottomRows(b.rows()) = b;
    a = out;
  };
  join(head.time, tail.time);
  join(head.phase, tail.phase);
  join(head.q, tail.q);
  join(head.thrust, tail.thrust);
  join(head.joint_torque, tail.joint_torque);
  join(head.joint_torque_peak, tail.joint_torque_peak);
  join(head.contact_normal_peak, tail.contact_normal_peak);
  join(head.position_error, tail.position_error);
  head.phases = tail.phases;
}

TEST_F(LogStreamTest, DecimatedRowsAreFirstTicksWithTheIntervalsPeaks) {
  const Scenario full = ground();
  Scenario dec = full;
  dec.log_rate = 20.0;  // every 5th tick of 100 Hz
  ASSERT_EQ(dec.log_interval(), 5);
  const ClosedLoopLog a = run_scenario(model, full, lift());
  const ClosedLoopLog b = run_scenario(model, dec, lift());
  ASSERT_EQ(a.rows(), 150);
  ASSERT_EQ(b.rows(), 30);
  for (int r = 0; r < b.rows(); ++r) {
    const int k = 5 * r;
    EXPECT_EQ(b.time[r], a.time[k]);
    EXPECT_EQ(b.phase[r], a.phase[k]);
    EXPECT_EQ(b.q.row(r), a.q.row(k));
    EXPECT_EQ(b.joint_torque.row(r), a.joint_torque.row(k));
    EXPECT_EQ(b.contact_normal.row(r), a.contact_normal.row(k));
    EXPECT_EQ(b.stance.row(r), a.stance.row(k));
    EXPECT_EQ(b.joint_torque_peak.row(r), a.joint_torque_peak.middleRows(k, 5).colwise().maxCoeff());
    EXPECT_EQ(b.contact_normal_peak.row(r), a.contact_normal_peak.middleRows(k, 5).colwise().maxCoeff());
  }
  EXPECT_GT(b.contact_normal_peak.maxCoeff(), 1.0);  // the peaks are real forces
  // The phases' rows: those whose first tick lies in the phase.
  ASSERT_EQ(a.phases.size(), b.phases.size());
  ASSERT_GE(b.phases.size(), 2u);
  for (const PhaseRecord& p : b.phases) {
    const int end = p.end_row >= 0 ? p.end_row : b.rows();
    for (int r = 0; r < b.rows(); ++r)
      EXPECT_EQ(b.phase[r] == p.index, r >= p.start_row && r < end) << "row " << r << ", phase " << p.index;
  }
}

TEST_F(LogStreamTest, ChunksOfTakeLogJoinedAreTheLogOfOneRun) {
  for (double rate : {0.0, 20.0}) {
    Scenario sc = ground();
    sc.log_rate = rate;
    const ClosedLoopLog whole = run_scenario(model, sc, lift());
    ClosedLoop loop(model, sc, lift());
    ClosedLoopLog joined;
    int chunks = 0;
    // Chunk sizes that end inside decimation intervals.
    for (int n = 7; !loop.done(); n = n % 13 + 3) {
      loop.step(n);
      const ClosedLoopLog part = loop.take_log();
      EXPECT_EQ(part.first_row, joined.rows());
      EXPECT_EQ(loop.log().rows(), loop.rows() - joined.rows() - part.rows());  // at most the open row
      EXPECT_LE(loop.log().rows(), 1);
      append(joined, part);
      ++chunks;
    }
    EXPECT_GT(chunks, 10);
    EXPECT_EQ(loop.take_log().rows(), 0);  // done: nothing left
    ASSERT_EQ(joined.rows(), whole.rows()) << "log_rate " << rate;
    EXPECT_EQ(loop.rows(), whole.rows());
    EXPECT_EQ(joined.time, whole.time);
    EXPECT_EQ(joined.phase, whole.phase);
    EXPECT_EQ(joined.q, whole.q);
    EXPECT_EQ(joined.thrust, whole.thrust);
    EXPECT_EQ(joined.joint_torque, whole.joint_torque);
    EXPECT_EQ(joined.joint_torque_peak, whole.joint_torque_peak);
    EXPECT_EQ(joined.contact_normal_peak, whole.contact_normal_peak);
    EXPECT_EQ(joined.position_error, whole.position_error);
    ASSERT_EQ(joined.phases.size(), whole.phases.size());
    for (size_t i = 0; i < whole.phases.size(); ++i) {
      EXPECT_EQ(joined.phases[i].start_row, whole.phases[i].start_row);
      EXPECT_EQ(joined.phases[i].end_row, whole.phases[i].end_row);
    }
  }
}

TEST_F(LogStreamTest, BadLogRatesAreRefusedByName) {
  auto refused = [&](double rate, const char* needle) {
    Scenario sc;
    sc.log_rate = rate;
    try {
      ClosedLoop loop(model, sc, test::hover_mission());
      ADD_FAILURE() << "log_rate " << rate << " accepted";
    } catch (const ModelError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  // The key as a user writes it (scenario settings have no prefix).
  refused(-1.0, "log_rate = -1 Hz must be >= 0 and finite");
  refused(std::nan(""), "log_rate = nan Hz must be");
  refused(1000.0, "log_rate = 1000 Hz must be in [0, control_rate = 100 Hz]");
  refused(30.0, "log_rate = 30 Hz does not divide control_rate = 100 Hz");
  Scenario ok;
  ok.log_rate = 25.0;
  EXPECT_EQ(ok.log_interval(), 4);
  EXPECT_NO_THROW(ClosedLoop(model, ok, test::hover_mission()));
}

}  // namespace
}  // namespace spidar
