#pragma once
// The simulated base behind the seam (spec/simulation.md, "One loop, two backends"): the
// firmware core (protocol endpoint, watchdog, e-stop, 500 Hz wheel PI) runs in-process
// against four simulated M3508 motors, and the bytes between the loop and the core are the
// real protocol frames (spec/protocol.md), so every simulated trial exercises them too.
// Advancing the base to a time steps the core, the motors and the world at 500 Hz.
//
// The scenario's base faults act here (docs/scenarios.md): link_stall drops the bytes both
// ways, link_corrupt flips bits in them, mcu_reset re-creates the firmware core (held in reset
// for its duration_s), motor_fault sets a motor's fault; clock_jump shifts the host time the
// STATUS frames are stamped with.
#include <array>
#include <cstdint>
#include <random>
#include <span>
#include <string>

#include "canefollow/backends/seam.hpp"
#include "canefollow/config/config.hpp"
#include "canefollow/firmware/host/simulated_board.hpp"
#include "canefollow/protocol/protocol.hpp"
#include "canefollow/sim/world.hpp"

namespace canefollow::sim {

/// The load a wheel torque puts on the plant: M3508 torque constant at the gearbox output,
/// 0.3 N m/A (DJI M3508 datasheet: 0.3 N m/A with the 19:1 gearbox).
inline constexpr double kM3508TorquePerAmpNm = 0.3;

class SimBase final : public BaseBackend {
 public:
  /// `world` is stepped by advance_to(); it must outlive the base.
  SimBase(const Config& cfg, SimWorld& world, std::uint64_t seed);

  void write(double t_s, const WheelCommand& cmd) override;
  BaseStatus read(double t_s) override;

  /// Steps firmware, motors and world in 2 ms steps up to t_s.
  void advance_to(double t_s);

  /// The operator's remote controller (the MCU's remote e-stop input).
  void set_remote_stop(bool pressed) { board_.core().set_remote_stop(pressed); }
  /// Injects a motor fault on a wire wheel index (0..3, eq. 12 order).
  void set_motor_fault(int wheel, bool fault);
  /// The motors' true wheel speeds (eq. 12 order and sign).
  WheelSpeeds true_wheel_speeds() const;
  /// The link lost (no STATUS within safety.link_timeout_s: a link_stall, heavy corruption)
  /// and not back within safety.link_giveup_s: the run ends, as with the serial base
  /// (docs/link.md, "A lost link").
  bool gave_up() const { return gave_up_; }
  /// One line saying what was lost and when; empty unless gave_up().
  std::string loss_report() const;

 private:
  void apply_load(double dt_s);
  void drain_tx(double t_s);
  // The scenario's base faults at world time t_s (the step from t_prev_s to t_s).
  void apply_faults(double t_prev_s, double t_s);
  bool link_stalled(double t_s) const;
  double corrupt_rate(double t_s) const;
  bool mcu_in_reset(double t_s) const;
  void corrupt(std::span<std::uint8_t> bytes, double rate);

  SimWorld& world_;
  firmware::host::SimulatedBoard board_;
  firmware::host::MotorPlantConfig plant_;
  protocol::StreamDecoder decoder_;
  std::uint8_t tx_seq_ = 0;
  std::uint64_t now_us_ = 0;
  double link_timeout_s_;
  BaseStatus status_;
  std::array<std::uint8_t, 512> tx_buffer_{};
  std::mt19937 fault_rng_;  // link_corrupt's bit flips
  double link_giveup_s_;
  bool lost_ = false;
  bool gave_up_ = false;
  double t_lost_s_ = 0.0;
  double t_lost_status_s_ = 0.0;  // the last STATUS before the loss
  double t_gave_up_s_ = 0.0;
};

}  // namespace canefollow::sim
