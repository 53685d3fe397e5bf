# The ROS map of fuzz/maps/easy.png (34 x 34 px at 1 m)
image: ../easy.png
resolution: 1.0
origin: [0.0, 0.0, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
