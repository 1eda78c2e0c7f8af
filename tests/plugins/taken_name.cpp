// A plugin whose registration throws (a built-in type's name): the exception
// stays inside the plugin's entry point and comes back as the load's message.
#include <chaostrack/predictor/plugin.hpp>

#include <memory>

namespace {
class Zero final : public chaostrack::predictor::ScalarPredictor {
public:
  std::optional<double> step(double, std::optional<double>, double) override { return 0.0; }
};

void register_persistence_again() {
  chaostrack::predictor::register_predictor_type(
      "persistence", {}, chaostrack::predictor::ScalarFactory([](const auto &, int) {
        return std::make_unique<Zero>();
      }));
}
} // namespace

CHAOSTRACK_PLUGIN(register_persistence_again)
