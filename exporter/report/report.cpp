// The export report (issue: "Report"): report.json and PNG figures.
#include "facet/exporter/report.h"

#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace facet::exporter {

long peak_rss_kb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

std::string report_json(const ExportReport& r) {
  using nlohmann::json;
  json j;
  j["corpus"] = r.corpus;
  j["output"] = r.output;
  j["calibration"] = {{"source", r.calibration_source},
                      {"rms_px", r.calibration_rms_px},
                      {"chessboard_rms_px", r.chessboard_rms_px},
                      {"chessboard_pairs", r.chessboard_pairs}};
  j["frames"] = {{"total", r.frame_count},           {"training", r.training_frames},
                 {"held_out", r.held_out_frames},     {"utterances", r.utterances},
                 {"held_out_utterances", r.held_out_utterances}, {"reference_frame", r.reference_frame}};
  j["texture_space"] = {{"components", r.texture_components},
                        {"sample_dimension", r.texture_dimension},
                        {"variance_kept", r.texture_components > 0 && static_cast<size_t>(r.texture_components) <= r.texture_cumulative.size()
                                              ? r.texture_cumulative[static_cast<size_t>(r.texture_components - 1)] : 0.0},
                        {"cumulative_variance", r.texture_cumulative},
                        {"prototype_frames", r.prototype_frames}};
  j["pdm"] = {{"modes", r.pdm_modes},
              {"vertices", r.pdm_vertices},
              {"outer_eye_distance_m", r.outer_eye_distance_m},
              {"variance_kept", r.pdm_modes > 0 && static_cast<size_t>(r.pdm_modes) <= r.pdm_cumulative.size()
                                    ? r.pdm_cumulative[static_cast<size_t>(r.pdm_modes - 1)] : 0.0},
              {"cumulative_variance", r.pdm_cumulative},
              {"eigenvalues_m2", r.pdm_eigenvalues},
              {"triangles", r.triangles_3d},
              {"vertex_depth_multiples", r.vertex_depth_multiples},
              {"vertex_depth_mm", r.vertex_depth_mm},
              {"vertex_depth_two_view_mse_before", r.vertex_depth_error_before},
              {"vertex_depth_two_view_mse_after", r.vertex_depth_error_after},
              {"triangles_visible", r.triangles_visible},
              {"reference_lifted_px", r.reference_lifted_px},
              {"prototype_reprojection_rms_px", r.prototype_reprojection_rms_px},
              {"symmetry_filled_points", r.symmetry_filled_points},
              {"occluded_triangulated_points", r.occluded_triangulated_points},
              {"depth_estimated_points", r.depth_estimated_points},
              {"view2_excluded_landmarks", r.view2_excluded_landmarks},
              {"epipolar_median_px", r.epipolar_median_px},
              {"epipolar_gate_px", r.epipolar_gate_px},
              {"landmark_noise_px", r.landmark_noise_px},
              {"noise_threshold_m2", r.pdm_noise_threshold_m2},
              {"modes_above_noise", r.pdm_modes_above_noise}};
  if (r.landmark3d_points > 0)
    j["truth"] = {{"landmark3d_median_mm", r.landmark3d_median_mm},
                  {"landmark3d_p90_mm", r.landmark3d_p90_mm},
                  {"landmark3d_direct_median_mm", r.landmark3d_direct_median_mm},
                  {"points", r.landmark3d_points},
                  {"alignment", "rigid (Procrustes) per frame; direct = in the calibrated view-1 camera frame"}};
  json fits = json::array();
  for (const auto& f : r.fits)
    fits.push_back({{"frame", f.frame}, {"landmark_rms_px", f.landmark_rms_px},
                    {"texture_rms", f.texture_rms}, {"texture_only", f.texture_only}, {"held_out", f.held_out}});
  j["fitting"] = {{"landmark_rms_median_px", r.fit_landmark_rms_median_px},
                  {"prior_weight_px", r.fit_prior_weight_px},
                  {"huber_px", r.fit_huber_px},
                  {"texture_rms_median", r.fit_texture_rms_median},
                  {"prototype_rounds", r.prototype_rounds},
                  {"texture_rms_median_recorded_prototypes", r.fit_texture_rms_median_recorded_prototypes},
                  {"frames", fits}};
  json curve = json::array();
  for (const auto& [l, e] : r.lambda_curve) curve.push_back({{"lambda", l}, {"rmse", e}});
  json shape_curve = json::array(), texture_curve = json::array();
  for (const auto& [l, e] : r.shape_lambda_curve) shape_curve.push_back({{"lambda", l}, {"rmse", e}});
  for (const auto& [l, e] : r.texture_lambda_curve) texture_curve.push_back({{"lambda", l}, {"rmse", e}});
  json held = json::array();
  for (const auto& u : r.held_out)
    held.push_back({{"utterance", u.id}, {"frames", u.frames}, {"planned_rmse", u.planned_rmse},
                    {"gaussian_rmse", u.gaussian_rmse}, {"step_baseline_rmse", u.step_baseline_rmse}});
  json dominance_curve = json::array();
  for (const auto& p : r.dominance_curve) dominance_curve.push_back({{"prior_strength", p.first}, {"validation_rmse", p.second}});
  j["trajectory"] = {{"smoothness", r.smoothness}, {"order", r.smoothness_order},
                     {"phoneme_classes", r.phoneme_classes},
                     {"validation_rmse", r.validation_rmse}, {"lambda_curve", curve},
                     {"shape_lambda", r.shape_lambda}, {"texture_lambda", r.texture_lambda},
                     {"shape_lambda_curve", shape_curve}, {"texture_lambda_curve", texture_curve},
                     {"split_symbols", r.split_symbols},
                     {"full_shape_covariance", r.full_shape_covariance},
                     {"diagonal_validation_rmse", r.diagonal_validation_rmse},
                     {"full_covariance_validation_rmse", r.full_covariance_validation_rmse},
                     {"shape_means_refined", std::isfinite(r.shape_mean_gamma)},
                     {"shape_mean_gamma", std::isfinite(r.shape_mean_gamma) ? json(r.shape_mean_gamma) : json(nullptr)},
                     {"shape_validation_rmse_sample_means", r.shape_validation_rmse_sample_means},
                     {"shape_validation_rmse_refined", r.shape_validation_rmse_refined},
                     {"texture_means_refined", std::isfinite(r.texture_mean_gamma)},
                     {"texture_mean_gamma", std::isfinite(r.texture_mean_gamma) ? json(r.texture_mean_gamma) : json(nullptr)},
                     {"texture_validation_rmse_sample_means", r.texture_validation_rmse_sample_means},
                     {"texture_validation_rmse_refined", r.texture_validation_rmse_refined},
                     {"dominance_tried", r.dominance_tried}, {"dominance_kept", r.dominance_kept},
                     {"dominance_validation_rmse", r.dominance_validation_rmse},
                     {"gaussian_validation_rmse", r.gaussian_validation_rmse},
                     {"dominance_prior_strength", r.dominance_prior_strength},
                     {"dominance_curve", dominance_curve},
                     {"dominance_iterations", r.dominance_iterations}, {"dominance_seconds", r.dominance_seconds},
                     {"shape_texture_tried", r.shape_texture_tried}, {"shape_texture_kept", r.shape_texture_kept},
                     {"shape_texture_rows", r.shape_texture_rows},
                     {"shape_texture_neighbours", r.shape_texture_neighbours},
                     {"shape_texture_blend", r.shape_texture_blend},
                     {"shape_texture_validation_texture_rmse_plan", r.shape_texture_validation_rmse_plan},
                     {"shape_texture_validation_texture_rmse", r.shape_texture_validation_rmse},
                     {"shape_texture_seconds", r.shape_texture_seconds},
                     {"held_out", held},
                     {"rmse_units", "per-dimension RMSE divided by the dimension's standard deviation over the training frames"}};
  json times = json::array();
  for (const auto& t : r.times) times.push_back({{"step", t.step}, {"seconds", t.seconds}});
  j["run"] = {{"steps", times}, {"total_seconds", r.total_seconds}, {"peak_rss_mb", r.peak_rss_kb / 1024.0}};
  j["warnings"] = r.warnings;
  std::vector<std::string> figs;
  for (const auto& [name, img] : r.figures) figs.push_back(name + ".png");
  j["figures"] = figs;
  return j.dump(2);
}

Status write_report(const std::string& dir, const ExportReport& r) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return Status::error("report", "cannot create " + dir + ": " + ec.message());
  {
    std::ofstream f(dir + "/report.json");
    f << report_json(r) << "\n";
    if (!f) return Status::error("report", "cannot write " + dir + "/report.json");
  }
  for (const auto& [name, img] : r.figures) {
    try {
      if (!cv::imwrite(dir + "/" + name + ".png", img))
        return Status::error("report", "cannot write " + dir + "/" + name + ".png");
    } catch (const cv::Exception& e) {
      return Status::error("report", std::string("OpenCV: ") + e.what());
    }
  }
  return Status::success();
}

cv::Mat plot_cumulative_variance(const std::vector<std::pair<std::string, std::vector<double>>>& curves,
                                 const std::vector<int>& kept, double threshold) {
  const int W = 640, H = 400, m = 50;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  size_t n = 1;
  for (const auto& c : curves) n = std::max(n, c.second.size());
  auto X = [&](double i) { return cvRound(m + (W - 2 * m) * i / std::max<double>(1, static_cast<double>(n))); };
  auto Y = [&](double v) { return cvRound(H - m - (H - 2 * m) * v); };
  cv::line(img, {m, H - m}, {W - m, H - m}, {0, 0, 0});
  cv::line(img, {m, H - m}, {m, m}, {0, 0, 0});
  cv::line(img, {m, Y(threshold)}, {W - m, Y(threshold)}, {160, 160, 160});
  cv::putText(img, cv::format("%.0f%%", 100 * threshold), {5, Y(threshold) + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0});
  cv::putText(img, "components", {W / 2 - 40, H - 15}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0});
  const cv::Scalar colours[] = {{200, 60, 20}, {20, 120, 220}, {40, 160, 40}};
  for (size_t c = 0; c < curves.size(); ++c) {
    const auto& v = curves[c].second;
    const cv::Scalar col = colours[c % 3];
    cv::Point prev(X(0), Y(0));
    for (size_t i = 0; i < v.size(); ++i) {
      const cv::Point p(X(static_cast<double>(i + 1)), Y(v[i]));
      cv::line(img, prev, p, col, 2, cv::LINE_AA);
      prev = p;
    }
    if (c < kept.size() && kept[c] > 0) {
      const int k = kept[c];
      cv::circle(img, {X(k), Y(v[static_cast<size_t>(std::min<int>(k, static_cast<int>(v.size())) - 1)])}, 5, col, 2);
    }
    cv::putText(img, cv::format("%s (kept %d)", curves[c].first.c_str(), c < kept.size() ? kept[c] : 0),
                {m + 10, m + 18 * static_cast<int>(c + 1)}, cv::FONT_HERSHEY_SIMPLEX, 0.5, col, 1, cv::LINE_AA);
  }
  return img;
}

cv::Mat contact_sheet(const std::vector<cv::Mat>& tiles, int columns, const std::vector<std::string>& labels) {
  if (tiles.empty()) return cv::Mat(10, 10, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Size t = tiles[0].size();
  const int rows = (static_cast<int>(tiles.size()) + columns - 1) / columns;
  cv::Mat sheet(rows * (t.height + 16), columns * t.width, CV_8UC3, cv::Scalar(255, 255, 255));
  for (size_t i = 0; i < tiles.size(); ++i) {
    const int r = static_cast<int>(i) / columns, c = static_cast<int>(i) % columns;
    cv::Mat tile = tiles[i];
    if (tile.channels() == 1) cv::cvtColor(tile, tile, cv::COLOR_GRAY2BGR);
    if (tile.size() != t) cv::resize(tile, tile, t);
    tile.copyTo(sheet(cv::Rect(c * t.width, r * (t.height + 16) + 16, t.width, t.height)));
    if (i < labels.size())
      cv::putText(sheet, labels[i], {c * t.width + 3, r * (t.height + 16) + 12}, cv::FONT_HERSHEY_SIMPLEX,
                  0.4, {0, 0, 0}, 1, cv::LINE_AA);
  }
  return sheet;
}

}  // namespace facet::exporter
