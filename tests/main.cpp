// The test program's main: GoogleTest's, plus --results=DIR, which empties DIR
// and writes one file per test into it (named <Suite>.<Test>, '/' as '%'): its first line
// "passed", "skipped" or "failed", then the failures' messages. ctest's entry
// for each test reads its file back (gtest_result.sh), so that the whole
// program runs in one process and each test still reports on its own.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

class ResultFiles : public ::testing::EmptyTestEventListener {
public:
  explicit ResultFiles(std::string dir) : dir_(std::move(dir)) {}

  void OnTestStart(const ::testing::TestInfo &) override { messages_.str(""); }

  void OnTestPartResult(const ::testing::TestPartResult &r) override {
    if (r.failed())
      messages_ << (r.file_name() ? r.file_name() : "unknown file") << ":" << r.line_number()
                << ": Failure\n"
                << r.message() << "\n";
  }

  void OnTestEnd(const ::testing::TestInfo &info) override {
    std::string name = std::string(info.test_suite_name()) + "." + info.name();
    for (auto &c : name)
      if (c == '/')
        c = '%';
    const auto *result = info.result();
    const char *status = result->Failed() ? "failed" : result->Skipped() ? "skipped" : "passed";
    std::ofstream(dir_ + "/" + name) << status << "\n" << messages_.str();
  }

private:
  std::string dir_;
  std::ostringstream messages_;
};

} // namespace

int main(int argc, char **argv) {
  ::testing::InitGoogleTest(&argc, argv);
  const char *flag = "--results=";
  for (int i = 1; i < argc; ++i)
    if (std::strncmp(argv[i], flag, std::strlen(flag)) == 0) {
      const std::string dir = argv[i] + std::strlen(flag);
      std::filesystem::remove_all(dir); // no result of an earlier run stays
      std::filesystem::create_directories(dir);
      ::testing::UnitTest::GetInstance()->listeners().Append(new ResultFiles(dir));
    }
  return RUN_ALL_TESTS();
}
