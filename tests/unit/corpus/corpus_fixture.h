// A small, valid, hand-written corpus in a fresh temporary folder, and helpers to damage it.
#pragma once

#include <string>
#include <vector>

#include "facet/exporter/corpus.h"

namespace facet::exporter::testing {

// Frames 64x48 (view 0) and 64x48 (view 1), 25 fps, 10 frames, two utterances (frames 0-4 and
// 5-9), landmarks for every frame, .lab and TextGrid alignments, WAV audio, calibration.yml, two
// chessboard pairs and a truth/ folder with 10 truth frames and one novel view.
class MiniCorpus {
 public:
  explicit MiniCorpus(const std::string& name);
  ~MiniCorpus();
  const std::string& dir() const { return dir_; }
  std::string path(const std::string& rel) const { return dir_ + "/" + rel; }
  void write(const std::string& rel, const std::string& text) const;
  std::string read(const std::string& rel) const;
  void remove(const std::string& rel) const;
  // Writes a solid-colour frame of the given size at `rel`.
  void write_image(const std::string& rel, int width, int height) const;
  // The checker's problems ("file:line: message" strings) and exit status.
  int check(std::vector<std::string>* problems, bool decode = true) const;

 private:
  std::string dir_;
};

// True when some problem string starts with `prefix` and contains `fragment`.
bool has_problem(const std::vector<std::string>& problems, const std::string& prefix, const std::string& fragment);
std::string join(const std::vector<std::string>& problems);

}  // namespace facet::exporter::testing
