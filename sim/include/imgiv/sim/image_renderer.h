#pragma once
// Grayscale frames of the scene for the vision front end (`--images`): every landmark visible
// to the camera (same visibility test as the feature tracks, occlusion included) is drawn as a
// small checker corner (two dark and two bright quadrants, size falling with depth, own
// orientation and contrast per landmark) centred on its true distorted projection, far ones
// first, over a smooth sky/ground background with sensor noise (σ 2 grey levels). Writes
// cam0/data/<t_ns>.png, cam0/data.csv (EuRoC: "#timestamp [ns],filename") and
// cam0/true_projections.csv (t_ns,landmark_id,feature_id,u,v; feature_id -1 when the landmark
// is drawn but not among the simulated tracks).
#include <string>

namespace imgiv::sim {

struct SimulationResult;

void renderImages(const SimulationResult& result, const std::string& out_dir);

}  // namespace imgiv::sim
