#pragma once
// A test folder and the built `sift` run in it, for the end-to-end tests of commands that read and write
// files there (SIFT_BINARY is the test target's compile definition).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace sift::testing {

class SiftDir : public ::testing::Test {
 protected:
  /// `sift ARGS` in the folder, stdout to out.txt and stderr to err.txt; its exit status (-1 if killed).
  int sift(const std::string& args) {
    const std::string cmd = std::string("cd '") + dir_.string() + "' && OMP_WAIT_POLICY=passive '" +
                            SIFT_BINARY + "' " + args + " > out.txt 2> err.txt";
    const int raw = std::system(cmd.c_str());
    return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  }
  std::string text(const std::string& name) const {
    std::ifstream in(dir_ / name);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  nlohmann::json json(const std::string& name) const { return nlohmann::json::parse(text(name)); }
  std::filesystem::path dir_;
};

}  // namespace sift::testing
