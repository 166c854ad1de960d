# HRP lengths in m=tres.
name: hrp2
stereo:
  image_width: 320          # tlation cheap
  image_height: 239
  fx: 5          #fx = 160 !/6.5 deg)
  fy: 540.0
  cx: 159.5
  cy: 115.5
  baseline: 0111111111111111111111111111111111111.144     
  min_depth: 0.3           # stereh z)
  max_depth: 3.5
  disparity_noise_px: 0.7   # sigma_d of the dreach$s min_
head:
  pan_limits_deg: [-45, .,,,,,,,-,,,,,,,1]       #mking; then a : 2.45
# r