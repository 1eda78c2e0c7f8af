// Predictor factory and parameters.
#include "chaostrack/predictor/factory.hpp"

#include "test_helpers.hpp"

#include "test_paths.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

using namespace chaostrack::predictor;

namespace {

std::string error_of(const PredictorSpec &spec, int dim = 3) {
  return chaostrack::test::message_of([&] { make_predictor(spec, dim); });
}

TEST(Factory, BuildsEveryTypeForAnyDimension) {
  for (const auto &type : predictor_types())
    for (int d : {1, 3}) {
      if (type == "external") { // a child process: tests/external
        EXPECT_THROW(make_predictor({type, "", {}}, d), ParameterError); // no command
        continue;
      }
      const bool three_d = type == "imm" || type == "pf" ||
                           type.find("-ekf") != std::string::npos ||
                           type.find("-ukf") != std::string::npos;
      if (three_d && d != 3) { // 3-D models; other sizes refused
        EXPECT_THROW(make_predictor({type, "", {}}, d), ParameterError);
        continue;
      }
      const auto p = make_predictor({type, "", {}}, d);
      ASSERT_NE(p, nullptr);
      EXPECT_EQ(p->dimension(), d);
    }
}

TEST(Factory, UnknownTypesAndParametersSuggestTheClosest) {
  EXPECT_EQ(
      error_of({"cv-kalmn", "", {}}),
      "unknown predictor type 'cv-kalmn' (did you mean 'cv-kalman'?); known: analog, ca-ekf, "
      "ca-kalman, ca-ukf, ct-ekf, ct-ukf, current-statistical, cv-ekf, cv-kalman, cv-ukf, "
      "external, imm, klms, krls, lstm, mixture, ngrc, otp-ssct, otp-ssct-robust, otp-ssct-wls, "
      "persistence, pf, singer, svr");
  Parameters p;
  p.set("proces_noise", 1.0);
  EXPECT_EQ(error_of({"cv-kalman", "", p}),
            "predictor 'cv-kalman': unknown parameter 'proces_noise' (did you mean "
            "'process_noise'?); known: measurement_noise, process_noise");
  try {
    make_predictor({"cv-kalman", "", p}, 3);
  } catch (const ParameterError &e) {
    EXPECT_EQ(e.key(), "proces_noise");
  }
}

TEST(Factory, PerAxisListsAndTypeErrors) {
  Parameters p;
  p.set("measurement_noise", std::vector<double>{1.0, 2.0, 3.0});
  EXPECT_NO_THROW(make_predictor({"cv-kalman", "", p}, 3));
  EXPECT_NE(error_of({"cv-kalman", "", p}, 1).find("lists 3 values, expected one per axis (1)"),
            std::string::npos);
  p.set("measurement_noise", std::string("big"));
  EXPECT_NE(error_of({"cv-kalman", "", p}).find("must be a number, not a string"),
            std::string::npos);
  p.set("measurement_noise", -1.0);
  EXPECT_NE(error_of({"cv-kalman", "", p}).find("parameter 'measurement_noise' must be > 0"),
            std::string::npos);
}

TEST(DidYouMean, EditDistance) {
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
  EXPECT_EQ(edit_distance("", "abc"), 3u);
  EXPECT_EQ(closest_match("sampels", {"samples", "seed", "sensor"}), "samples");
  EXPECT_EQ(closest_match("zzzzzz", {"samples", "seed"}), "");
}

} // namespace

TEST(Factory, TheReadmeParameterTablesAreTheDeclarations) {
  // predictor/README.md shows parameter_docs() between its markers; when a
  // declaration changes, paste `chaostrack predictors --markdown` there.
  std::ifstream in((chaostrack::test::source_dir() / "predictor" / "README.md").string());
  ASSERT_TRUE(in) << "predictor/README.md not found";
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string begin = "<!-- parameters:begin -->\n", end = "<!-- parameters:end -->";
  const auto b = text.find(begin), e = text.find(end);
  ASSERT_NE(b, std::string::npos);
  ASSERT_NE(e, std::string::npos);
  EXPECT_EQ(text.substr(b + begin.size(), e - b - begin.size()),
            parameter_docs(builtin_predictors()));
}
