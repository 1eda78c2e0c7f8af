// Level flight for 10 s at 30 m/s covers 300 m, and a CV Kalman filter fed
// its positions predicts the next one exactly: exit 0 if the installed
// libraries say so.
#include <chaostrack/predictor/filters/kalman.hpp>
#include <chaostrack/sim/simulator.hpp>

#include <cmath>
#include <cstdio>

int main() {
  using namespace chaostrack::sim;
  Eigen::VectorXd x0(6);
  x0 << 0, 0, 1000, 30, 0, 0;
  const auto traj = simulate_uav(Uav3Dof(), x0, ControlSchedule({{10.0, level_flight()}}),
                                 SampleGrid{0.0, 1.0, 11});
  const double x = traj.states(10, 0);
  std::printf("x(10 s) = %.9f m\n", x);
  chaostrack::predictor::ConstantVelocityKalman cv;
  std::optional<double> next;
  for (int k = 0; k < 10; ++k)
    next = cv.step(k, traj.states(k, 0), k + 1);
  std::printf("CV prediction of x(10 s) = %.9f m\n", next.value_or(-1));
  return std::abs(x - 300.0) < 1e-6 && next && std::abs(*next - x) < 1e-6 ? 0 : 1;
}
