// A fit file records its data sources relative to itself (calibration/fit_file.hpp): no machine path, and
// a fit moved with its data still names them.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "sift/calibration/fit_file.hpp"

namespace {

namespace fs = std::filesystem;

class FitSources : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("sift-fit-sources-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "study" / "summaries");
    fs::create_directories(dir_ / "study" / "fits");
    std::ofstream(dir_ / "study" / "summaries" / "base-seed1.json") << "{}";
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

std::string source_written(const std::string& source, const std::string& fit_path) {
  sift::calibration::FitResult fit;
  fit.model = "geometric-constant";
  sift::calibration::DesignData d;
  d.name = "base";
  d.source = source;
  return sift::calibration::fit_file_json(fit, {d}, fit_path)["data"][0]["source"].get<std::string>();
}

TEST_F(FitSources, AbsoluteSourceWrittenRelativeToTheFitFile) {
  const std::string abs = (dir_ / "study" / "summaries" / "base-seed1.json").string();
  ASSERT_TRUE(fs::path(abs).is_absolute());
  EXPECT_EQ(source_written(abs, (dir_ / "study" / "fits" / "shape-constant.json").string()),
            "../summaries/base-seed1.json");
  // A fit beside its data, and one given by a path with ".." in it.
  EXPECT_EQ(source_written(abs, (dir_ / "study" / "summaries" / "f.json").string()), "base-seed1.json");
  EXPECT_EQ(source_written(abs, (dir_ / "study" / "fits" / ".." / "f.json").string()),
            "summaries/base-seed1.json");
}

TEST_F(FitSources, RelativeSourceResolvedFromTheWorkingDirectory) {
  const fs::path cwd = fs::current_path();
  fs::current_path(dir_);
  const std::string got = source_written("study/summaries/base-seed1.json", "study/fits/f.json");
  const std::string bare = source_written("study/summaries/base-seed1.json", "f.json");
  fs::current_path(cwd);
  EXPECT_EQ(got, "../summaries/base-seed1.json");
  EXPECT_EQ(bare, "study/summaries/base-seed1.json");
}

TEST_F(FitSources, WhatIsNotAFileIsKeptAsGiven) {
  EXPECT_EQ(source_written("DataFrame row 3", (dir_ / "f.json").string()), "DataFrame row 3");
  EXPECT_EQ(source_written("/no/such/file.json", (dir_ / "f.json").string()), "/no/such/file.json");
  // Without the fit's path (callers that do not write a file) every source is as given.
  const std::string abs = (dir_ / "study" / "summaries" / "base-seed1.json").string();
  EXPECT_EQ(source_written(abs, ""), abs);
}

TEST(CommittedFits, RecordTheirSourcesRelativeToThemselves) {
  // Every fit file on main (data/**/fits/*.json): each source is relative and names a file that is there.
  int fits = 0;
  for (const auto& e : fs::recursive_directory_iterator(fs::path(SIFT_SOURCE_DIR) / "data")) {
    if (!e.is_regular_file() || e.path().extension() != ".json" ||
        e.path().parent_path().filename() != "fits")
      continue;
    const auto j = nlohmann::json::parse(std::ifstream(e.path()));
    if (!j.contains("data")) continue;  // a study's fits/summary.json
    ++fits;
    for (const auto& d : j["data"]) {
      const std::string source = d["source"].get<std::string>();
      EXPECT_FALSE(fs::path(source).is_absolute()) << e.path() << ": " << source;
      EXPECT_TRUE(fs::is_regular_file(e.path().parent_path() / source)) << e.path() << ": " << source;
    }
  }
  EXPECT_GT(fits, 0);
}

}  // namespace
