# `vantage model` on assets/scenes/amphora.yaml: the defaults (assets/modelling/default.yaml) with the grid box
# round the amphora and its plinth, and the circle baseline's rings aimed at its top, bottom and middle.
grid: {min: [-0.34, -0.34, 0.02], max: [0.34, 0.34, 1.10]}
start: {position: [1.2, 0.0, 1.3]}
circle:
  rings: [[1.1, 1.4, 0.85], [1.1, 1.0, 0.25], [1.1, 1.2, 0.56], [1.4, 1.4, 0.56]]
