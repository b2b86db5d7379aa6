// The xmogen executable as a user meets it: help, exit codes, messages that name the problem.
#include <catch2/catch.hpp>

#include "run_command.h"
#include "test_paths.h"

using xmogen::test::runCommand;
using xmogen::test::xmogenExe;

TEST_CASE("cli: help for the tool and for every verb", "[cli]") {
  const auto overview = runCommand(xmogenExe() + " --help");
  CHECK(overview.exit_code == 0);
  for (const char* verb : {"data synth", "data stats", "data import", "data merge", "bench synth",
                           "species build", "species condition", "export", "convert"}) {
    INFO(verb);
    CHECK(overview.output.find(verb) != std::string::npos);
    const auto help = runCommand(xmogenExe() + " " + verb + " --help");
    CHECK(help.exit_code == 0);
    CHECK(help.output.find("usage: xmogen " + std::string(verb)) != std::string::npos);
  }
}

TEST_CASE("cli: usage errors exit 2 and say what is wrong", "[cli]") {
  CHECK(runCommand(xmogenExe()).exit_code == 2);
  const auto unknown = runCommand(xmogenExe() + " frobnicate");
  CHECK(unknown.exit_code == 2);
  CHECK(unknown.output.find("unknown command 'frobnicate'") != std::string::npos);
  const auto bad_option = runCommand(xmogenExe() + " data synth --out /tmp/x --colour red");
  CHECK(bad_option.exit_code == 2);
  CHECK(bad_option.output.find("unknown option --colour") != std::string::npos);
  const auto bad_number = runCommand(xmogenExe() + " data synth --out /tmp/x --clips many");
  CHECK(bad_number.exit_code == 2);
  CHECK(bad_number.output.find("--clips expects an integer, got 'many'") != std::string::npos);
  // strtod reads these as numbers; the data import's resampler crashed on an infinite rate.
  for (const char* value : {"nan", "inf", "-inf", "1e999"}) {
    INFO(value);
    const auto not_finite = runCommand(xmogenExe() + " data import /tmp/x --format animo4d --fps " +
                                       value + " --out /tmp/xmogen_cli_y");
    CHECK(not_finite.exit_code == 2);
    CHECK(not_finite.output.find("--fps expects a finite number, got '" + std::string(value) +
                                 "'") != std::string::npos);
  }
  // A source rate of 0 once passed as "the default" although the message says positive.
  for (const char* value : {"0", "-5"}) {
    INFO(value);
    const auto r = runCommand(xmogenExe() + " data import /tmp/x --format animo4d --fps " + value +
                              " --out /tmp/xmogen_cli_y");
    CHECK(r.exit_code == 2);
    CHECK(r.output.find("--fps must be a source frame rate from 1 to 1000, got '" +
                        std::string(value) + "'") != std::string::npos);
  }
  const auto missing = runCommand(xmogenExe() + " data synth --clips 3");
  CHECK(missing.exit_code == 2);
  CHECK(missing.output.find("missing required option --out") != std::string::npos);
}

TEST_CASE("cli: runtime errors exit 1 and name the file", "[cli]") {
  const auto r = runCommand(xmogenExe() + " data stats /nonexistent/zoo");
  CHECK(r.exit_code == 1);
  CHECK(r.output.find("/nonexistent/zoo") != std::string::npos);
  const auto s = runCommand(xmogenExe() +
                            " data synth --out /tmp/xmogen_cli_x --clips 2 "
                            "--species tigre --force");
  CHECK(s.exit_code == 1);
  CHECK(s.output.find("did you mean: tiger") != std::string::npos);
}
