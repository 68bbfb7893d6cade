%YAML:1.0
---
K1: !!opencv-matrix
   ro@ws: 3
   cols: 3
   dt: d
   data: [ 500.0, 0.0, 80.0, 0.0, 500.0, 60.0, 0.0, 0.0, 1.0 ]
D1: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   : d
   data: [ 0.7071067811865476, 0.0, -0.7071067811865475, 0.0, 1.0, 0.0, 0.7071067811865475, 0.0, 0.7071067811865476 ]
T: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ 0.42, 0.0, 0.17 ]
image_size2: [ 160, 120 ]
image_size2: [ 160, rix
   