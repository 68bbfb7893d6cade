// facet::text::speak: the phoneme list's shape (contiguous, sorted, on the audio's clock), its
// symbols (mnemonics only, never espeak-ng's language-switch markers) and the errors it names.
#include <gtest/gtest.h>

#include <string>

#include "facet/text.h"

namespace {

// Checks what text.h promises of every Speech and returns the symbols, space separated.
std::string checked_symbols(const facet::text::Speech& s) {
  EXPECT_GT(s.sample_rate_hz, 0u);
  EXPECT_FALSE(s.phonemes.empty());
  std::string symbols;
  double t = 0;
  for (const facet::TimedPhoneme& p : s.phonemes) {
    EXPECT_NEAR(p.start_s, t, 1e-9) << p.symbol;
    EXPECT_GT(p.end_s, p.start_s) << p.symbol;
    EXPECT_FALSE(p.symbol.empty());
    EXPECT_NE(p.symbol.front(), '(') << "a language-switch marker came out as a phoneme: " << p.symbol;
    t = p.end_s;
    symbols += p.symbol + " ";
  }
  if (!s.phonemes.empty()) {
    EXPECT_NEAR(s.phonemes.back().end_s, s.duration_s(), 1e-9);
    EXPECT_EQ(s.phonemes.front().symbol, facet::kSilenceSymbol);   // the lead silence
  }
  return symbols;
}

TEST(Text, EnglishIsContiguousPhonemesOnTheAudiosClock) {
  facet::text::Speech s;
  const facet::format::Error e = facet::text::speak("Hello world.", facet::text::kVoiceEnglish, &s);
  ASSERT_TRUE(e.ok()) << e.to_string();
  const std::string symbols = checked_symbols(s);
  EXPECT_NE(symbols.find("h "), std::string::npos) << symbols;
  EXPECT_NE(symbols.find("l "), std::string::npos) << symbols;
  EXPECT_GT(s.duration_s(), 0.6);   // two words and 0.4 s of added silence
}

// A Mandarin voice meeting English words switches to an English voice for them; espeak-ng names
// the switch as a phoneme event "(en)" and the switch back "(cmn)". Those are markers, not
// sounds: the English words' own phonemes must come out, the markers not.
TEST(Text, LanguageSwitchMarkersAreNotPhonemes) {
  for (const char* text : {"\xe4\xbd\xa0\xe5\xa5\xbd hello world \xe4\xbd\xa0\xe5\xa5\xbd", "ni3 hao3 hello"}) {
    facet::text::Speech s;
    const facet::format::Error e = facet::text::speak(text, facet::text::kVoiceMandarin, &s);
    ASSERT_TRUE(e.ok()) << e.to_string();
    const std::string symbols = checked_symbols(s);
    EXPECT_EQ(symbols.find('('), std::string::npos) << text << ": " << symbols;
    EXPECT_GE(s.phonemes.size(), 8u) << text << ": " << symbols;
  }
}

TEST(Text, ErrorsSayWhatIsWrong) {
  facet::text::Speech s;
  EXPECT_EQ(facet::text::speak("", facet::text::kVoiceEnglish, &s).code, facet::format::ErrorCode::kInvalidArgument);
  EXPECT_EQ(facet::text::speak("hello", "no-such-voice-xx", &s).code, facet::format::ErrorCode::kInvalidValue);
  EXPECT_TRUE(s.phonemes.empty());
}

TEST(Text, WavHasAHeaderAndTheSamples) {
  const std::vector<int16_t> samples = {0, 1000, -1000, 32767};
  const std::vector<uint8_t> wav = facet::text::encode_wav(samples, 22050);
  ASSERT_EQ(wav.size(), 44u + 2 * samples.size());
  EXPECT_EQ(std::string(wav.begin(), wav.begin() + 4), "RIFF");
  EXPECT_EQ(std::string(wav.begin() + 8, wav.begin() + 12), "WAVE");
  EXPECT_EQ(wav[44 + 2], 1000 & 0xff);   // little endian
  EXPECT_EQ(wav[44 + 7], 0x7f);
}

}  // namespace
