// The tiny synthetic benchmark and its slice-3 map, rendered and built once
// per test executable (the real COLMAP runs here, about 20 s).
#pragma once

#include <filesystem>
#include <optional>

#include <gtest/gtest.h>

#include "dataset/synth/synth.h"
#include "mapping/map_builder.h"
#include "support/temp_dir.h"

namespace proca {

class TinyMapTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (report_) return;  // shared by every suite of the executable
    SynthOptions o;
    o.preset = "tiny";
    o.seed = 3;
    o.out = Dataset();
    RenderSyntheticBenchmark(o);
    MapBuildOptions mo;
    mo.out = MapDir();
    report_ = BuildMap(MapInputFromCmuSlice(Dataset(), 3), mo);
  }
  static std::filesystem::path Dataset() { return Dir().path() / "tiny"; }
  static std::filesystem::path MapDir() { return Dir().path() / "map3"; }
  static const MapBuildReport& Report() { return *report_; }

 private:
  // Destroyed at exit, which removes the folder.
  static testing::TempDir& Dir() {
    static testing::TempDir dir;
    return dir;
  }
  inline static std::optional<MapBuildReport> report_;
};

}  // namespace proca
