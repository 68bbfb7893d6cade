// The hand-written test corpus (corpus_fixture.h).
#include "corpus_fixture.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

namespace facet::exporter::testing {
namespace {

namespace fs = std::filesystem;

std::string wav_bytes(uint32_t samples, uint32_t rate) {
  std::string b;
  auto u32 = [&b](uint32_t v) {
    for (int i = 0; i < 4; ++i) b.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
  };
  auto u16 = [&b](uint32_t v) {
    b.push_back(static_cast<char>(v & 0xff));
    b.push_back(static_cast<char>((v >> 8) & 0xff));
  };
  b += "RIFF";
  u32(36 + samples * 2);
  b += "WAVEfmt ";
  u32(16);
  u16(1);
  u16(1);
  u32(rate);
  u32(rate * 2);
  u16(2);
  u16(16);
  b += "data";
  u32(samples * 2);
  b.append(samples * 2, '\0');
  return b;
}

std::string pts_file(double dx) {
  std::string s = "version: 1\nn_points:  68\n{\n";
  char buf[64];
  for (int k = 0; k < 68; ++k) {
    std::snprintf(buf, sizeof buf, "%.3f %.3f %d\n", 10.0 + dx + (k % 10) * 4.0, 8.0 + (k / 10) * 4.0, k < 60 ? 1 : 0);
    s += buf;
  }
  return s + "}\n";
}

std::string matrix(const char* name, int rows, int cols, const std::vector<double>& v) {
  std::ostringstream s;
  s.precision(17);
  s << name << ": !!opencv-matrix\n   rows: " << rows << "\n   cols: " << cols << "\n   dt: d\n   data: [ ";
  for (size_t i = 0; i < v.size(); ++i) s << v[i] << (i + 1 < v.size() ? ", " : " ]\n");
  return s.str();
}

std::string camera_yml(double yaw) {
  return "%YAML:1.0\n---\nname: \"cam\"\nyaw_deg: " + std::to_string(yaw) + "\nimage_size: [ 64, 48 ]\n" +
         matrix("K", 3, 3, {100, 0, 32, 0, 100, 24, 0, 0, 1}) + matrix("D", 1, 5, {0, 0, 0, 0, 0}) +
         matrix("R", 3, 3, {1, 0, 0, 0, -1, 0, 0, 0, -1}) + matrix("t", 3, 1, {0, 0, 0.8});
}

}  // namespace

MiniCorpus::MiniCorpus(const std::string& name) {
  dir_ = (fs::temp_directory_path() / ("facet_corpus_test_" + name + "_" + std::to_string(::getpid()))).string();
  fs::remove_all(dir_);
  for (const char* d : {"frames/view0", "frames/view1", "landmarks/view0", "landmarks/view1", "alignments", "audio",
                        "chessboard/view0", "chessboard/view1", "truth/novel/u2_yaw30"})
    fs::create_directories(fs::path(dir_) / d);
  write("manifest.json", R"({
  "format": "facet-corpus",
  "format_version": 1,
  "subject": "test subject",
  "generator": "hand-written test fixture",
  "frame_rate_hz": 25,
  "frame_count": 10,
  "image_format": "png",
  "language": "en",
  "landmark_markup": "ibug68",
  "phoneme_set": "espeak-ng",
  "views": [
    {"name": "frontal", "frames": "frames/view0", "landmarks": "landmarks/view0", "width_px": 64, "height_px": 48, "yaw_deg": 0},
    {"name": "half_profile", "frames": "frames/view1", "landmarks": "landmarks/view1", "width_px": 64, "height_px": 48, "yaw_deg": 45}
  ],
  "calibration": "calibration.yml",
  "chessboard": {"dir": "chessboard", "inner_corners": [9, 6], "square_m": 0.025},
  "utterances": "utterances.tsv",
  "alignments": "alignments",
  "truth": "truth"
}
)");
  write("utterances.tsv",
        "id\tfirst_frame\tlast_frame\taudio\ttext\n"
        "u1\t0\t4\taudio/u1.wav\tHello there.\n"
        "# a comment line\n"
        "u2\t5\t9\t-\tSee you.\n");
  write("alignments/u1.lab", "0 500000 sil\n500000 1200000 h\n1200000 1600000 @\n1600000 2000000 l\n");
  write("alignments/u1.TextGrid",
        "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n\nxmin = 0\nxmax = 0.2\ntiers? <exists>\nsize = 1\n"
        "item []:\n    item [1]:\n        class = \"IntervalTier\"\n        name = \"phones\"\n        xmin = 0\n"
        "        xmax = 0.2\n        intervals: size = 2\n        intervals [1]:\n            xmin = 0\n"
        "            xmax = 0.1\n            text = \"\"\n        intervals [2]:\n            xmin = 0.1\n"
        "            xmax = 0.2\n            text = \"oU\"\n");
  write("alignments/u2.lab", "0 1000000 s\n1000000 2000000 i:\n");
  write("audio/u1.wav", wav_bytes(1600, 8000));
  for (int f = 0; f < 10; ++f) {
    char name[32];
    std::snprintf(name, sizeof name, "%06d", f);
    for (int v = 0; v < 2; ++v) {
      write_image("frames/view" + std::to_string(v) + "/" + name + ".png", 64, 48);
      write("landmarks/view" + std::to_string(v) + "/" + name + ".pts", pts_file(v + 0.25 * f));
    }
  }
  write("calibration.yml", "%YAML:1.0\n---\nimage_size1: [ 64, 48 ]\nimage_size2: [ 64, 48 ]\n" +
                               matrix("K1", 3, 3, {100, 0, 31.5, 0, 100, 23.5, 0, 0, 1}) +
                               matrix("D1", 1, 5, {0, 0, 0, 0, 0}) +
                               matrix("K2", 3, 3, {100, 0, 31.5, 0, 100, 23.5, 0, 0, 1}) +
                               matrix("D2", 1, 5, {0, 0, 0, 0, 0}) +
                               matrix("R", 3, 3, {0.70710678118654757, 0, -0.70710678118654757, 0, 1, 0,
                                                  0.70710678118654757, 0, 0.70710678118654757}) +
                               matrix("T", 3, 1, {0.56568542494923801, 0, 0.23431457505076199}) + "rms_px: 0.25\n");
  for (const char* n : {"01.png", "02.png"})
    for (int v = 0; v < 2; ++v) write_image("chessboard/view" + std::to_string(v) + "/" + n, 64, 48);
  write("truth/camera_view0.yml", camera_yml(0));
  write("truth/camera_view1.yml", camera_yml(45));
  std::string csv = "frame,yaw_rad,pitch_rad,roll_rad,tx_m,ty_m,tz_m,jaw_open,lip_round,lip_spread,lip_closure,"
                    "tongue_height,tongue_protrusion,teeth_show";
  for (int k = 0; k < 68; ++k) csv += ",x" + std::to_string(k) + ",y" + std::to_string(k) + ",z" + std::to_string(k);
  csv += "\n";
  for (int f = 0; f < 10; ++f) {
    csv += std::to_string(f) + ",0.01,0.02,0.03,0.001,0.002,0.003,0.5,0.1,0.2,0.3,0.4,0.5,0.6";
    for (int k = 0; k < 68; ++k) csv += "," + std::to_string(0.001 * k) + ",0.02,0.09";
    csv += "\n";
  }
  write("truth/frames.csv", csv);
  write("truth/novel_views.tsv",
        "utterance\tyaw_deg\tcamera\tframes\tfirst_frame\tlast_frame\n"
        "u2\t30\ttruth/novel/u2_yaw30/camera.yml\ttruth/novel/u2_yaw30\t5\t9\n");
  write("truth/novel/u2_yaw30/camera.yml", camera_yml(30));
  for (int f = 5; f <= 9; ++f) write_image("truth/novel/u2_yaw30/00000" + std::to_string(f) + ".png", 64, 48);
}

MiniCorpus::~MiniCorpus() {
  std::error_code ec;
  fs::remove_all(dir_, ec);
}

void MiniCorpus::write(const std::string& rel, const std::string& text) const {
  std::ofstream out(path(rel), std::ios::binary | std::ios::trunc);
  out << text;
}

std::string MiniCorpus::read(const std::string& rel) const {
  std::ifstream in(path(rel), std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void MiniCorpus::remove(const std::string& rel) const {
  std::error_code ec;
  fs::remove_all(path(rel), ec);
}

void MiniCorpus::write_image(const std::string& rel, int width, int height) const {
  cv::Mat m(height, width, CV_8UC3, cv::Scalar(90, 120, 150));
  cv::imwrite(path(rel), m);
}

int MiniCorpus::check(std::vector<std::string>* problems, bool decode) const {
  CheckOptions options;
  options.decode_images = decode;
  std::vector<CorpusProblem> found;
  const int rc = check_corpus(dir_, options, &found);
  problems->clear();
  for (const CorpusProblem& p : found) problems->push_back(p.to_string());
  return rc;
}

bool has_problem(const std::vector<std::string>& problems, const std::string& prefix, const std::string& fragment) {
  for (const std::string& p : problems)
    if (p.rfind(prefix, 0) == 0 && p.find(fragment) != std::string::npos) return true;
  return false;
}

std::string join(const std::vector<std::string>& problems) {
  std::string s;
  for (const std::string& p : problems) s += p + "\n";
  return s;
}

}  // namespace facet::exporter::testing
