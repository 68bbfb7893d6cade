// The built-in sentences (sentences.h).
#include "sentences.h"

namespace facet::exporter::synth {

const std::vector<std::string>& english_sentences() {
  static const std::vector<std::string> s = {
      "The morning fog rolled slowly over the quiet harbour.",
      "She bought a bright yellow umbrella for the long journey.",
      "Please pass me the butter and the warm bread.",
      "Every puzzle has a simple answer if you look closely.",
      "The old clock on the wall stopped at twenty past nine.",
      "My brother fixed the broken fence behind the garage.",
      "Watching the waves helps me think about the future.",
      "A cool breeze moved through the open window at dusk.",
      "They measured the thickness of the ice before skating.",
      "The children laughed when the puppy chased its own tail.",
      "Thank you for sharing those wonderful photographs with us.",
      "We should leave early to avoid the heavy traffic.",
      "The violin player tuned her strings with great care.",
      "Fresh oranges and peaches were piled high at the market.",
      "He whispered the secret so that nobody else could hear.",
      "The mountain path was steep, narrow and covered with stones.",
      "Our neighbours planted roses along the garden wall.",
      "Five tired hikers reached the shelter before midnight.",
      "A judge must weigh every argument with an open mind.",
      "The museum displays a famous painting of a blue horse.",
      "Could you show me the way to the railway station?",
      "Thunder echoed through the valley after the flash of light.",
      "Small boats were tied to the wooden pier all summer.",
      "I would rather read a good book than watch television.",
      "The chef sliced the vegetables with a very sharp knife.",
      "Measure twice and cut once, my grandfather used to say.",
      "The river flows gently past the village church.",
      "Jazz music filled the smoky room until dawn.",
      "Please choose a shirt that matches your new shoes.",
      "The pilot announced that we would land in ten minutes.",
      "Wild geese fly south when the weather turns cold.",
      "She owes her success to hard work and patience.",
      "A thousand tiny stars appeared above the dark forest.",
      "Both teams played well, but only one could win.",
      "The doctor asked him to breathe deeply and relax.",
      "We watched the sunset from the top of the lighthouse.",
      "Each morning he jogs around the lake with his dog.",
      "The quick brown fox jumps over the lazy dog.",
      "Your voice sounds much clearer on the new telephone.",
      "The library will be closed on Monday for repairs.",
      "Maybe we can visit the zoo when it stops raining.",
      "Heavy boxes of books were moved into the attic.",
      "Few people knew the truth about the missing ring.",
      "The teacher smiled and opened the window wide.",
      "Moths gathered around the lamp on the porch.",
      "Good luck with your exam tomorrow morning.",
  };
  return s;
}

const std::vector<std::string>& mandarin_sentences() {
  static const std::vector<std::string> s = {
      "ni3 hao3, hen3 gao1 xing4 ren4 shi5 ni3.",
      "jin1 tian1 tian1 qi4 fei1 chang2 hao3.",
      "wo3 men5 yi4 qi3 qu4 gong1 yuan2 san4 bu4 ba5.",
      "zhe4 ben3 shu1 fei1 chang2 you3 yi4 si5.",
      "qing3 wen4 huo3 che1 zhan4 zai4 na3 li3?",
      "ta1 mei3 tian1 zao3 shang4 he1 yi4 bei1 cha2.",
      "ming2 tian1 wo3 yao4 qu4 bei3 jing1 kai1 hui4.",
      "xiao3 mao1 zai4 chuang1 hu5 pang2 bian1 shui4 jiao4.",
      "wo3 xi3 huan5 chi1 ma1 ma5 zuo4 de5 jiao3 zi5.",
      "chun1 tian1 lai2 le5, hua1 dou1 kai1 le5.",
      "ni3 ke3 yi3 shuo1 man4 yi4 dian3 ma5?",
      "xue2 xi2 yu3 yan2 xu1 yao4 hen3 duo1 nai4 xin1.",
  };
  return s;
}

}  // namespace facet::exporter::synth
