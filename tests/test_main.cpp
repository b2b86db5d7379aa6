#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>

#include <string>

// Linked into every test binary, so each checks its own test names. CTest runs each test case by
// its name (catch_discover_tests), and CMake splits a name at ';' into two tests that match
// nothing: Catch then runs no test case and exits 0, so the test "passes" without running.
TEST_CASE("test names: none holds a semicolon, which CTest would split into names that run nothing",
          "[test_names]") {
  for (const Catch::TestCase& test : Catch::getRegistryHub().getTestCaseRegistry().getAllTests()) {
    INFO(test.name);
    CHECK(test.name.find(';') == std::string::npos);
  }
}
