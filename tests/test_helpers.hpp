#pragma once
// Helpers shared by several test files.
#include "chaostrack/predictor/identification/volterra.hpp"

#include <Eigen/Core>

#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>

namespace chaostrack::test {

// `text` written, as it is, to `name` in the temporary folder `folder`
// (made if missing); its path.
inline std::filesystem::path write_temp_file(const std::string &folder, const std::string &name,
                                             const std::string &text) {
  const auto dir = std::filesystem::temp_directory_path() / folder;
  std::filesystem::create_directories(dir);
  std::ofstream(dir / name, std::ios::binary) << text;
  return dir / name;
}

// The std::invalid_argument message `f` throws, or "" if it throws none.
template <class F> std::string message_of(F &&f) {
  try {
    f();
  } catch (const std::invalid_argument &e) {
    return e.what();
  }
  return "";
}

// A well-conditioned identification problem: m = 2, p = 2 on x ~ U[-1, 1],
// 5 kernels, y = X h exactly.
struct SmallVolterraModel {
  Eigen::MatrixXd X;
  Eigen::VectorXd y, h;
};

inline SmallVolterraModel small_volterra_model(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  const predictor::VolterraStructure s(2, 1, 2);
  Eigen::VectorXd x(150);
  for (auto &v : x)
    v = u(rng);
  SmallVolterraModel m;
  m.X = s.feature_matrix(x, s.span(), 149);
  m.h.resize(5);
  m.h << 0.8, -0.5, 0.3, 0.0, -0.7;
  m.y = m.X * m.h;
  return m;
}

} // namespace chaostrack::test
