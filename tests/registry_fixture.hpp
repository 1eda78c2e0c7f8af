#pragma once
// The fixture of tests that register predictor types or load plugins: the
// global registry and the list of loaded plugins are put back as they were
// found after each test, so that the tests pass alone, together and in any
// order.
#include "chaostrack/predictor/plugin.hpp"

#include <gtest/gtest.h>

namespace chaostrack::test {

class RestoresGlobalRegistry : public ::testing::Test {
protected:
  void TearDown() override { found_.restore(); }

private:
  predictor::GlobalRegistryState found_;
};

} // namespace chaostrack::test
