// The CLI's contract on bad input: exit code 2 and one line on stderr saying
// what was wrong, for every command. Runs the real binary.
#include <gtest/gtest.h>

#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <sstream>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

namespace {

namespace fs = std::filesystem;

struct CliRun {
  int exit_code = -1;
  std::string err;
};

CliRun RunUlysse(const std::string& args) {
  const fs::path exe = fs::path(ULYSSE_BINARY_DIR) / "client" / "ulysse";
  const fs::path err = fs::temp_directory_path() / ("ulysse_cli_err_" + std::to_string(::getpid()));
  const std::string cmd = exe.string() + " " + args + " >/dev/null 2>" + err.string();
  const int status = std::system(cmd.c_str());
  CliRun r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream f(err);
  std::stringstream ss;
  ss << f.rdbuf();
  r.err = ss.str();
  fs::remove(err);
  return r;
}

struct BadCase {
  const char* args;
  const char* message;  // a part of the one line expected on stderr
};

// For gtest's listing and messages: the arguments, not the struct's bytes.
void PrintTo(const BadCase& c, std::ostream* os) { *os << "'" << c.args << "'"; }

class CliBadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(CliBadInput, ExitsTwoWithOneClearLine) {
  const BadCase c = GetParam();
  const CliRun r = RunUlysse(c.args);
  EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.err;
  EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << "\nstderr: " << r.err;
  ASSERT_FALSE(r.err.empty());
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "more than one line: " << r.err;
}

INSTANTIATE_TEST_SUITE_P(
    Commands, CliBadInput,
    ::testing::Values(
        BadCase{"bogus", "unknown command 'bogus'"},
        BadCase{"", "subcommand is required"},
        BadCase{"detect /nonexistent/a.png", "no such file"},
        BadCase{"detect", "image is required"},
        BadCase{"detect " ULYSSE_DATA_DIR "/sites/airlock/site.yaml", "not a readable image"},
        BadCase{"detect x.png --detector nope", "unknown detector 'nope'"},
        BadCase{"project --sequence /nonexistent/seq --out /tmp/x.png", "no such sequence"},
        BadCase{"project --out /tmp/x.png", "--sequence is required"},
        BadCase{"init-pose --sequence /nonexistent/seq", "no such sequence"},
        BadCase{"init-pose --sequence " ULYSSE_DATA_DIR " --json", "no such sequence"},
        BadCase{"simulate --site nope --out /tmp/ulysse_cli_sim", "no site 'nope'"},
        BadCase{"simulate --site airlock --out /tmp/ulysse_cli_sim --frames -3", "--frames: Value -3 not in range"},
        BadCase{"track --sequence /nonexistent/seq", "no such sequence"},
        BadCase{"track --sequence /nonexistent/seq --stride 0", "must be a positive number, got '0'"},
        BadCase{"eval /nonexistent/a.txt /nonexistent/b.txt", "/nonexistent/a.txt: cannot open file"},
        BadCase{"detect a.png --bogus-flag", "not expected: --bogus-flag"}),
    // Stable, readable test names (the default prints the struct's bytes, which
    // hold pointers and change from build to build): index and the arguments.
    [](const ::testing::TestParamInfo<BadCase>& info) {
      std::string name = "case" + std::to_string(info.index) + "_";
      std::string args = info.param.args;
      if (args.size() > 48) args.resize(48);
      for (char c : args) name += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
      return name;
    });

TEST(Cli, HelpForEveryCommandExitsZero) {
  for (const char* cmd : {"", "detect", "project", "init-pose", "simulate", "track", "eval"}) {
    const CliRun r = RunUlysse(std::string(cmd) + " --help");
    EXPECT_EQ(r.exit_code, 0) << cmd << ": " << r.err;
  }
}

}  // namespace
