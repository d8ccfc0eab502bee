// A headless renderer and a workbench on it, shared by the workbench tests.
#pragma once

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <memory>
#include <string>

#include "felis/ui/renderer.hpp"
#include "felis/workbench/workbench.hpp"

namespace felis::workbench::testing {

inline std::filesystem::path source_dir() {
  return FELIS_SOURCE_DIR;
}

// A fresh, empty directory for one test's files.
inline std::filesystem::path scratch_dir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("felis-workbench-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

class WorkbenchFixture : public ::testing::Test {
 protected:
  void SetUp() override {
    ui::RendererOptions options;
    options.backend.kind = ui::BackendKind::kHeadless;
    options.backend.width = 1280;
    options.backend.height = 800;
    renderer = std::make_unique<ui::Renderer>(options);
    WorkbenchOptions wb;
    wb.presets_dir = source_dir() / "sessions";
    bench = std::make_unique<Workbench>(*renderer, wb);
  }
  void TearDown() override {
    bench.reset();
    renderer.reset();
  }
  void frames(int n) {
    for (int i = 0; i < n; ++i) {
      bench->frame();
      bench->end_frame();
    }
  }

  std::unique_ptr<ui::Renderer> renderer;
  std::unique_ptr<Workbench> bench;
};

}  // namespace felis::workbench::testing
