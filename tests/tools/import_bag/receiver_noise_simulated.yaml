# The simulator's GNSS noise (docs/dataset-format.md, `imgiv simulate` defaults) as a recorded
# receiver's gnss.receiver_noise: an imported simulation is then run with the noise it was made with.
pseudorange_sigma_a_m: 0.25
pseudorange_sigma_b_m: 0.25
pseudorange_cn0_coefficient_m2hz: 0
cn0_mask_dbhz: 0
multipath_sigma_m: 0.3
multipath_correlation_s: 15
doppler_sigma_a_mps: 0.03
doppler_sigma_b_mps: 0.03
troposphere_zenith_residual_m: 0.03
troposphere_correlation_s: 1800
ionosphere_relative_residual: 0.15
ionosphere_correlation_s: 1800
receiver_clock_q_bias_s2_per_s: 1e-19
receiver_clock_q_drift_s2_per_s3: 1e-20
elevation_mask_deg: 10
