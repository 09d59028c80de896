%YAML:1.0
k:
   a: 3
   : [ 1 ]
