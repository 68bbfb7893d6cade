// libFuzzer harness for the corpus manifest.json and utterances.tsv parsers (the internal
// parse_manifest / parse_utterances behind facet::exporter::Corpus::open and check_corpus).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "corpus_files.h"  // exporter/corpus/src: the parsers Corpus::open uses

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  facet::exporter::CorpusManifest manifest;
  (void)facet::exporter::parse_manifest(text, "manifest.json", &manifest).to_string();
  std::vector<facet::exporter::Utterance> utterances;
  std::vector<facet::exporter::CorpusProblem> problems;
  (void)facet::exporter::parse_utterances(text, "utterances.tsv", &utterances, &problems);
  for (const auto& u : utterances)
    if (u.last_frame < u.first_frame) __builtin_trap();  // the parser promises first <= last
  return 0;
}
