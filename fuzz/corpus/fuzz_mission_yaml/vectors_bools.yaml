vehicle:
  size: [0.5, 0.5, 0.3]
particle:
  backend: cpu
  simulation:
    particle_count: 1000
    half_precision_colliders: true
