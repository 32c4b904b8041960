#include "spidar/loop/log.hpp"

#include <type_traits>

namespace spidar {
namespace {

// A signal resized to n rows of `cols` values, the new rows at `fill`.
template <class S>
void resize_rows(S& s, Eigen::Index n, Eigen::Index cols, double fill) {
  const Eigen::Index old = s.rows();
  using Scalar = typename S::Scalar;
  if constexpr (S::ColsAtCompileTime == 1) {
    s.conservativeResize(n);
    if (n > old) s.tail(n - old).setConstant(static_cast<Scalar>(fill));
  } else {
    if (s.cols() != cols) {  // a fresh log
      s.setConstant(n, cols, static_cast<Scalar>(fill));
      return;
    }
    s.conservativeResize(n, Eigen::NoChange);
    if (n > old) s.bottomRows(n - old).setConstant(static_cast<Scalar>(fill));
  }
}

ClosedLoopLog with_records(const ClosedLoopLog& log) {
  ClosedLoopLog out;
  out.phases = log.phases;
  out.takeoff_time = log.takeoff_time;
  out.touchdown_time = log.touchdown_time;
  out.wall_time = log.wall_time;
  out.allocation_time = log.allocation_time;
  out.first_row = log.first_row;
  return out;
}

}  // namespace

const std::vector<LogSignal>& log_signals() {
  static const std::vector<LogSignal> table = {
#define SPIDAR_LOG_ENTRY(name, storage, width, unit, fill, doc) \
  {#name, unit, doc, LogWidth::width, std::is_integral_v<storage::Scalar>},
      SPIDAR_LOG_SIGNALS(SPIDAR_LOG_ENTRY)
#undef SPIDAR_LOG_ENTRY
  };
  return table;
}

int log_width(LogWidth w, int nj, int nr, int nc) {
  switch (w) {
    case LogWidth::One: return 1;
    case LogWidth::Three: return 3;
    case LogWidth::Joints: return nj;
    case LogWidth::Rotors: return nr;
    case LogWidth::Feet: return nc;
    case LogWidth::FootForces: return 3 * nc;
  }
  return 0;
}

void resize_log(ClosedLoopLog& log, int n, int nj, int nr, int nc) {
#define SPIDAR_LOG_RESIZE(name, storage, width, unit, fill, doc) \
  resize_rows(log.name, n, log_width(LogWidth::width, nj, nr, nc), fill);
  SPIDAR_LOG_SIGNALS(SPIDAR_LOG_RESIZE)
#undef SPIDAR_LOG_RESIZE
}

ClosedLoopLog take_log_rows(ClosedLoopLog& log, int n, int rest) {
  ClosedLoopLog out = with_records(log);
#define SPIDAR_LOG_TAKE(name, storage, width, unit, fill, doc) \
  out.name = log.name.topRows(n);                              \
  if (rest > 0) log.name.topRows(rest) = log.name.middleRows(n, rest).eval();
  SPIDAR_LOG_SIGNALS(SPIDAR_LOG_TAKE)
#undef SPIDAR_LOG_TAKE
  return out;
}

ClosedLoopLog copy_log_rows(const ClosedLoopLog& log, int n) {
  ClosedLoopLog out = with_records(log);
#define SPIDAR_LOG_COPY(name, storage, width, unit, fill, doc) out.name = log.name.topRows(n);
  SPIDAR_LOG_SIGNALS(SPIDAR_LOG_COPY)
#undef SPIDAR_LOG_COPY
  return out;
}

}  // namespace spidar
