// Parsers and writers of phoneme alignments (facet/alignment.h): HTK .lab and Praat TextGrid.
#include "facet/alignment.h"

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "facet/format/gltf_io.h"

namespace facet {
namespace {

using format::Error;
using format::ErrorCode;

std::string where(std::string_view source, size_t line) {
  std::string s(source);
  s += ':';
  s += std::to_string(line);
  return s;
}

Error fail(ErrorCode code, std::string_view source, size_t line, std::string message) {
  return Error::make(code, std::move(message), where(source, line));
}

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; }

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

// Parses a whole token as a finite double; false if it is not exactly one number.
bool parse_double(std::string_view token, double* out) {
  if (token.empty() || token.size() > 64) return false;
  char buf[65];
  token.copy(buf, token.size());
  buf[token.size()] = '\0';
  char* end = nullptr;
  errno = 0;
  double v = std::strtod(buf, &end);
  if (end != buf + token.size() || errno == ERANGE || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

// Checks the interval rules of alignment.h for the interval about to be appended.
Error check_interval(const std::vector<TimedPhoneme>& so_far, const TimedPhoneme& p,
                     std::string_view source, size_t line) {
  if (p.start_s < 0) return fail(ErrorCode::kInvalidValue, source, line, "negative start time");
  if (p.end_s < p.start_s)
    return fail(ErrorCode::kInvalidValue, source, line,
                "interval ends (" + std::to_string(p.end_s) + " s) before it starts (" +
                    std::to_string(p.start_s) + " s)");
  if (!so_far.empty()) {
    const TimedPhoneme& prev = so_far.back();
    if (p.start_s + kAlignmentTolerance_s < prev.start_s)
      return fail(ErrorCode::kInvalidValue, source, line,
                  "intervals not sorted: starts at " + std::to_string(p.start_s) +
                      " s, before the previous one (" + std::to_string(prev.start_s) + " s)");
    if (p.start_s + kAlignmentTolerance_s < prev.end_s)
      return fail(ErrorCode::kInvalidValue, source, line,
                  "interval [" + std::to_string(p.start_s) + ", " + std::to_string(p.end_s) +
                      "] overlaps the previous one, which ends at " + std::to_string(prev.end_s) +
                      " s");
  }
  return Error{};
}

// --- TextGrid tokenizer: numbers, "strings" ("" escapes a quote), <flags>; labels such as
// `xmin =`, `item [1]:` and `intervals: size =` are skipped, as Praat itself does. ---
struct Token {
  enum Kind { kNumber, kString, kFlag } kind;
  std::string text;
  double number = 0;
  size_t line = 0;
};

// The length of a UTF-8 byte order mark at the start of `text` (3), else 0.
size_t bom_length(std::string_view text) {
  return text.size() >= 3 && static_cast<unsigned char>(text[0]) == 0xEF &&
                 static_cast<unsigned char>(text[1]) == 0xBB && static_cast<unsigned char>(text[2]) == 0xBF
             ? 3
             : 0;
}

// An HTK time token (100 ns units) as seconds. The value must be whole: decimal notation is
// accepted ("1234567.0"), a fraction is not, since a fraction of 100 ns is no HTK time and is
// nearly always a file written in seconds, which would otherwise play as a few microseconds.
Error parse_htk_time(std::string_view token, const char* which, std::string_view source, size_t line,
                     double* seconds) {
  double v = 0;
  if (!parse_double(token, &v))
    return fail(ErrorCode::kInvalidValue, source, line, std::string("malformed ") + which + " time '" + std::string(token) + "'");
  if (v != std::floor(v))
    return fail(ErrorCode::kInvalidValue, source, line,
                std::string(which) + " time '" + std::string(token) +
                    "' is not a whole number of 100 ns units (HTK times; a file in seconds must be "
                    "multiplied by 10000000, or written as a TextGrid)");
  *seconds = v * 1e-7;
  return Error{};
}

Error tokenize_textgrid(std::string_view text, std::string_view source, std::vector<Token>* out) {
  size_t line = 1;
  size_t i = bom_length(text);
  const size_t n = text.size();
  while (i < n) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      ++i;
    } else if (is_space(c) || c == '=' || c == ':' || c == ',') {
      ++i;
    } else if (c == '!') {  // comment to the end of the line
      while (i < n && text[i] != '\n') ++i;
    } else if (c == '[') {
      const size_t start_line = line;
      while (i < n && text[i] != ']') {
        if (text[i] == '\n') ++line;
        ++i;
      }
      if (i >= n) return fail(ErrorCode::kInvalidValue, source, start_line, "unterminated '['");
      ++i;
    } else if (c == '"') {
      const size_t start_line = line;
      std::string s;
      ++i;
      bool closed = false;
      while (i < n) {
        if (text[i] == '"') {
          if (i + 1 < n && text[i + 1] == '"') {
            s += '"';
            i += 2;
            continue;
          }
          ++i;
          closed = true;
          break;
        }
        if (text[i] == '\n') ++line;
        s += text[i++];
      }
      if (!closed) return fail(ErrorCode::kInvalidValue, source, start_line, "unterminated string");
      out->push_back(Token{Token::kString, std::move(s), 0, start_line});
    } else if (c == '<') {
      size_t j = i + 1;
      while (j < n && text[j] != '>' && text[j] != '\n') ++j;
      if (j >= n || text[j] != '>') return fail(ErrorCode::kInvalidValue, source, line, "unterminated '<flag>'");
      out->push_back(Token{Token::kFlag, std::string(text.substr(i + 1, j - i - 1)), 0, line});
      i = j + 1;
    } else if ((c >= '0' && c <= '9') || c == '-' || c == '+' || c == '.') {
      size_t j = i;
      while (j < n && !is_space(text[j]) && text[j] != '!' && text[j] != '"') ++j;
      std::string_view tok = text.substr(i, j - i);
      double v = 0;
      if (!parse_double(tok, &v))
        return fail(ErrorCode::kInvalidValue, source, line, "malformed number '" + std::string(tok) + "'");
      out->push_back(Token{Token::kNumber, std::string(tok), v, line});
      i = j;
    } else if ((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_' || c == '?') {
      while (i < n && ((text[i] >= 'A' && text[i] <= 'Z') || (text[i] >= 'a' && text[i] <= 'z') ||
                       (text[i] >= '0' && text[i] <= '9') || text[i] == '_' || text[i] == '?'))
        ++i;
    } else {
      return fail(ErrorCode::kInvalidValue, source, line,
                  std::string("unexpected character '") + c + "'");
    }
  }
  return Error{};
}

class TokenStream {
 public:
  TokenStream(const std::vector<Token>& t, std::string_view source) : tokens_(t), source_(source) {}
  size_t line() const {
    if (pos_ < tokens_.size()) return tokens_[pos_].line;
    return tokens_.empty() ? 1 : tokens_.back().line;
  }
  bool at_end() const { return pos_ >= tokens_.size(); }
  bool peek_flag() const { return !at_end() && tokens_[pos_].kind == Token::kFlag; }
  Error number(const char* what, double* v, size_t* line_out = nullptr) {
    if (at_end()) return fail(ErrorCode::kTruncated, source_, line(), std::string("file ends; expected ") + what);
    const Token& t = tokens_[pos_];
    if (t.kind != Token::kNumber)
      return fail(ErrorCode::kInvalidValue, source_, t.line,
                  std::string("expected ") + what + " (a number), found '" + t.text + "'");
    *v = t.number;
    if (line_out) *line_out = t.line;
    ++pos_;
    return Error{};
  }
  Error string(const char* what, std::string* s) {
    if (at_end()) return fail(ErrorCode::kTruncated, source_, line(), std::string("file ends; expected ") + what);
    const Token& t = tokens_[pos_];
    if (t.kind != Token::kString)
      return fail(ErrorCode::kInvalidValue, source_, t.line,
                  std::string("expected ") + what + " (a quoted string), found '" + t.text + "'");
    *s = t.text;
    ++pos_;
    return Error{};
  }
  Error count(const char* what, size_t* c) {
    double v = 0;
    size_t l = 0;
    Error e = number(what, &v, &l);
    if (!e.ok()) return e;
    if (v < 0 || v != std::floor(v) || v > 1e7)
      return fail(ErrorCode::kInvalidValue, source_, l, std::string(what) + " must be a non-negative integer");
    *c = static_cast<size_t>(v);
    return Error{};
  }
  void skip() { ++pos_; }

 private:
  const std::vector<Token>& tokens_;
  std::string_view source_;
  size_t pos_ = 0;
};

bool ends_with(std::string_view s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.substr(s.size() - suffix.size()) == suffix;
}

}  // namespace

std::string normalize_phoneme_label(std::string_view label) {
  std::string_view s = trim(label);
  if (s.size() >= 2 && s.front() == '"' && s.back() == '"') s = trim(s.substr(1, s.size() - 2));
  if (s.empty() || s == "sil" || s == "SIL" || s == "sp" || s == "spn" || s == "<eps>" || s == "_" ||
      s == "_:" || s == "_|" || s == "_!" || s == "pau" || s == "#")
    return kSilenceSymbol;
  return std::string(s);
}

format::Error parse_htk_lab(std::string_view text, std::string_view source_name,
                            std::vector<TimedPhoneme>* out, std::vector<uint32_t>* lines) {
  out->clear();
  if (lines) lines->clear();
  std::vector<uint32_t> result_lines;
  std::vector<TimedPhoneme> result;
  size_t line_no = 0;
  size_t pos = bom_length(text);
  while (pos <= text.size()) {
    size_t eol = text.find('\n', pos);
    if (eol == std::string_view::npos) eol = text.size();
    std::string_view line = trim(text.substr(pos, eol - pos));
    ++line_no;
    pos = eol + 1;
    if (line.empty()) {
      if (eol >= text.size()) break;
      continue;
    }
    if (line == "." || line == "///") break;
    // Split into fields.
    std::vector<std::string_view> fields;
    size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && is_space(line[i])) ++i;
      size_t j = i;
      while (j < line.size() && !is_space(line[j])) ++j;
      if (j > i) fields.push_back(line.substr(i, j - i));
      i = j;
    }
    if (fields.size() < 3)
      return fail(ErrorCode::kInvalidValue, source_name, line_no,
                  "expected 'start end label' (times in 100 ns units), found " +
                      std::to_string(fields.size()) + " field(s)");
    TimedPhoneme p;
    Error te = parse_htk_time(fields[0], "start", source_name, line_no, &p.start_s);
    if (te.ok()) te = parse_htk_time(fields[1], "end", source_name, line_no, &p.end_s);
    if (!te.ok()) return te;
    p.symbol = normalize_phoneme_label(fields[2]);
    Error e = check_interval(result, p, source_name, line_no);
    if (!e.ok()) return e;
    result.push_back(std::move(p));
    result_lines.push_back(static_cast<uint32_t>(line_no));
    if (eol >= text.size()) break;
  }
  *out = std::move(result);
  if (lines) *lines = std::move(result_lines);
  return Error{};
}

format::Error parse_textgrid(std::string_view text, std::string_view source_name,
                             std::vector<TimedPhoneme>* out, std::string_view tier_name,
                             std::vector<uint32_t>* lines) {
  out->clear();
  if (lines) lines->clear();
  std::vector<Token> tokens;
  Error e = tokenize_textgrid(text, source_name, &tokens);
  if (!e.ok()) return e;
  TokenStream ts(tokens, source_name);
  std::string file_type, object_class;
  if (!(e = ts.string("the file type \"ooTextFile\"", &file_type)).ok()) return e;
  if (file_type != "ooTextFile")
    return fail(ErrorCode::kInvalidValue, source_name, 1, "not a Praat text file (file type '" + file_type + "')");
  if (!(e = ts.string("the object class \"TextGrid\"", &object_class)).ok()) return e;
  if (object_class != "TextGrid")
    return fail(ErrorCode::kInvalidValue, source_name, 2, "object class is '" + object_class + "', not 'TextGrid'");
  double xmin = 0, xmax = 0;
  if (!(e = ts.number("xmin", &xmin)).ok()) return e;
  if (!(e = ts.number("xmax", &xmax)).ok()) return e;
  size_t tier_count = 0;
  if (ts.peek_flag()) {
    ts.skip();  // <exists> / <absent>
  }
  if (!ts.at_end() && !(e = ts.count("the tier count", &tier_count)).ok()) return e;

  bool found = false;
  std::vector<TimedPhoneme> result, fallback;
  std::vector<uint32_t> result_lines, fallback_lines;
  bool fallback_found = false;
  for (size_t t = 0; t < tier_count; ++t) {
    std::string tier_class, name;
    if (!(e = ts.string("a tier class", &tier_class)).ok()) return e;
    const size_t tier_line = ts.line();
    if (!(e = ts.string("a tier name", &name)).ok()) return e;
    double txmin = 0, txmax = 0;
    if (!(e = ts.number("tier xmin", &txmin)).ok()) return e;
    if (!(e = ts.number("tier xmax", &txmax)).ok()) return e;
    size_t count = 0;
    if (!(e = ts.count("the interval count", &count)).ok()) return e;
    const bool interval_tier = tier_class == "IntervalTier";
    if (!interval_tier && tier_class != "TextTier")
      return fail(ErrorCode::kInvalidValue, source_name, tier_line, "unknown tier class '" + tier_class + "'");
    const bool wanted = interval_tier && name == tier_name;
    const bool maybe_fallback = interval_tier && tier_name == "phones" && ends_with(name, " - phones");
    std::vector<TimedPhoneme> tier;
    std::vector<uint32_t> tier_lines;
    for (size_t k = 0; k < count; ++k) {
      TimedPhoneme p;
      std::string label;
      size_t line = 0;
      if (interval_tier) {
        if (!(e = ts.number("interval xmin", &p.start_s, &line)).ok()) return e;
        if (!(e = ts.number("interval xmax", &p.end_s)).ok()) return e;
      } else {
        if (!(e = ts.number("point time", &p.start_s, &line)).ok()) return e;
        p.end_s = p.start_s;
      }
      if (!(e = ts.string("an interval text", &label)).ok()) return e;
      if (wanted || maybe_fallback) {
        p.symbol = normalize_phoneme_label(label);
        if (!(e = check_interval(tier, p, source_name, line)).ok()) return e;
        tier.push_back(std::move(p));
        tier_lines.push_back(static_cast<uint32_t>(line));
      }
    }
    if (wanted && !found) {
      result = std::move(tier);
      result_lines = std::move(tier_lines);
      found = true;
    } else if (maybe_fallback && !fallback_found) {
      fallback = std::move(tier);
      fallback_lines = std::move(tier_lines);
      fallback_found = true;
    }
  }
  if (!found && fallback_found) {
    result = std::move(fallback);
    result_lines = std::move(fallback_lines);
    found = true;
  }
  if (!found)
    return fail(ErrorCode::kMissingProperty, source_name, 1,
                "no IntervalTier named '" + std::string(tier_name) + "'");
  *out = std::move(result);
  if (lines) *lines = std::move(result_lines);
  return Error{};
}

format::Error parse_alignment_file(const std::string& path, std::vector<TimedPhoneme>* out,
                                   std::vector<uint32_t>* lines) {
  out->clear();
  if (lines) lines->clear();
  const bool lab = ends_with(path, ".lab");
  const bool textgrid = ends_with(path, ".TextGrid") || ends_with(path, ".textgrid");
  if (!lab && !textgrid)
    return Error::make(ErrorCode::kInvalidArgument, "not a .lab or .TextGrid file", path);
  // A regular file only (a directory reads as nothing, a device such as /dev/zero never ends).
  std::vector<uint8_t> bytes;
  const Error re = format::read_file_bytes(path, kMaxAlignmentFileBytes, "64 MiB alignment", &bytes);
  if (!re.ok()) return re;
  const std::string text(bytes.begin(), bytes.end());
  return lab ? parse_htk_lab(text, path, out, lines) : parse_textgrid(text, path, out, "phones", lines);
}

std::string write_htk_lab(const std::vector<TimedPhoneme>& phonemes) {
  std::string s;
  char buf[64];
  for (const TimedPhoneme& p : phonemes) {
    std::snprintf(buf, sizeof buf, "%lld %lld ", static_cast<long long>(std::llround(p.start_s * 1e7)),
                  static_cast<long long>(std::llround(p.end_s * 1e7)));
    s += buf;
    s += p.symbol.empty() ? std::string(kSilenceSymbol) : p.symbol;
    s += '\n';
  }
  return s;
}

std::string write_textgrid(const std::vector<TimedPhoneme>& phonemes, double total_s) {
  // Fill gaps (and the span up to total_s) with empty intervals, as Praat requires a tier to be
  // covered without holes.
  std::vector<TimedPhoneme> full;
  double t = 0;
  for (const TimedPhoneme& p : phonemes) {
    if (p.start_s > t + 1e-9) full.push_back(TimedPhoneme{"", t, p.start_s});
    full.push_back(p);
    t = p.end_s;
  }
  if (total_s < 0) total_s = t;
  if (total_s > t + 1e-9) full.push_back(TimedPhoneme{"", t, total_s});
  auto quote = [](const std::string& s) {
    std::string q = "\"";
    for (char c : s) {
      if (c == '"') q += '"';
      q += c;
    }
    return q + "\"";
  };
  auto num = [](double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.6f", v);
    return std::string(buf);
  };
  std::string s;
  s += "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n\n";
  s += "xmin = 0 \nxmax = " + num(total_s) + " \ntiers? <exists> \nsize = 1 \nitem []: \n";
  s += "    item [1]:\n        class = \"IntervalTier\" \n        name = \"phones\" \n";
  s += "        xmin = 0 \n        xmax = " + num(total_s) + " \n";
  s += "        intervals: size = " + std::to_string(full.size()) + " \n";
  for (size_t i = 0; i < full.size(); ++i) {
    s += "        intervals [" + std::to_string(i + 1) + "]:\n";
    s += "            xmin = " + num(full[i].start_s) + " \n";
    s += "            xmax = " + num(full[i].end_s) + " \n";
    s += "            text = " + quote(full[i].symbol) + " \n";
  }
  return s;
}

}  // namespace facet
