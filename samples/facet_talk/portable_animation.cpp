// write_portable_animation (portable_animation.h).
#include "portable_animation.h"

#include <fstream>
#include <iterator>
#include <vector>

#include "facet/format/animation.h"
#include "frame_sink.h"

namespace facet::samples {

bool write_portable_animation(const std::string& asset_path, const Avatar& avatar, const Trajectory& traj,
                              const std::string& name, const std::string& out_path, std::string* problem) {
  std::ifstream in(asset_path, std::ios::binary);
  const std::vector<uint8_t> glb((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in.good() && !in.eof()) {
    *problem = "cannot read " + asset_path + " again";
    return false;
  }
  const uint32_t K = avatar.shape_mode_count(), N = avatar.prototype_count();
  format::MorphAnimation anim;
  anim.name = name;
  anim.morph_target_count = K;
  anim.texture_weight_count = N;
  std::vector<float> params(avatar.parameter_count());
  for (uint32_t f = 0; f < traj.frame_count(); ++f) {
    const double t = f / traj.frame_rate_hz();
    if (traj.sample(t, params) != Status::kOk) {
      *problem = "sampling the trajectory failed";
      return false;
    }
    anim.times_s.push_back(static_cast<float>(t));
    anim.morph_weights.insert(anim.morph_weights.end(), params.begin(), params.begin() + K);
    anim.texture_weights.insert(anim.texture_weights.end(), params.begin() + K, params.end());
  }
  std::vector<uint8_t> out;
  const format::Error err = format::add_morph_weight_animation(glb, anim, &out);
  if (!err.ok()) {
    *problem = "writing the glTF animation failed: " + err.to_string();
    return false;
  }
  return write_file(out_path, out.data(), out.size(), problem);
}

}  // namespace facet::samples
