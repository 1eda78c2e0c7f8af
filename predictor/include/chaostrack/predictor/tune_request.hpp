#pragma once
// What a predictor spec's `tune:` asks for: its named numeric parameters
// fitted before the run on training seeds disjoint from the scored ones
// (chaostrack::scenarios::tune; `chaostrack tune` is the same search).
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace chaostrack::predictor {

struct TuneRequest {
  std::vector<std::string> params;
  std::string objective = "rmse_3d@1";
  std::vector<std::uint64_t> train_seeds = {101, 102, 103, 104, 105, 106, 107, 108, 109, 110};
  std::string algorithm = "bobyqa";
  int budget = 60;
  std::map<std::string, std::pair<double, double>> bounds;
  bool operator==(const TuneRequest &o) const {
    return params == o.params && objective == o.objective && train_seeds == o.train_seeds &&
           algorithm == o.algorithm && budget == o.budget && bounds == o.bounds;
  }
};

} // namespace chaostrack::predictor
