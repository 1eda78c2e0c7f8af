#pragma once
// Room identification: the Volterra model and the searches that identify its kernels.
// Identifying the kernels H of a linear-in-parameters model: given features X
// (L x D), targets y (L) and optional weights beta (L), minimise the fitness
//   Eq. 18:  f(H) = 1/L sum_l (y_l - X_l H)^2           (no weights)
//   Eq. 21:  f(H) = 1/L sum_l beta_l (y_l - X_l H)^2    (weights beta)
// Identifiers are small value types behind one interface.
#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <functional>
#include <optional>

namespace chaostrack::predictor {

struct IdentificationProblem {
  // References, so a block of a preallocated window matrix needs no copy.
  Eigen::Ref<const Eigen::MatrixXd> features;
  Eigen::Ref<const Eigen::VectorXd> targets;
  using Weights = Eigen::Ref<const Eigen::VectorXd>;
  const Weights *weights = nullptr;            // beta; none = Eq. 18
  const Eigen::VectorXd *warm_start = nullptr; // e.g. the previous window's optimum
};

struct IdentificationResult {
  Eigen::VectorXd kernels;
  double fitness = 0.0; // Eq. 18 / 21 at `kernels`, from the residuals
  long evaluations = 0; // fitness evaluations used
};

// Throws std::invalid_argument for mismatched sizes, no rows, non-finite
// values or negative weights.
void validate(const IdentificationProblem &problem);
// Eq. 18 / 21 evaluated directly from the residuals.
double fitness(const IdentificationProblem &problem, const Eigen::Ref<const Eigen::VectorXd> &h);

// The fitness as a quadratic form, f(H) = c - 2 b^T H + H^T A H / L with
// A = X^T W X / L etc., so a swarm of N particles (rows of P) is evaluated
// with one N x D x D matrix product, whatever the window length.
class QuadraticFitness {
public:
  QuadraticFitness() = default;
  explicit QuadraticFitness(const IdentificationProblem &problem) { assign(problem); }
  void assign(const IdentificationProblem &problem); // reuses the storage
  // fitness of each row of `particles`; out must have particles.rows() entries.
  void evaluate(const Eigen::MatrixXd &particles, Eigen::VectorXd &out) const;
  const Eigen::MatrixXd &A() const { return A_; }
  const Eigen::VectorXd &b() const { return b_; }
  double c() const { return c_; }

private:
  Eigen::MatrixXd A_;
  Eigen::VectorXd b_;
  double c_ = 0;
  Eigen::MatrixXd weighted_;         // sqrt(W) X, for assign()
  Eigen::VectorXd weighted_targets_; // W y
  mutable Eigen::MatrixXd scratch_;  // P A, for evaluate()
  mutable Eigen::VectorXd pb_;       // P b
};

class Identifier {
public:
  virtual ~Identifier() = default;
  // Writes into `out`, reusing its storage (no allocation once sized).
  virtual void identify_into(const IdentificationProblem &problem, IdentificationResult &out) = 0;
  IdentificationResult identify(const IdentificationProblem &problem) {
    IdentificationResult out;
    identify_into(problem, out);
    return out;
  }
};

// The exact minimiser of the same fitness: weighted least squares through the
// normal equations (Cholesky, one step of refinement from the residual). Where they are
// rank-deficient or ill-conditioned (reciprocal condition < `rcond_limit`), a
// ridge of `ridge` x trace(A)/D is added, so the result is always finite.
class WeightedLeastSquares final : public Identifier {
public:
  explicit WeightedLeastSquares(double rcond_limit = 1e-13, double ridge = 1e-10);
  void identify_into(const IdentificationProblem &problem, IdentificationResult &out) override;
  bool last_used_ridge() const { return used_ridge_; }

private:
  double rcond_limit_, ridge_;
  bool used_ridge_ = false;
  QuadraticFitness quadratic_; // the normal equations
  Eigen::MatrixXd A_;          // work storage, reused between calls
  Eigen::VectorXd h_, r_, b_;
  Eigen::LLT<Eigen::MatrixXd, Eigen::Lower> llt_;
};

} // namespace chaostrack::predictor
