#pragma once
// The run's actuator as the loop of simulate() calls it, and the factory of
// the library's actuators (docs/architecture.md, "Where a new part goes").
// A library actuator is held by its own final type, so that the loop's
// calls to it, one per RK4 substep, are direct and inline: a std::visit
// over the variant is a branch the predictor learns at once, where a
// virtual call per substep cost measurably (docs/performance.md, "The
// simulator's components"). A caller's actuator (SimulationOptions::
// make_actuator) is called through the Actuator interface.

#include <memory>
#include <utility>
#include <variant>

#include "box_actuator.hpp"
#include "keepout/simulation/simulator.hpp"
#include "wheel_actuator.hpp"

namespace keepout::sim {

/// A caller's actuator, called through the interface.
class CallerActuator final : public Actuator {
 public:
  explicit CallerActuator(std::unique_ptr<Actuator> a) : a_(std::move(a)) {}
  void reset() override { a_->reset(); }
  ActuatorOutput step(const ActuatorInput& in) override { return a_->step(in); }
  StoredMomentum stored() const override { return a_->stored(); }
  StoredMomentum advance(double dt, const RigidState& x) override { return a_->advance(dt, x); }
  bool finite() const override { return a_->finite(); }
  void record(const RigidState& x, TrajectorySample& s) const override { a_->record(x, s); }
  void finish(RunSummary& sum) const override { a_->finish(sum); }

 private:
  std::unique_ptr<Actuator> a_;
};

using ActuatorVariant = std::variant<BoxActuator, WheelActuator, CallerActuator>;

/// The library's actuator that the problem names: reaction wheels with
/// p.wheels, else the ideal box (p.actuator; it passes the command through
/// when disabled). One line per actuator. The problem must outlive it.
inline ActuatorVariant makeLibraryActuator(const Problem& p) {
  if (p.wheels) return ActuatorVariant(std::in_place_type<WheelActuator>, p);
  return ActuatorVariant(std::in_place_type<BoxActuator>, p);
}

/// The run's actuator: opt.make_actuator's when set, else the library's.
class ActuatorStage {
 public:
  ActuatorStage(const Problem& p, const SimulationOptions& opt)
      : a_(opt.make_actuator ? ActuatorVariant(std::in_place_type<CallerActuator>, opt.make_actuator(p))
                             : makeLibraryActuator(p)) {}

  ActuatorOutput step(const ActuatorInput& in) { return std::visit([&](auto& a) { return a.step(in); }, a_); }
  StoredMomentum stored() const { return std::visit([](const auto& a) { return a.stored(); }, a_); }
  StoredMomentum advance(double dt, const RigidState& x) {
    return std::visit([&](auto& a) { return a.advance(dt, x); }, a_);
  }
  bool finite() const { return std::visit([](const auto& a) { return a.finite(); }, a_); }
  /// The actuator through its interface (its sample columns and summary figures).
  const Actuator& get() const { return std::visit([](const auto& a) -> const Actuator& { return a; }, a_); }

 private:
  ActuatorVariant a_;
};

}  // namespace keepout::sim
