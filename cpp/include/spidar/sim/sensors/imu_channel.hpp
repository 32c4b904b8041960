// ImuChannel: one three-axis channel of the flight board's IMU (its gyro or its accelerometer): the true
// value plus white noise of a density sampled every physics step (std density sqrt(1 / (2 dt))),
// plus a constant bias per axis drawn once from the seed, through a first-order low-pass of a
// 3 dB bandwidth (0: none): r += alpha (x + n + b - r), alpha = 1 - exp(-2 pi f_c dt).
// ImuSensor: a component made of one such channel and its per-step noise stream.
#pragma once

#include <cmath>

#include "spidar/sim/component.hpp"

namespace spidar {

class ImuChannel {
 public:
  ImuChannel() = default;
  /// density per sqrt(Hz), bias_std per axis (drawn from stream_seed(seed, bias_tag)), bandwidth Hz.
  ImuChannel(double density, double bias_std, double bandwidth, double dt, std::uint64_t seed, std::uint64_t bias_tag) {
    NormalStream unit;
    unit.restart(seed, bias_tag);
    for (int i = 0; i < 3; ++i) bias_[i] = bias_std * unit();
    sample_std_ = density * std::sqrt(0.5 / dt);
    alpha_ = bandwidth > 0.0 ? 1.0 - std::exp(-2.0 * EIGEN_PI * bandwidth * dt) : 1.0;
  }
  /// Starts at `value` plus the bias (no noise drawn).
  void reset(const Eigen::Vector3d& value) { reading_ = value + bias_; }
  /// One physics step of the true value x, the noise from `noise` (three draws).
  void sample(const Eigen::Vector3d& x, NormalStream& noise) {
    Eigen::Vector3d n;
    for (int i = 0; i < 3; ++i) n[i] = noise();
    reading_ += alpha_ * (x + sample_std_ * n + bias_ - reading_);
  }
  const Eigen::Vector3d& reading() const { return reading_; }
  const Eigen::Vector3d& bias() const { return bias_; }

 private:
  Eigen::Vector3d bias_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d reading_ = Eigen::Vector3d::Zero();
  double sample_std_ = 0.0, alpha_ = 1.0;
};

/// The part the gyro and the accelerometer share: the channel, its noise stream (tag `stream`,
/// restarted from the seed) and its bias (tag `bias_stream`, drawn at construction).
class ImuSensor : public Component {
 public:
  void restart(std::uint64_t seed) override { noise_.restart(seed, stream_); }
  const Eigen::Vector3d& bias() const { return channel_.bias(); }

 protected:
  ImuSensor(double density, double bias_std, double bandwidth, double dt, std::uint64_t seed, std::uint64_t stream,
            std::uint64_t bias_stream)
      : channel_(density, bias_std, bandwidth, dt, seed, bias_stream), stream_(stream) {}
  void sample_true(const Eigen::Vector3d& x) { channel_.sample(x, noise_); }

  ImuChannel channel_;

 private:
  NormalStream noise_;
  std::uint64_t stream_;
};

}  // namespace spidar
