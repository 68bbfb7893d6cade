// libFuzzer harness for calibration.yml and truth camera.yml (facet::exporter::parse_calibration_yml
// and parse_truth_camera_yml, cv::FileStorage YAML). Both take a path, so each input is written to
// one temporary file per process first.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "facet/exporter/corpus.h"

namespace {

const std::string& temp_path() {
  static const std::string path = [] {
    const char* dir = std::getenv("TMPDIR");
    return std::string(dir != nullptr && *dir != 0 ? dir : "/tmp") + "/facet_fuzz_calib_" +
           std::to_string(static_cast<long>(getpid())) + ".yml";
  }();
  return path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string& path = temp_path();
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) return 0;
  const bool written = std::fwrite(data, 1, size, f) == size;
  std::fclose(f);
  if (!written) return 0;
  facet::exporter::StereoCalibration calib;
  (void)facet::exporter::parse_calibration_yml(path, &calib).to_string();
  facet::exporter::TruthCamera cam;
  (void)facet::exporter::parse_truth_camera_yml(path, &cam).to_string();
  std::remove(path.c_str());
  return 0;
}
