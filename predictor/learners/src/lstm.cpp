#include "chaostrack/predictor/learners/lstm.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace chaostrack::predictor {
namespace {
double sigmoid(double a) { return 1.0 / (1.0 + std::exp(-a)); }
} // namespace

const ParameterTable<LstmOptions> &LstmOptions::parameters() {
  using L = LstmOptions;
  static const auto table =
      ParameterTable<L>()
          .add(
              "hidden", [](L &l) -> int & { return l.hidden; }, Range::between(1, 256), "",
              "LSTM cells")
          .add(
              "initial_epochs", [](L &l) -> int & { return l.initial_epochs; },
              Range::between(1, 100000), "", "Adam epochs of the first fit")
          .add(
              "epochs", [](L &l) -> int & { return l.epochs; }, Range::between(1, 100000), "",
              "Adam epochs of each later, warm-started fit")
          .add(
              "learning_rate", [](L &l) -> double & { return l.learning_rate; }, Range::above(0),
              "", "Adam's step (beta1 0.9, beta2 0.999)");
  return table;
}

void LstmOptions::validate() const { parameters().check(*this); }

// theta = [Wx (4H) | Wh (4H x H, column-major) | b (4H) | wy (H) | by]
Lstm::Lstm(LstmOptions options) : o_(options), rng_(options.seed) {
  o_.validate();
  const int H = o_.hidden, n = 4 * H * (H + 2) + H + 1;
  theta_.resize(n);
  std::uniform_real_distribution<double> unit(-1.0 / std::sqrt(H), 1.0 / std::sqrt(H));
  for (int k = 0; k < n; ++k)
    theta_[k] = unit(rng_);
  theta_.segment(4 * H * (H + 1) + H, H).setOnes(); // forget-gate bias 1 (Jozefowicz et al.)
  m1_.setZero(n);
  m2_.setZero(n);
  gradient_.setZero(n);
}

void Lstm::set_parameters(const Eigen::VectorXd &theta) {
  if (theta.size() != theta_.size())
    throw std::invalid_argument(
        fmt::format("lstm: expected {} parameters, got {}", theta_.size(), theta.size()));
  theta_ = theta;
}

double Lstm::forward(const Eigen::Ref<const Eigen::RowVectorXd> &x) {
  const int H = o_.hidden, T = static_cast<int>(x.size());
  const Eigen::Map<const Eigen::VectorXd> Wx(theta_.data(), 4 * H);
  const Eigen::Map<const Eigen::MatrixXd> Wh(theta_.data() + 4 * H, 4 * H, H);
  const Eigen::Map<const Eigen::VectorXd> b(theta_.data() + 4 * H * (H + 1), 4 * H);
  const Eigen::Map<const Eigen::VectorXd> wy(theta_.data() + 4 * H * (H + 2), H);
  const double by = theta_[theta_.size() - 1];
  gates_.resize(4 * H, T);
  cells_.resize(H, T + 1);
  hiddens_.resize(H, T + 1);
  cells_.col(0).setZero();
  hiddens_.col(0).setZero();
  for (int t = 0; t < T; ++t) {
    auto a = gates_.col(t);
    a = Wx * x[t] + Wh * hiddens_.col(t) + b;
    for (int k = 0; k < H; ++k) {
      a[k] = sigmoid(a[k]);                   // i
      a[H + k] = sigmoid(a[H + k]);           // f
      a[2 * H + k] = std::tanh(a[2 * H + k]); // g
      a[3 * H + k] = sigmoid(a[3 * H + k]);   // o
      cells_(k, t + 1) = a[H + k] * cells_(k, t) + a[k] * a[2 * H + k];
      hiddens_(k, t + 1) = a[3 * H + k] * std::tanh(cells_(k, t + 1));
    }
  }
  return wy.dot(hiddens_.col(T)) + by;
}

double Lstm::loss(const Eigen::Ref<const Eigen::MatrixXd> &X,
                  const Eigen::Ref<const Eigen::VectorXd> &y, Eigen::VectorXd *gradient) {
  const int H = o_.hidden, L = static_cast<int>(X.rows()), T = static_cast<int>(X.cols());
  if (gradient)
    gradient->setZero(theta_.size());
  const Eigen::Map<const Eigen::MatrixXd> Wh(theta_.data() + 4 * H, 4 * H, H);
  const Eigen::Map<const Eigen::VectorXd> wy(theta_.data() + 4 * H * (H + 2), H);
  double total = 0;
  Eigen::VectorXd dh(H), dc(H), da(4 * H);
  for (int l = 0; l < L; ++l) {
    const double r = forward(X.row(l)) - y[l];
    total += r * r;
    if (!gradient)
      continue;
    Eigen::VectorXd &g = *gradient;
    Eigen::Map<Eigen::VectorXd> gWx(g.data(), 4 * H);
    Eigen::Map<Eigen::MatrixXd> gWh(g.data() + 4 * H, 4 * H, H);
    Eigen::Map<Eigen::VectorXd> gb(g.data() + 4 * H * (H + 1), 4 * H);
    Eigen::Map<Eigen::VectorXd> gwy(g.data() + 4 * H * (H + 2), H);
    const double dy = r / L;
    gwy += dy * hiddens_.col(T);
    g[g.size() - 1] += dy;
    dh = dy * wy;
    dc.setZero();
    for (int t = T - 1; t >= 0; --t) { // backpropagation through time
      const auto a = gates_.col(t);
      for (int k = 0; k < H; ++k) {
        const double i = a[k], f = a[H + k], gg = a[2 * H + k], o = a[3 * H + k];
        const double tc = std::tanh(cells_(k, t + 1));
        dc[k] += dh[k] * o * (1 - tc * tc);
        da[k] = dc[k] * gg * i * (1 - i);
        da[H + k] = dc[k] * cells_(k, t) * f * (1 - f);
        da[2 * H + k] = dc[k] * i * (1 - gg * gg);
        da[3 * H + k] = dh[k] * tc * o * (1 - o);
        dc[k] *= f;
      }
      gWx += da * X(l, t);
      gWh += da * hiddens_.col(t).transpose();
      gb += da;
      dh = Wh.transpose() * da;
    }
  }
  return total / (2 * L);
}

void Lstm::fit(const Eigen::Ref<const Eigen::MatrixXd> &X,
               const Eigen::Ref<const Eigen::VectorXd> &y) {
  const int epochs = trained_ ? o_.epochs : o_.initial_epochs;
  constexpr double beta1 = 0.9, beta2 = 0.999, eps = 1e-8;
  for (int e = 0; e < epochs; ++e) {
    loss(X, y, &gradient_);
    ++adam_steps_;
    m1_ = beta1 * m1_ + (1 - beta1) * gradient_;
    m2_ = beta2 * m2_ + (1 - beta2) * gradient_.cwiseAbs2();
    const double c1 = 1 - std::pow(beta1, static_cast<double>(adam_steps_));
    const double c2 = 1 - std::pow(beta2, static_cast<double>(adam_steps_));
    theta_.array() -= o_.learning_rate * (m1_.array() / c1) / ((m2_.array() / c2).sqrt() + eps);
  }
  trained_ = true;
}

double Lstm::predict(const Eigen::Ref<const Eigen::RowVectorXd> &x) { return forward(x); }

} // namespace chaostrack::predictor
