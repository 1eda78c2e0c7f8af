#pragma once
// The experiments room: NG-RC on Lorenz63 by the published protocol.
// NG-RC as published: Gauthier, Bollt, Griffith and Barbosa, "Next
// generation reservoir computing", Nat. Commun. 12, 5564 (2021), forecasting
// Lorenz63 (sigma 10, rho 28, beta 8/3). Their protocol: samples every
// dt = 0.025 from (17.677, 12.931, 43.914); a warm-up, then 10 time units
// (400 points) of training; the feature vector a constant, k = 2 delayed
// states and their 21 unique quadratic monomials, on the raw states; the
// increment x(n + 1) - x(n) learnt by ridge regression with lambda 2.5e-6
// (their Eqs. 4-5); from the last training state, a free-running forecast of
// one Lyapunov time (1.104 time units, 44 points, the first the true state),
// scored by
//   NRMSE = sqrt(mean over x, y, z and the 44 points of the squared error
//                / the variance of every component of the trial's trajectory pooled).
// The authors' code repeats it for warm-ups of 5, 15, ..., 95 time units (10
// windows of one trajectory) and reports the mean test NRMSE, 1.5e-3, with
// its standard error over the 10, 0.3e-3. Their trajectory is SciPy's RK23
// at its default tolerances (1e-3, 1e-6); its error, it turns out, is part
// of the result: with an accurate trajectory their fit's free run diverges
// in every trial (their script too, run on DOP853 at 1e-11), as lambda =
// 2.5e-6 on raw quadratic features regularises nothing. So the experiment
// runs twice (ngrc_trajectories): on an accurate trajectory (CVODE, 1e-11)
// and on one integrated as theirs (ARKODE's Bogacki-Shampine, RK23's
// tableau, at RK23's default tolerances; its step control is ARKODE's, so
// the trajectory is not theirs bit for bit). Beside the paper's batch fit
// stands chaostrack's online `ngrc` predictor (normalised features, so the
// same lambda does regularise; a window of the same 400 points), stepped
// through the same samples and forecasting the same 43 steps.
#include <Eigen/Core>

#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

namespace chaostrack::scenarios {

struct NgrcExperiment {
  std::string name = "ngrc-lorenz63";
  std::string trajectory = "accurate"; // its label in the outputs
  double dt = 0.025;
  double first_warmup = 5, train_time = 10, lyapunov_time = 1.104; // time units
  int trials = 10; // warm-ups first_warmup + i train_time, i = 0..trials-1
  Eigen::Vector3d initial{17.67715816276679, 12.931379185960404, 43.91404334248268};
  double ridge = 2.5e-6;
  int delays = 2;
  // The trajectory: integrator_options(method, relative, absolute tolerance).
  std::string integrator = "cvode-adams";
  double relative_tolerance = 1e-11, absolute_tolerance = 1e-11;
  double published_nrmse = 1.5e-3, published_standard_error = 0.3e-3;
  void validate() const; // throws std::invalid_argument naming the field
};

struct NgrcTrial {
  double warmup = 0;
  double train_nrmse = 0, test_nrmse = 0; // the paper's batch fit
  double online_test_nrmse = 0;           // chaostrack's ngrc predictor
};

struct NgrcReport {
  NgrcExperiment experiment;
  std::vector<NgrcTrial> trials;
  // Over the trials: the mean and its standard error, sd / sqrt(n) with the
  // population sd (the authors' np.std), for the batch fit and the predictor.
  // A free run that left the double range (diverged) counts as NaN: the
  // mean is then NaN, and `diverged` says in how many trials.
  double mean_test = 0, standard_error_test = 0, mean_train = 0;
  int diverged = 0, online_diverged = 0;
  double mean_online = 0, standard_error_online = 0;
};

// The two trajectories above: accurate, then as the authors integrated it.
std::vector<NgrcExperiment> ngrc_trajectories();

NgrcReport run_ngrc_experiment(const NgrcExperiment &experiment);
void print_ngrc_report(std::ostream &out, const NgrcReport &report);
// trials.csv (one row per warm-up) and summary.csv.
void write_ngrc_report(const NgrcReport &report, const std::filesystem::path &directory);

} // namespace chaostrack::scenarios
