#include "run_outputs.h"

#include <filesystem>
#include <iomanip>
#include <stdexcept>

#include "imgiv/integrity/risk_allocation.h"
#include "integrity_evaluation.h"

namespace imgiv::app {
namespace fs = std::filesystem;

RunOutputs::RunOutputs(const std::string& out_dir, const estimator::IntegrityOptions& integrity, bool has_truth)
    : integrity_(integrity), has_truth_(has_truth) {
  if (out_dir.empty()) return;
  fs::create_directories(out_dir);
  epochs_.open(fs::path(out_dir) / "epochs.csv");
  tum_.open(fs::path(out_dir) / "trajectory.tum");
  if (!epochs_ || !tum_) throw std::runtime_error(out_dir + ": cannot write outputs");
  epochs_ << "t_gps_s,status,reason,keyframe,sats,e,n,u,sigma_e,sigma_n,sigma_u,solve_ms,factors_imu,factors_pr,"
             "factors_dopp,factors_vision,factors_clock,factors_prior,factors_marg,factors_excluded";
  if (integrity_.enabled) {
    epochs_ << ",integrity_evaluated,integrity_reason,fault_detected,fault_remaining,excluded";
    for (const char* b : {"gnss", "imu", "vision"})
      epochs_ << ",first_stat_" << b << ",stat_" << b << ",threshold_" << b << ",dof_" << b;
    for (const auto& m : integrity::allFaultModes()) epochs_ << ",hpeb_" << m.name() << ",vpeb_" << m.name();
    epochs_ << ",hpeb,vpeb,available";
    if (integrity_.paper_peb_alongside) epochs_ << ",hpeb_paper,vpeb_paper,available_paper";
  }
  if (has_truth_) {
    epochs_ << ",truth_e,truth_n,truth_u,err_e,err_n,err_u,hpe,vpe,nees,spp_hpe,spp_vpe";
    if (integrity_.enabled) epochs_ << ",misleading,hazardous";
  }
  epochs_ << "\n" << std::setprecision(10);
  tum_ << "# t_gps_s x_e y_n z_u qx qy qz qw (position only: identity orientation)\n" << std::setprecision(12);
}

void RunOutputs::writeEpoch(double t, const estimator::EpochResult& r, const Eigen::Vector3d& sig) {
  if (!epochs_.is_open()) return;
  epochs_ << std::fixed << std::setprecision(3) << t << std::defaultfloat << std::setprecision(10) << ","
          << estimator::toString(r.status) << ",\"" << r.reason << "\"," << r.keyframe << "," << r.satellites << ","
          << r.position_enu.x() << "," << r.position_enu.y() << "," << r.position_enu.z() << "," << sig.x() << ","
          << sig.y() << "," << sig.z() << "," << r.solve_time_s * 1e3 << "," << r.factors.imu << ","
          << r.factors.pseudorange << "," << r.factors.doppler << "," << r.factors.vision << "," << r.factors.clock
          << "," << r.factors.prior << "," << r.factors.marginal << "," << r.factors.excluded;
  if (integrity_.enabled) writeIntegrityColumns(epochs_, r.integrity, integrity_.paper_peb_alongside);
  if (r.has_position)
    tum_ << std::fixed << std::setprecision(3) << t << std::defaultfloat << std::setprecision(10) << " "
         << r.position_enu.x() << " " << r.position_enu.y() << " " << r.position_enu.z() << " 0 0 0 1\n";
}

void RunOutputs::writeTruth(const TruthColumns* c) {
  if (!epochs_.is_open() || !has_truth_) return;
  if (!c) {
    epochs_ << ",,,,,,,,,,," << (integrity_.enabled ? ",," : "");
    return;
  }
  epochs_ << "," << c->truth.x() << "," << c->truth.y() << "," << c->truth.z() << "," << c->error.x() << ","
          << c->error.y() << "," << c->error.z() << "," << c->hpe << "," << c->vpe << "," << c->nees << ","
          << c->spp_hpe << "," << c->spp_vpe;
  if (integrity_.enabled) epochs_ << "," << c->misleading << "," << c->hazardous;
}

void RunOutputs::endRow() {
  if (epochs_.is_open()) epochs_ << "\n";
}

}  // namespace imgiv::app
