#pragma once
// A fresh, empty temporary folder per test, removed afterwards (tests may run in parallel).
#include <filesystem>
#include <gtest/gtest.h>
#include <string>
#include <unistd.h>

namespace lbmix::coupling::test {

class TempDir {
public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ =
        std::filesystem::temp_directory_path() / ("lbmix_coupling_" + std::string(info->test_suite_name()) +
                                                  "_" + info->name() + "_" + std::to_string(::getpid()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }

private:
  std::filesystem::path path_;
};

} // namespace lbmix::coupling::test
