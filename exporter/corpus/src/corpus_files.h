// Internal: small file-system helpers of the corpus reader (paths, reading whole files).
#pragma once

#include <string>
#include <vector>

#include "facet/exporter/corpus.h"

namespace facet::exporter {

// True for a relative path without "..", backslashes or a leading '/'.
bool is_safe_relative_path(const std::string& p);
std::string join_path(const std::string& a, const std::string& b);
bool file_exists(const std::string& path);
// True when path names a folder (following links).
bool is_directory(const std::string& path);
bool read_text_file(const std::string& path, std::string* out);
// Names of the regular files in `dir` (not recursive), sorted; empty if it does not exist.
std::vector<std::string> list_files(const std::string& dir);
// "%06d" + "." + ext
std::string frame_file_name(uint32_t frame, const std::string& ext);

// Internal parsers shared by Corpus::open and check_corpus.
format::Error parse_manifest(const std::string& text, const std::string& file, CorpusManifest* m);
// Collects every problem in `problems` (may be null); returns the first one as an Error.
format::Error parse_utterances(const std::string& text, const std::string& file,
                               std::vector<Utterance>* out, std::vector<CorpusProblem>* problems);

}  // namespace facet::exporter
