# gnss.receiver_noise for a replayed recording (imgiv simulate --receiver-noise): an assumption,
# not a measurement of any receiver. The white code noise and the atmosphere residuals are
# RTKLIB's single-point defaults (code sigma^2 = a^2 + b^2/sin^2(el) with a = b = 100 x 0.003 m;
# Saastamoinen residual 0.3 m zenith; Klobuchar residual 50 %); the C/N0 mask and the multipath
# correlation time are imgiv's recorded-receiver defaults (docs/gnss.md, "Pseudorange errors of
# a recorded receiver"); the multipath sigma, Doppler and clock values are round numbers for a
# TCXO receiver. Used by the replay tests and the replay measurements; nothing in imgiv reads it
# by default.
pseudorange_sigma_a_m: 0.3
pseudorange_sigma_b_m: 0.3
multipath_sigma_m: 1.0
multipath_correlation_s: 60
cn0_mask_dbhz: 35
doppler_sigma_a_mps: 0.1
doppler_sigma_b_mps: 0.1
troposphere_zenith_residual_m: 0.3
troposphere_correlation_s: 1800
ionosphere_relative_residual: 0.5
ionosphere_correlation_s: 1800
receiver_clock_q_bias_s2_per_s: 1.0e-19
receiver_clock_q_drift_s2_per_s3: 4.0e-19
