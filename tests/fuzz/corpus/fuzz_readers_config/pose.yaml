camera:
  height: 0.6
  pitch: 0.1
range_max: 4.0
layer_heights: [0.1, 0.3, 0.5]
