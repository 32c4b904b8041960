// ImuChannel: one three-axis channel of the flight board's IMU (its gyro or its accelerometer): the true
// value plus white noise of a density sampled every physics step (std density sqrt(1 / (2 dt))),
// plus a constant bias per axis drawn once from the seed, through a first-order low-pass of a
// 3 dB bandwidth (0: none): r += alpha (x + n + b - r), alpha = 1 - exp(-2 pi f_c dt).
// ImuSensor: a component made of one such channel and its per-step noise stream.
#pragma once

#include <cmath>

#include "spidar/sim/component.hpp"

namespace spidar {

/// What a channel is made of: white-noise density (per sqrt(Hz)), per-axis bias std and the
/// low-pass's 3 dB bandwidth (Hz, 0: none).
struct ImuChannelSpec {
  double density = 0.0, bias_std = 0.0, bandwidth = 0.0;
};

class ImuChannel {
 public:
  ImuChannel() = default;
  /// The bias drawn from stream_seed(seed, bias_tag).
  ImuChannel(const ImuChannelSpec& spec, double dt, std::uint64_t seed, std::uint64_t bias_tag) {
    NormalStream unit;
    unit.restart(seed, bias_tag);
    for (int i = 0; i < 3; ++i) bias_[i] = spec.bias_std * unit();
    sample_std_ = spec.density * std::sqrt(0.5 / dt);
    alpha_ = spec.bandwidth > 0.0 ? 1.0 - std::exp(-2.0 * EIGEN_PI * spec.bandwidth * dt) : 1.0;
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

/// The part the gyro and the accelerometer share: the channel, its noise stream (tag Tag,
/// restarted from the seed) and its bias (tag BiasTag, drawn at construction).
template <std::uint64_t Tag, std::uint64_t BiasTag>
class ImuSensor : public NoisyComponent<Tag> {
 public:
  static constexpr std::uint64_t kBiasStream = BiasTag;
  const Eigen::Vector3d& bias() const { return channel_.bias(); }

 protected:
  ImuSensor(const ImuChannelSpec& spec, double dt, std::uint64_t seed) : channel_(spec, dt, seed, BiasTag) {}
  void sample_true(const Eigen::Vector3d& x) { channel_.sample(x, this->noise_); }

  ImuChannel channel_;
};

}  // namespace spidar
