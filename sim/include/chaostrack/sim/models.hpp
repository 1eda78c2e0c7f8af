#pragma once
// The simulated dynamics: the paper's UAV 3-DOF point mass (Eq. 38) and the
// Lorenz system (Section 6.2).
#include <Eigen/Core>

namespace chaostrack::sim {

// Controls of the UAV model: tangential load factor F, normal load factor T,
// roll (bank) angle phi in radians.
struct UavControl {
  double F = 0.0;
  double T = 1.0;
  double phi = 0.0;
};

// Eq. 38 with the READING-NOTES fix z' = v sin(theta):
//   x' = v cos(theta) cos(psi)   y' = v cos(theta) sin(psi)   z' = v sin(theta)
//   v' = g (F - sin(theta))      theta' = g/v (T cos(phi) - cos(theta))
//   psi' = g T sin(phi) / (v cos(theta))
// State [x y z v theta psi] (m, m/s, rad). The model is singular at v -> 0 and
// |theta| -> 90 deg; check_state() refuses such states.
class Uav3Dof {
public:
  static constexpr int kStateSize = 6;
  static constexpr double kStandardGravity = 9.80665;
  // |theta| must stay below 90 deg by this margin (rad), so 1/cos(theta) is bounded.
  static constexpr double kThetaMargin = 1e-3;

  explicit Uav3Dof(double gravity = kStandardGravity);

  double gravity() const { return g_; }
  void derivative(const Eigen::Ref<const Eigen::VectorXd> &x, const UavControl &u,
                  Eigen::Ref<Eigen::VectorXd> dxdt) const;
  // The control's part of Eq. 38, fixed while the control is: T cos(phi)
  // and g T sin(phi), so an integrator's many evaluations per interval take
  // no trigonometry of phi (the same operations, so the same bits).
  struct ControlTerms {
    double F = 0, T_cos_phi = 1, gT_sin_phi = 0;
  };
  ControlTerms terms(const UavControl &u) const;
  void derivative(const Eigen::Ref<const Eigen::VectorXd> &x, const ControlTerms &c,
                  Eigen::Ref<Eigen::VectorXd> dxdt) const;
  // Whether a trial state may be outside the domain (check_state tells).
  static bool near_domain_edge(const Eigen::Ref<const Eigen::VectorXd> &x);
  // Throws InvalidStateError naming the offending value and time t.
  void check_state(double t, const Eigen::Ref<const Eigen::VectorXd> &x) const;
  // Throws std::invalid_argument unless every control is finite.
  static void check_control(const UavControl &u);

private:
  double g_;
};

// x' = sigma (y - x), y' = x (r - z) - y, z' = x y - b z.
class Lorenz {
public:
  static constexpr int kStateSize = 3;
  explicit Lorenz(double sigma = 10.0, double r = 28.0, double b = 8.0 / 3.0);

  double sigma() const { return sigma_; }
  double r() const { return r_; }
  double b() const { return b_; }
  void derivative(const Eigen::Ref<const Eigen::VectorXd> &x,
                  Eigen::Ref<Eigen::VectorXd> dxdt) const;
  void check_state(double t, const Eigen::Ref<const Eigen::VectorXd> &x) const;

private:
  double sigma_, r_, b_;
};

} // namespace chaostrack::sim
