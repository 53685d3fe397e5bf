map: {ros: ros/easy_map.yaml}
zones:
  - {name: home, min_m: [0, 0], max_m: [5, 5]}
  - {name: goal, min_m: [28, 28], max_m: [33, 33]}
home_zone: home
goal_zone: goal
robots: {count: 2, start_zone: home}
