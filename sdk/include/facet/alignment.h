// facet/alignment.h — phoneme alignments as forced aligners write them: HTK label files (.lab)
// and Praat TextGrids (the "phones" tier of the Montreal Forced Aligner), parsed into timed
// phonemes.
//
// The runtime plans a speech trajectory from such a list, and the exporter's corpus reader uses the
// same parsers for its training alignments. Parsing is a pure function of the bytes: no I/O besides
// the `_file` convenience wrappers, no exceptions, no global state; safe on untrusted input.
//
//   std::vector<facet::TimedPhoneme> phones;
//   facet::format::Error err = facet::parse_alignment_file("utt001.TextGrid", &phones);
//   if (!err.ok()) std::fprintf(stderr, "%s: %s\n", err.pointer.c_str(), err.message.c_str());
//   for (const auto& p : phones) use(p.symbol, p.start_s, p.end_s);
//
// Symbols are kept exactly as written (case and stress digits included), except that the empty
// label and the aligners' silence labels ("sil", "sp", "spn", "SIL", "<eps>", "_", "_:", "_|",
// "pau") become kSilenceSymbol ("sil"). Which symbols are valid is not decided here: Facet corpora
// use espeak-ng phoneme mnemonics (see docs/corpus-format.md); ARPAbet from MFA is mapped by the
// exporter's inventory.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "facet/format/error.h"

namespace facet {

// The silence symbol of every Facet phoneme list.
constexpr const char* kSilenceSymbol = "sil";

// One phoneme with its interval in seconds from the start of the utterance (its audio).
struct TimedPhoneme {
  std::string symbol;   // espeak-ng mnemonic, ARPAbet, or "sil"
  double start_s = 0;   // inclusive
  double end_s = 0;     // exclusive, end_s >= start_s
};

// Rules the parsers enforce on the interval list (each failure is an error with file:line):
// start_s <= end_s for every interval, intervals sorted by start, no overlap beyond
// kAlignmentTolerance_s. Gaps are allowed (the caller may treat them as silence).
constexpr double kAlignmentTolerance_s = 1e-4;

// Parses an HTK label file (UTF-8, optional BOM): one interval per line, "start end label
// [score...]", start and end in HTK units of 100 ns: whole numbers ("1234567.0" is accepted, a
// fraction such as "0.25" is an error, since it is nearly always a file in seconds). Blank lines are skipped; a line
// "." or "///" (HTK multi-level separators) ends the first level, the rest is ignored.
// `source_name` is used in error pointers ("name:line"). On error *out is left empty.
// Thread safety: reentrant.
// `lines` (may be null) receives the 1-based line of each returned interval.
format::Error parse_htk_lab(std::string_view text, std::string_view source_name,
                            std::vector<TimedPhoneme>* out, std::vector<uint32_t>* lines = nullptr);

// Parses a Praat TextGrid (long "ooTextFile" form or the short form, UTF-8, optional BOM) and
// returns the intervals of the IntervalTier named `tier_name` (MFA writes "phones"; when the named
// tier is absent and tier_name is "phones", a tier whose name ends in " - phones" (MFA's
// multi-speaker form) is taken). Times are in seconds. Errors name the line. On error *out is empty.
// Thread safety: reentrant.
// `lines` (may be null) receives the line of each interval's xmin.
format::Error parse_textgrid(std::string_view text, std::string_view source_name,
                             std::vector<TimedPhoneme>* out, std::string_view tier_name = "phones",
                             std::vector<uint32_t>* lines = nullptr);

// The largest alignment file parse_alignment_file reads (64 MiB: hours of phonemes).
constexpr uint64_t kMaxAlignmentFileBytes = uint64_t{64} << 20;

// Reads a file and dispatches on its extension: ".lab" -> parse_htk_lab, ".TextGrid"/".textgrid"
// -> parse_textgrid (tier "phones"). Error kIoError if the file cannot be read or is not a regular
// file (a directory, a device), kLimitExceeded over kMaxAlignmentFileBytes, kInvalidArgument for
// another extension. Thread safety: reentrant.
format::Error parse_alignment_file(const std::string& path, std::vector<TimedPhoneme>* out,
                                   std::vector<uint32_t>* lines = nullptr);

// Writers of the same formats (used by the synthetic subject and tests). The .lab writer uses
// integer 100-ns units; the TextGrid writer the long text form with one IntervalTier "phones"
// spanning [0, total_s] (total_s < 0: the last interval's end). Gaps are written as empty labels.
std::string write_htk_lab(const std::vector<TimedPhoneme>& phonemes);
std::string write_textgrid(const std::vector<TimedPhoneme>& phonemes, double total_s = -1.0);

// Normalizes a label: aligner silence labels become kSilenceSymbol, surrounding whitespace and
// quotes are stripped, everything else is returned unchanged.
std::string normalize_phoneme_label(std::string_view label);

}  // namespace facet
