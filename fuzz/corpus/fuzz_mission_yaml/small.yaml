mission:
  seed: 7
  sensor: lidar3d
planning:
  flight:
    vmax: 2.5
export:
  end: land
  altitude_frame: absolute
