// Per-process scratch paths for tests: the pid in the name, so that test runs in parallel (ctest -j, several
// worktrees on one machine) never write, read or lock each other's files.
#pragma once
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

inline std::string scratch_dir(const std::string& name) {
  return testing::TempDir() + "/densus_" + std::to_string(::getpid()) + "_" + name;
}

// scratch_dir(name), emptied and created.
inline std::filesystem::path fresh_scratch_dir(const std::string& name) {
  const std::filesystem::path d = scratch_dir(name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}
