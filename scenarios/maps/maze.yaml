image: maze.pgm
mode: trinary
resolution: 0.1
origin: [-6.0, -7.0, 0.5]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
