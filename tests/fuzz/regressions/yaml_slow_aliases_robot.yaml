# HRP-2 stereo heads ,he world; the legs stepresoluÏtion:
  - &0a [x, x, x, x, xÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿ, x, x, x]
  - &a0 [*a0, *a0, *a0, *a0,world; the legs stepresoluÏtion:
   *a0, *0a, *a0, *a0]
  - &a it round in place
  camera_h2 e