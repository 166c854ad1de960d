# `vantage model` on assets/scenes/chair.yaml: the defaults (assets/modelling/default.yaml) with the grid box
# round the chair, and the circle baseline's rings aimed at its back, legs and middle.
grid: {min: [-0.30, -0.30, 0.02], max: [0.30, 0.30, 0.92]}
start: {position: [1.2, 0.0, 1.3]}
circle:
  rings: [[1.1, 1.4, 0.70], [1.1, 1.0, 0.20], [1.1, 1.2, 0.47], [1.4, 1.4, 0.47]]
