# The single-robot workspace of the public TL-RRT* code (Luo, Kantaros, Zavlanos, T-RO 2021), case 1:
# the unit square with six right-isosceles triangular regions l1..l6 of leg 0.2, their right angles at
# the given points and their legs along +x and +y; two rectangular obstacles; a point robot.
name: tlrrt_case1
map:
  size: [1.0, 1.0]
  regions:
    l1: [[0.1, 0.7], [0.3, 0.7], [0.1, 0.9]]
    l2: [[0.7, 0.7], [0.9, 0.7], [0.7, 0.9]]
    l3: [[0.7, 0.3], [0.9, 0.3], [0.7, 0.5]]
    l4: [[0.3, 0.3], [0.5, 0.3], [0.3, 0.5]]
    l5: [[0.0, 0.1], [0.2, 0.1], [0.0, 0.3]]
    l6: [[0.0, 0.4], [0.2, 0.4], [0.0, 0.6]]
  furniture:
    - {box: [0.5, 0.1, 0.4, 0.2], height: 0.5}    # obstacle [0.3, 0.7] x [0, 0.2]
    - {box: [0.5, 0.85, 0.2, 0.3], height: 0.5}   # obstacle [0.4, 0.6] x [0.7, 1]
robot:
  model: kinematic
  start: [0.8, 0.1, 0.0]
  radius_m: 0.0
task:
  formula: "F l1 & GF(l2 & F l3) & (!l3 U l4) & G !l5"
  reach_m: 0.05
  cycles: 1
  weights: {prefix: 0.2, suffix: 0.8}
limits: {max_time_s: 120}
