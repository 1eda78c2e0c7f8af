#pragma once
// Where the tests' files are, found at run time so that no absolute path is
// compiled into a test (a compiler cache then serves every checkout alike):
// CHAOSTRACK_SOURCE_DIR and CHAOSTRACK_TEST_BINARY_DIR when set (ctest sets
// both), else the checkout named by the CMakeCache.txt of the build holding
// this executable and the executable's own folder.
#include <filesystem>

namespace chaostrack::test {

std::filesystem::path source_dir();        // the checkout
std::filesystem::path test_binary_dir();   // this build's tests/ folder
std::filesystem::path shipped_scenarios(); // scenarios/shipped
std::filesystem::path test_data();         // tests/
std::filesystem::path plugin_line_fit();   // the example plugin, built here
std::filesystem::path test_plugins();      // one plugin per way of being wrong

} // namespace chaostrack::test
