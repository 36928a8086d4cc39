// imgiv run: the GNSS/INS/Vision sliding-window smoother over a dataset folder; writes
// epochs.csv, trajectory.tum and summary.json into --out (app/dataset_runner.h).
#include <cstdio>
#include <limits>
#include <optional>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <unistd.h>

#include <imgiv/app/dataset_runner.h>

#include "command_registry.h"
#include "imu_step_start_names.h"
#include "landmark_exit_names.h"

namespace {

struct Opts {
  std::string dataset;
  std::string out;
  int window = 10;
  double keyframe_interval = 0.5;
  double keyframe_parallax = 30.0;
  int iterations = 20;
  double inflation = 60.0;
  double atmosphere_inflation = 1000.0;
  double duration = 0.0;
  double time_budget = imgiv::estimator::EstimatorOptions{}.time_budget_s;
  std::vector<double> outage;
  std::optional<double> no_gnss_after;
  std::string landmark_exit = imgiv::tools::landmarkExitName(imgiv::estimator::CameraOptions{}.landmark_exit);
  double camera_max_offset = imgiv::estimator::CameraOptions{}.max_frame_offset_s;
  double camera_image_acceleration = imgiv::estimator::CameraOptions{}.image_acceleration_rad_s2;
  bool gnss_between = imgiv::estimator::EstimatorOptions{}.gnss_between_keyframes;
  double gnss_between_interval = imgiv::estimator::EstimatorOptions{}.gnss_between_interval_s;
  bool hold_yaw = imgiv::estimator::EstimatorOptions{}.hold_yaw_before_alignment;
  bool reintegrate_imu = imgiv::estimator::EstimatorOptions{}.reintegrate_imu;
  double reintegrate_accel = imgiv::factors::ImuParams{}.accel_bias_reintegration_threshold;
  double reintegrate_gyro = imgiv::factors::ImuParams{}.gyro_bias_reintegration_threshold;
  bool no_vision = false;
  bool defaults = false;
  bool integrity = false;
  double al = 6.0, p_hmi = 1e-7, p_fa = 1e-5, p_md = 1.0, p_sat = 1e-5, p_imu = 1e-3, p_vision = 1e-4;
  int integrity_window = 5;
  int gnss_integrity_window = imgiv::estimator::IntegrityOptions{}.gnss_window_epochs;
  std::string risk_per = "epoch";
  double error_correlation = 1.0;
  bool convert_priors = false;
  bool no_exclusion = false;
  bool other_tests_detect = false;
  bool vision_fault_all_rows = false;
  bool solution_separation = false;
  std::string exclusion_rule = "chi2";
  bool worst_directions = false;
  bool vision_fault_single_rows = false;
  bool satellite_fault_single_rows = false;
  bool satellite_fault_over_window = false;
  bool satellite_fault_persisting = false;
  std::string imu_step_starts = imgiv::tools::imuStepStartsName(imgiv::estimator::IntegrityOptions{}.imu_step_starts);
  std::string imu_fault_shapes = imgiv::tools::imuFaultShapesName(imgiv::estimator::IntegrityOptions{}.imu_fault_ramps);
  std::string peb = "fused";
};

int run(const Opts& o) {
  imgiv::app::RunOptions ro;
  ro.dataset = o.dataset;
  ro.out_dir = o.out;
  ro.estimator.window_size = o.window;
  ro.estimator.keyframe_interval_s = o.keyframe_interval;
  ro.estimator.keyframe_parallax_px = o.keyframe_parallax;
  ro.estimator.camera.landmark_exit = imgiv::tools::landmarkExitFromName(o.landmark_exit);
  ro.estimator.camera.max_frame_offset_s = o.camera_max_offset;
  ro.estimator.camera.image_acceleration_rad_s2 = o.camera_image_acceleration;
  ro.estimator.gnss_between_keyframes = o.gnss_between;
  ro.estimator.gnss_between_interval_s = o.gnss_between_interval;
  ro.estimator.hold_yaw_before_alignment = o.hold_yaw;
  ro.estimator.reintegrate_imu = o.reintegrate_imu;
  ro.estimator.imu.accel_bias_reintegration_threshold = o.reintegrate_accel;
  ro.estimator.imu.gyro_bias_reintegration_threshold = o.reintegrate_gyro;
  ro.estimator.max_iterations = o.iterations;
  ro.estimator.time_budget_s = o.time_budget;
  ro.gnss.correlated_inflation = o.inflation;
  ro.gnss.atmosphere_inflation = o.atmosphere_inflation;
  ro.max_duration_s = o.duration;
  ro.use_vision = !o.no_vision;
  ro.defaults = o.defaults;
  ro.worst_directions = o.worst_directions;
  auto& io = ro.estimator.integrity;
  io.enabled = o.integrity;
  io.hal_m = o.al;
  io.risk.p_hmi = o.p_hmi;
  io.risk.p_satellite = o.p_sat;
  io.risk.p_imu = o.p_imu;
  io.risk.p_vision = o.p_vision;
  io.p_fa = o.p_fa;
  io.p_md = o.p_md;
  io.risk_unit = o.risk_per == "hour" ? imgiv::estimator::RiskUnit::kPerHour : imgiv::estimator::RiskUnit::kPerEpoch;
  io.error_correlation_s = o.error_correlation;
  io.convert_priors = o.convert_priors;
  io.window_epochs = o.integrity_window;
  io.gnss_window_epochs = o.gnss_integrity_window;
  io.exclusion = !o.no_exclusion;
  io.other_tests_detect = o.other_tests_detect;
  io.vision_fault_all_rows = o.vision_fault_all_rows;
  io.exclusion_rule = o.exclusion_rule == "separation" ? imgiv::estimator::ExclusionRule::kSeparation
                                                       : imgiv::estimator::ExclusionRule::kChiSquare;
  io.solution_separation = o.solution_separation || io.exclusion_rule == imgiv::estimator::ExclusionRule::kSeparation;
  io.vision_fault_single_rows = o.vision_fault_single_rows;
  io.satellite_fault_single_rows = o.satellite_fault_single_rows;
  io.satellite_fault_over_window = o.satellite_fault_over_window;
  io.satellite_fault_persisting = o.satellite_fault_persisting;
  io.imu_step_starts = imgiv::tools::imuStepStartsFromName(o.imu_step_starts);
  io.imu_fault_ramps = imgiv::tools::imuFaultRampsFromName(o.imu_fault_shapes);
  io.peb = o.peb == "paper" ? imgiv::estimator::PebVariant::kPaper : imgiv::estimator::PebVariant::kFused;
  io.paper_peb_alongside = o.peb == "both";
  if (o.outage.size() == 2) {
    ro.outage_start_s = o.outage[0];
    ro.outage_end_s = o.outage[1];
  }
  // The same mechanism as --gnss-outage: an outage that never ends.
  if (o.no_gnss_after) {
    ro.outage_start_s = *o.no_gnss_after;
    ro.outage_end_s = std::numeric_limits<double>::infinity();
  }
  if (isatty(STDERR_FILENO))
    ro.progress = [](double f) { std::fprintf(stderr, "\r[%-50s] %3d%%", std::string(static_cast<int>(50 * f), '#').c_str(), static_cast<int>(100 * f)); };
  const imgiv::app::RunSummary s = imgiv::app::runDataset(ro);
  if (ro.progress) std::fprintf(stderr, "\n");
  std::cout << imgiv::app::toJson(s);
  return 0;
}

imgiv::tools::CommandRun setup(CLI::App& app) {
  auto o = std::make_shared<Opts>();
  app.add_option("dataset", o->dataset, "dataset folder (docs/dataset-format.md)")->required()->check(CLI::ExistingDirectory);
  app.add_option("--out", o->out, "output folder (epochs.csv, trajectory.tum, summary.json)")->required();
  app.add_option("--window", o->window, "keyframes in the window")->capture_default_str();
  app.add_option("--keyframe-interval", o->keyframe_interval, "seconds between keyframes at most")->capture_default_str();
  app.add_option("--keyframe-parallax", o->keyframe_parallax,
                 "mean feature displacement [px] that makes an earlier keyframe (0: by time only)")
      ->capture_default_str();
  app.add_option("--iterations", o->iterations, "LM iterations per epoch at most")->capture_default_str();
  app.add_option("--time-budget", o->time_budget,
                 "wall-clock budget of a keyframe's LM iterations [s]; an epoch that reaches it is degraded "
                 "(no PEB), so on a loaded machine the result depends on the load: imgiv table and montecarlo use 1000")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--correlated-inflation", o->inflation,
                 "variance factor of the multipath (15 s correlation)")->capture_default_str();
  app.add_option("--atmosphere-inflation", o->atmosphere_inflation,
                 "variance factor of the troposphere/ionosphere residuals (1800 s correlation)")->capture_default_str();
  app.add_option("--duration", o->duration, "stop after this many seconds of data (0: all)")->capture_default_str();
  app.add_option("--gnss-outage", o->outage, "START END: drop every GNSS measurement in [START, END) s from the start")
      ->expected(2);
  app.add_option("--no-gnss-after", o->no_gnss_after,
                 "SECONDS: from this many seconds after the start on, no GNSS measurement reaches the estimator "
                 "(visual-inertial drift tests)")
      ->check(CLI::NonNegativeNumber)
      ->excludes("--gnss-outage");
  app.add_option("--landmark-exit", o->landmark_exit,
                 "what becomes of the landmarks anchored in the keyframe that leaves the window: marginalize "
                 "them into the prior with it (their tracks start again), reanchor them in their next observing "
                 "keyframe, or drop them with their factors (CameraOptions::landmark_exit; docs/vision.md)")
      ->check(CLI::IsMember(imgiv::tools::landmarkExitChoices()))
      ->capture_default_str();
  app.add_option("--camera-max-offset", o->camera_max_offset,
                 "seconds: a keyframe takes the camera frame nearest its time within this, its features moved "
                 "to the keyframe's time by their image velocity (more than half the camera's frame interval)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--camera-image-acceleration", o->camera_image_acceleration,
                 "rad/s²: the image's angular acceleration the moved features' extra noise is given for "
                 "(0: no extra noise)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--gnss-between-keyframes,!--no-gnss-between-keyframes", o->gnss_between,
               "attach the GNSS epochs between keyframes to the earlier keyframe through the IMU "
               "(otherwise only the keyframe epochs' measurements are used)")
      ->capture_default_str();
  app.add_option("--gnss-between-interval", o->gnss_between_interval,
                 "with --gnss-between-keyframes: seconds from the last GNSS epoch in the window before another "
                 "is attached (0: every epoch)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_flag("--hold-yaw,!--no-hold-yaw", o->hold_yaw,
               "before the yaw is aligned, a GNSS/IMU(/vision) window with the yaw held at the levelling's guess "
               "and its σ in the bound, status degraded (estimator.h, 'Held yaw'); otherwise the SPP with RAIM")
      ->capture_default_str();
  app.add_flag("--reintegrate-imu,!--no-reintegrate-imu", o->reintegrate_imu,
               "before each keyframe's solve, integrate again the IMU factors whose bias estimate moved past "
               "the thresholds below (--no-reintegrate-imu: the first-order bias correction throughout)")
      ->capture_default_str();
  app.add_option("--reintegrate-accel-threshold", o->reintegrate_accel,
                 "m/s²: accelerometer bias change that makes --reintegrate-imu integrate a factor again")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("--reintegrate-gyro-threshold", o->reintegrate_gyro,
                 "rad/s: gyro bias change that makes --reintegrate-imu integrate a factor again")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_flag("--no-vision", o->no_vision, "ignore cam0 (GNSS/INS only)");
  app.add_flag("--defaults", o->defaults,
               "take imgiv's defaults for a missing config.yaml or noise key (otherwise an error naming it)");
  auto* g = "Integrity (defaults: the paper's Table I numbers, given per hour there, read per epoch; --risk-per hour converts)";
  app.add_flag("--integrity", o->integrity, "run the integrity monitor (tests, FDE, PEB per fault mode)")->group(g);
  app.add_option("--al", o->al, "horizontal alert limit [m]")->capture_default_str()->group(g);
  app.add_option("--p-hmi", o->p_hmi, "total integrity risk P_HMI")->capture_default_str()->group(g);
  app.add_option("--p-fa", o->p_fa, "false-alarm probability of each block test")->capture_default_str()->group(g);
  app.add_option("--p-md", o->p_md,
                 "upper limit of every mode's missed-detection probability (1: each mode's own P(HMI | F))")
      ->capture_default_str()->check(CLI::Range(1e-300, 1.0))->group(g);
  app.add_option("--risk-per", o->risk_per,
                 "the unit of --p-hmi (and of the priors with --convert-priors): epoch, or hour converted to "
                 "per epoch over 3600 / --error-correlation independent samples")
      ->check(CLI::IsMember({"epoch", "hour"}))->capture_default_str()->group(g);
  app.add_option("--error-correlation", o->error_correlation,
                 "correlation time of the errors [s]: the exposure that converts per hour to per epoch")
      ->check(CLI::PositiveNumber)->capture_default_str()->group(g);
  app.add_flag("--convert-priors", o->convert_priors, "with --risk-per hour: the priors are per hour too")->group(g);
  app.add_option("--p-sat", o->p_sat, "prior of a fault of one satellite P(G)")->capture_default_str()->group(g);
  app.add_option("--p-imu", o->p_imu, "prior of an IMU fault P(I)")->capture_default_str()->group(g);
  app.add_option("--p-vision", o->p_vision, "prior of a vision fault P(V)")->capture_default_str()->group(g);
  app.add_option("--integrity-window", o->integrity_window, "keyframes M of each block's windowed test")
      ->check(CLI::PositiveNumber)->capture_default_str()->group(g);
  app.add_option("--gnss-integrity-window", o->gnss_integrity_window,
                 "keyframes of the GNSS block's test and G hypotheses (0: every keyframe of the smoother's window, "
                 "every GNSS row in it tested; M: the newest M, the older rows assumed fault-free, the paper's "
                 "M = --integrity-window; IntegrityOptions::gnss_window_epochs)")
      ->check(CLI::NonNegativeNumber)->capture_default_str()->group(g);
  app.add_flag("--no-exclusion", o->no_exclusion, "detect only (the paper's 'before FDE' runs)")->group(g);
  app.add_flag("--other-tests-detect", o->other_tests_detect,
               "bound satellite-bias and IMU-step faults by the other blocks' tests too (IntegrityOptions::"
               "other_tests_detect; off by default, see docs/integrity.md)")
      ->group(g);
  app.add_flag("--vision-fault-all-rows", o->vision_fault_all_rows,
               "the vision fault is any vector on the vision test rows, every feature and frame at once "
               "(IntegrityOptions::vision_fault_all_rows; off: one feature, one frame, one frame's common "
               "offset; docs/integrity.md)")
      ->group(g);
  app.add_flag("--vision-fault-single-rows", o->vision_fault_single_rows,
               "the vision fault is one row at a time (IntegrityOptions::vision_fault_single_rows; the "
               "former default; off: one feature, one frame, one frame's common offset)")
      ->group(g);
  app.add_flag("--satellite-fault-single-rows", o->satellite_fault_single_rows,
               "the GNSS fault is one row or one satellite's constant bias (IntegrityOptions::"
               "satellite_fault_single_rows; the former default; off: any vector on one satellite's rows)")
      ->group(g);
  app.add_flag("--satellite-fault-over-window", o->satellite_fault_over_window,
               "the GNSS fault is any vector on one satellite's rows of the whole smoother's window, not only of the "
               "test window (IntegrityOptions::satellite_fault_over_window)")
      ->group(g);
  app.add_flag("--satellite-fault-persisting", o->satellite_fault_persisting,
               "the GNSS faults also include a satellite fault that started at any keyframe of the smoother's window "
               "and persists: any vector on its tested rows, carried back on its older rows by the least-squares line "
               "through its tested pseudoranges and Dopplers (IntegrityOptions::satellite_fault_persisting; about 1.5 "
               "times the default G bound)")
      ->group(g);
  app.add_option("--imu-step-starts", o->imu_step_starts, imgiv::tools::kImuStepStartsHelp)
      ->check(CLI::IsMember(imgiv::tools::imuStepStartChoices()))
      ->capture_default_str()
      ->group(g);
  app.add_option("--imu-fault-shapes", o->imu_fault_shapes, imgiv::tools::kImuFaultShapesHelp)
      ->check(CLI::IsMember(imgiv::tools::imuFaultShapeChoices()))
      ->capture_default_str()
      ->group(g);
  app.add_flag("--solution-separation", o->solution_separation,
               "also ARAIM's solution-separation HPL/VPL beside the PEB (epochs.csv hpl_ss, vpl_ss, available_ss, "
               "alarm_ss; IntegrityOptions::solution_separation; docs/integrity.md)")
      ->group(g);
  app.add_option("--exclusion", o->exclusion_rule,
                 "what detects and chooses an exclusion: chi2, the block tests' largest normalized residual; "
                 "separation, a separation alarm and the mode whose sub-solution is consistent (implies "
                 "--solution-separation; IntegrityOptions::exclusion_rule; docs/integrity.md)")
      ->check(CLI::IsMember({"chi2", "separation"}))->capture_default_str()->group(g);
  app.add_flag("--worst-directions", o->worst_directions,
               "also worst_directions.csv: per keyframe the monitor's worst IMU step (accelerometer and "
               "gyroscope 6-vector, body frame) and its worst satellite and vision faults with their per-row "
               "profiles (docs/integrity.md, \"Worst-case directions\")")
      ->group(g);
  app.add_option("--peb", o->peb, "PEB variant (both: fused, and the paper variant on the same solution beside it)")
      ->check(CLI::IsMember({"fused", "paper", "both"}))->capture_default_str()->group(g);
  return [o] { return run(*o); };
}

const imgiv::tools::CommandRegistration kRun{"run", "GNSS/INS sliding-window smoother over a dataset", setup};

}  // namespace
