#pragma once
// Grayscale frames of the scene for the vision front end (`--images`).
//
// Every landmark the feature simulator could see (same visibility test, occlusion by the
// scene's solids included; beyond its range it fades out over range_fade instead of vanishing)
// is a candidate sprite: a checker corner (two dark and two bright quadrants under a Gaussian
// window, own orientation and contrast per landmark, radius radius_at_1m_px/depth within
// [min_radius_px, max_radius_px]) centred on its true distorted projection, inside an opaque
// disk. Sprites are kept greedily — those drawn in the previous frame first (no flicker; the
// simulated features' before the others), then the simulated features' new landmarks, then
// the rest, nearest first in each class — and only with a free ring of clean_gap_px to every
// kept sprite:
// each drawn landmark gives exactly one corner, its neighbourhood holds no other sprite, and a
// landmark that comes behind a nearer sprite is no longer drawn nor listed. The background
// (sky/ground by the elevation of each pixel's ray, a ramp of ±background_ramp_deg) has no
// corner; sensor noise σ noise_sigma grey levels.
//
// Writes cam0/data/<t_ns>.png, cam0/data.csv (EuRoC: "#timestamp [ns],filename") and
// cam0/true_projections.csv (t_ns,landmark_id,feature_id,u,v: the drawn landmarks whose
// centre is in the image; feature_id -1 when the landmark is not among the simulated tracks).
// With images, the simulator keeps its feature tracks to the drawn landmarks
// (restrictFeaturesToDrawn), so that cam0/features.csv and the frames show the same landmarks:
// every row of features.csv is a drawn sprite listed with its feature id. The price: with
// --images the simulated tracks are fewer (60 s run: 48 instead of 111 features per frame),
// since a landmark the feature simulator picks is drawn only where the free ring allows it.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace imgiv::sim {

struct SimulationResult;

struct RenderOptions {
  double radius_at_1m_px = 150.0;  // sprite radius = radius_at_1m_px / depth, clamped to:
  double min_radius_px = 7.0;
  double max_radius_px = 11.0;
  double radius_per_sigma = 2.5;   // the saddle's Gaussian window σ = radius / this
  double edge_px = 1.0;            // width of the quadrant edges (tanh scale)
  double clean_gap_px = 8.0;       // free ring between two sprites' disks
  double noise_sigma = 2.0;        // grey levels
  double range_fade = 0.3;         // drawn up to (1 + this)·range, contrast fading to 0
  double sky_grey = 150.0;         // background far above / below the horizon
  double ground_grey = 105.0;
  double background_ramp_deg = 15.0;
};

struct RenderStats {
  int frames = 0;
  long visible = 0;            // candidate landmarks, summed over frames
  long drawn = 0;              // drawn landmarks, summed over frames
  long dropped_for_space = 0;  // drawn in the previous frame, hidden by a nearer sprite now
};

RenderStats renderImages(const SimulationResult& result, const std::string& out_dir,
                         const RenderOptions& options = {});

// The landmarks renderImages draws with their centre in the image, per frame of
// result.camera_frames_ns (sorted ids).
std::map<std::int64_t, std::vector<int>> drawnLandmarks(const SimulationResult& result,
                                                        const RenderOptions& options = {});

// Drops the feature observations whose landmark is not drawn in that frame; a track that
// resumes after a dropped frame gets a new id, as a tracker's re-detection would. Returns the
// number of observations dropped.
long restrictFeaturesToDrawn(SimulationResult* result, const RenderOptions& options = {});

}  // namespace imgiv::sim
