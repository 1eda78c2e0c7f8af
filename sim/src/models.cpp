#include "chaostrack/sim/models.hpp"

#include "chaostrack/sim/errors.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace chaostrack::sim {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kRadToDeg = 180.0 / kPi;
} // namespace

Uav3Dof::Uav3Dof(double gravity) : g_(gravity) {
  if (!std::isfinite(gravity) || !(gravity > 0.0))
    throw std::invalid_argument(
        fmt::format("UAV gravity must be positive and finite, got {}", gravity));
}

Uav3Dof::ControlTerms Uav3Dof::terms(const UavControl &u) const {
  return {u.F, u.T * std::cos(u.phi), g_ * u.T * std::sin(u.phi)};
}

void Uav3Dof::derivative(const Eigen::Ref<const Eigen::VectorXd> &x, const UavControl &u,
                         Eigen::Ref<Eigen::VectorXd> dxdt) const {
  derivative(x, terms(u), dxdt);
}

void Uav3Dof::derivative(const Eigen::Ref<const Eigen::VectorXd> &x, const ControlTerms &c,
                         Eigen::Ref<Eigen::VectorXd> dxdt) const {
  const double v = x[3], theta = x[4], psi = x[5];
  const double ct = std::cos(theta), st = std::sin(theta);
  dxdt[0] = v * ct * std::cos(psi);
  dxdt[1] = v * ct * std::sin(psi);
  dxdt[2] = v * st; // READING-NOTES: Eq. 38 misprints cos(theta)
  dxdt[3] = g_ * (c.F - st);
  dxdt[4] = g_ / v * (c.T_cos_phi - ct);
  dxdt[5] = c.gT_sin_phi / (v * ct);
}

bool Uav3Dof::near_domain_edge(const Eigen::Ref<const Eigen::VectorXd> &x) {
  return !(x[3] > 0.0) || !(std::abs(x[4]) < kPi / 2 - kThetaMargin); // NaN too
}

void Uav3Dof::check_state(double t, const Eigen::Ref<const Eigen::VectorXd> &x) const {
  if (x.size() != kStateSize)
    throw std::invalid_argument(fmt::format(
        "UAV state has {} entries, expected {} [x y z v theta psi]", x.size(), kStateSize));
  // The singular conditions first: they say why a state went bad.
  if (std::isfinite(x[3]) && !(x[3] > 0.0))
    throw InvalidStateError(
        fmt::format("UAV speed v = {} m/s is not positive at t = {} s", x[3], t));
  if (std::isfinite(x[4]) && std::abs(x[4]) >= kPi / 2 - kThetaMargin)
    throw InvalidStateError(fmt::format(
        "UAV flight-path angle theta = {:.4f} deg reaches +-90 deg at t = {} s (the model "
        "is singular there)",
        x[4] * kRadToDeg, t));
  static const char *names[] = {"x", "y", "z", "v", "theta", "psi"};
  for (int i = 0; i < kStateSize; ++i)
    if (!std::isfinite(x[i]))
      throw InvalidStateError(
          fmt::format("UAV state {} = {} is not finite at t = {} s", names[i], x[i], t));
}

void Uav3Dof::check_control(const UavControl &u) {
  if (!std::isfinite(u.F) || !std::isfinite(u.T) || !std::isfinite(u.phi))
    throw std::invalid_argument(
        fmt::format("UAV controls must be finite, got F = {}, T = {}, phi = {}", u.F, u.T, u.phi));
}

Lorenz::Lorenz(double sigma, double r, double b) : sigma_(sigma), r_(r), b_(b) {
  if (!std::isfinite(sigma) || !(sigma > 0.0))
    throw std::invalid_argument(
        fmt::format("Lorenz sigma must be positive and finite, got {}", sigma));
  if (!std::isfinite(r))
    throw std::invalid_argument(fmt::format("Lorenz r must be finite, got {}", r));
  if (!std::isfinite(b) || !(b > 0.0))
    throw std::invalid_argument(fmt::format("Lorenz b must be positive and finite, got {}", b));
}

void Lorenz::derivative(const Eigen::Ref<const Eigen::VectorXd> &x,
                        Eigen::Ref<Eigen::VectorXd> dxdt) const {
  dxdt[0] = sigma_ * (x[1] - x[0]);
  dxdt[1] = x[0] * (r_ - x[2]) - x[1];
  dxdt[2] = x[0] * x[1] - b_ * x[2];
}

void Lorenz::check_state(double t, const Eigen::Ref<const Eigen::VectorXd> &x) const {
  if (x.size() != kStateSize)
    throw std::invalid_argument(
        fmt::format("Lorenz state has {} entries, expected 3 [x y z]", x.size()));
  if (!x.allFinite())
    throw InvalidStateError(
        fmt::format("Lorenz state ({}, {}, {}) is not finite at t = {}", x[0], x[1], x[2], t));
}

} // namespace chaostrack::sim
