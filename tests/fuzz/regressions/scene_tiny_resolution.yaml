resolution: 1e-40
bounds: {min: [0, 0, 0], max: [1, 1, 1]}
objects: []
