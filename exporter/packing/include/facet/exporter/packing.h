// facet/exporter/packing.h — step 9: everything the steps produced, packed into a
// facet::format::Asset, validated, and written as a .glb through facet::format (atomically: a
// temporary file renamed at the end, so a failed or interrupted export never leaves a half-written
// asset; see format::write_glb_file).
//
//   TrainedSubject subject = ...;              // filled by the pipeline
//   format::Asset asset;
//   Status st = pack_asset(subject, &asset);
//   st = write_validated_asset(asset, "subject.glb", &report_text);
//
// Thread safety: pure functions (write_validated_asset writes one file).
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <opencv2/core.hpp>

#include "facet/exporter/camera_model.h"
#include "facet/exporter/dominance_training.h"
#include "facet/exporter/shape_texture_training.h"
#include "facet/exporter/layout.h"
#include "facet/exporter/mesh_topology.h"
#include "facet/exporter/pdm.h"
#include "facet/exporter/status.h"
#include "facet/exporter/trajectory_training.h"
#include "facet/format/asset.h"

namespace facet::exporter {

struct TrainedSubject {
  std::string name, language, generator;
  float frame_rate_hz = 25;
  std::array<ModelCamera, 2> cameras;
  PointDistributionModel pdm;                      // over topology.vertices, model space
  MeshTopology topology;
  std::array<LayoutGeometry, 2> layouts;
  std::array<std::vector<cv::Mat>, 2> prototypes;  // BGR layout images, N per view
  std::array<cv::Mat, 2> reference_frames;         // BGR capture images
  std::array<cv::Mat, 2> background_frames;        // BGR clean plates, or empty (none)
  std::vector<uint32_t> prototype_frames;          // N corpus frame indices
  uint32_t reference_prototype = 0;
  TrajectoryModel trajectory;
  DominanceModel dominance;                        // empty targets: the asset has none
  ShapeTextureModel shape_texture;                 // empty: the asset has no texture by shape
  format::RigidPart rigid;
  bool draco_rigid = false;
};

// Fills the asset (images PNG-encoded, BGR -> RGB). Errors: inconsistent counts.
Status pack_asset(const TrainedSubject& subject, format::Asset* out);

// format::validate, refuse an asset with errors (their text in the Status message), else
// format::write_glb_file. `report_text` (may be null) receives the validator's text.
Status write_validated_asset(const format::Asset& asset, const std::string& path,
                             std::string* report_text);

// PNG-encodes an 8-bit BGR / gray OpenCV image as a format::Image (RGB / 1 channel).
Status encode_image(const cv::Mat& bgr_or_gray, const std::string& name, format::Image* out);

}  // namespace facet::exporter
