# lightcap radiometric calibration of the probe lens; format: docs/formats.md, "Radiometric calibration".
# C(theta) = alpha * theta^2 + 1, theta the blob's zenith angle in radians (DESIGN 2.4).
format: lightcap.radiometric/1
camera_id: "probe"
alpha: -0.048638424056980337
alpha_sigma: 0.00095639346234302079
intensity: 1996.9281640308623
intensity_sigma: 2.47238833737415
theta_range_deg: [0.0069386754140507061, 90.004933299091988]
chi2: 143.76395220057825
dof: 143
samples:
  - {probe_index: 0, theta_deg: 0.0069386754140507061, distance_m: 2, brightness_sum: 507.1868447199779, residual_rel: 0.015934081590585233}
  - {probe_index: 1, theta_deg: 4.9975060801079385, distance_m: 2, brightness_sum: 494.70113273660792, residual_rel: -0.0087089453885717937}
  - {probe_index: 2, theta_deg: 5.0063449662487534, distance_m: 2, brightness_sum: 498.56797279956152, residual_rel: -0.00095919219791078031}
  - {probe_index: 3, theta_deg: 5.0042980940307054, distance_m: 2, brightness_sum: 488.04067368757745, residual_rel: -0.02205430873070276}
  - {probe_index: 4, theta_deg: 5.0000741997449483, distance_m: 2, brightness_sum: 507.09493769224309, residual_rel: 0.016126371257432482}
  - {probe_index: 5, theta_deg: 5.0006297663246206, distance_m: 2, brightness_sum: 506.07601364050447, residual_rel: 0.014084715592852655}
  - {probe_index: 6, theta_deg: 5.008434304540069, distance_m: 2, brightness_sum: 504.45009551050231, residual_rel: 0.01082784034553508}
  - {probe_index: 7, theta_deg: 5.0012281430369816, distance_m: 2, brightness_sum: 496.08311219626944, residual_rel: -0.0059391616919507719}
