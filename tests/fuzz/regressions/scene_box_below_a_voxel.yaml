resolution: 0.5
bounds: {min: [0, 0, 0], max: [2, 2, 2]}
objects:
  - {box: {size: [0.1, 0.1, 0.1]}, pose: {position: [1.1, 1.1, 1.1]}, label: occupied}
