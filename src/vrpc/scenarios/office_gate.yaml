# The paper's physical experiment (V-RPC, Fig. 1) as the paper tells it: the office of `office`, with the
# robot starting in area D beside the believed place of the bag. The prior map places the water bottle
# in area C and the school bag in area D, but both are really in area A. From this start the default
# executive reaches a believed place before anything gives the truth away, so its gate fires there
# (the bag is not in D), it explores, finds the water and the bag in area A and hands them to the human
# in A or B. (In `office` the robot starts in B and its route to the water passes through area A, where
# it sees both objects through the opening: no gate is needed there.)
name: office_gate
map:
  size: [12.0, 8.0]
  walls:
    - [[0, 0], [12, 0], [12, 8], [0, 8], [0, 0]]        # outer wall
    - [[6, 0], [6, 2.6]]                                 # A | B, opening y in [2.6, 5.4]
    - [[6, 5.4], [6, 8]]                                 # C | D
    - {points: [[0, 4], [2.4, 4]], thickness: 0.1}       # A | C partition, opening x in [2.4, 3.8]
    - {points: [[3.8, 4], [8.2, 4]], thickness: 0.1}     # opening x in [8.2, 9.6]
    - {points: [[9.6, 4], [12, 4]], thickness: 0.1}
  regions:
    AreaA: [[0, 0], [6, 0], [6, 4], [0, 4]]
    AreaB: [[6, 0], [12, 0], [12, 4], [6, 4]]
    AreaC: [[0, 4], [6, 4], [6, 8], [0, 8]]
    AreaD: [[6, 4], [12, 4], [12, 8], [6, 8]]
  furniture:
    - {box: [1.2, 6.8, 1.6, 0.8], height: 0.75}          # desk in C
    - {box: [4.6, 6.8, 1.6, 0.8], height: 0.75}          # desk in C
    - {box: [8.0, 6.8, 1.6, 0.8], height: 0.75}          # desk in D
    - {box: [11.2, 6.0, 0.8, 1.6], height: 1.2}          # cabinet in D
    - {box: [4.5, 1.0, 1.2, 0.8], height: 0.75}          # table in A
    - {box: [9.0, 0.6, 1.6, 0.6], height: 0.75}          # bench in B
objects:
  - id: water_1
    class: water
    shape: {cylinder: [0.04, 0.25]}
    position: [1.2, 1.2]
    prior: {position: [2.0, 5.6]}
  - id: bag_1
    class: bag
    shape: {box: [0.35, 0.2, 0.45]}
    position: [2.0, 0.8]
    prior: {position: [9.4, 6.2]}
  - id: human_1
    class: human
    shape: person
    position: {one_of: [[3.0, 2.6], [9.5, 2.2]]}
robot:
  model: kinematic
  start: [10.5, 5.0, 3.14159]
  radius_m: 0.3
  camera: {width: 320, height: 240, fov_deg: 70, hz: 10, range_m: 6.0}
task:
  formula: "F(water & X F(bag & X F human@(AreaA | AreaB))) | F(bag & X F(water & X F human@(AreaA | AreaB)))"
  reach_m: 1.0
  cycles: 0
  weights: {prefix: 1.0, suffix: 1.0}
limits: {max_time_s: 300}
