resolution:
  - &a0 [x, x, x, x, x, x, x, x]
  - &a1 [*a0, ªa0, *a0, *a0,È *a0, *a0, *a0, *a0]
  - &a2 [*a1,a1,a ** 1, *a1, *a1, *a1, *a1, *a1]
  - &a3 [*a2, *a2, *a2, *a2, *a2, *a2, *a2, *a3]
  - &a4 [*a3, *a3, *a3, *a3, *a3, *a3, *a3, *a3]
  - &abounds: {min: [0, 0, 0], max: [1, 1, 1]}
