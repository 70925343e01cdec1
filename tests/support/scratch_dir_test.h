#pragma once
// A test fixture with a fresh scratch directory per test (removed after it),
// for tests that write input files and check the errors their loaders give.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "core/base/error.h"

namespace ulysse::testing {

class ScratchDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("ulysse_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->test_suite_name() + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::filesystem::path Write(const std::string& name, const std::string& text) {
    const std::filesystem::path p = dir_ / name;
    std::ofstream(p) << text;
    return p;
  }
  // The message of the ulysse::Error that `load` throws on a file `name`
  // holding `text`, or "(no error)".
  template <typename Load>
  std::string ErrorOf(const std::string& name, const std::string& text, Load load) {
    const std::filesystem::path p = Write(name, text);
    try {
      load(p);
    } catch (const Error& e) {
      return e.what();
    }
    return "(no error)";
  }
  // "<dir>/<name>:<line>: ", the prefix of an error at that line.
  std::string Where(const std::string& name, int line) const {
    return (dir_ / name).string() + ":" + std::to_string(line) + ": ";
  }

  std::filesystem::path dir_;
};

}  // namespace ulysse::testing
