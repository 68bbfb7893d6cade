%YAML:1.0%Y1.0
   row:d

-  --
name: frnta
K: !!openG   rows: 3
 0 cols: 3
   dt: d
   data: [ 499.0, 0.0, .Nan, 0.05 ,00.0, 60.0,0, 0.1, 1 :.0 ] 
 
D: [ 160, 120 ]
