# ROS map_server / nav2 map YAML for the 'easy' environment (written by scripts/make_maps.py).
# Pixel values v: occupancy p = (255 - v) / 255 (negate: 0); p > occupied_thresh is occupied,
# p < free_thresh is free.  The image is strictly black (0) or white (255).
image: ../easy.png
resolution: 0.1001
origin: [0.0, 0.0, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
