# The paper's simulation 1 (V-RPC, Fig. 4): rooms A, B, C and the corridor/platform D.
# Task: forever visit a nurse in room A, a doctor in room B or C, and any trash can.
# The prior map places the doctor in room B, but the doctor "may walk around between room B and
# room C": here the doctor is in room C at first, walks to room B at t = 40 s (arriving at 66 s),
# back to C at 216 s, and so on. Trash can a, unknown to the prior map, stands in D closer to the
# route from C than the known trash can b on the platform. The task loops twice (cycles: 2), so
# the run shows the return to the nurse that closes the paper's loop: gate at B, the doctor found
# in C, greedy can a, back to the nurse, then a second gate at C (the doctor has walked to B), the
# doctor found in B and a can again.
name: hospital
map:
  size: [24.0, 16.0]
  walls:
    - [[0, 0], [24, 0], [24, 16], [0, 16], [0, 0]]      # outer wall
    - [[0, 6], [5, 6]]                                   # room A's north wall, door x in [5, 6.6]
    - [[6.6, 6], [8, 6], [8, 0]]                          # ... and its east wall
    - [[0, 10], [3, 10]]                                 # north corridor wall (storage), door [3, 4.4]
    - [[4.4, 10], [11, 10]]                              # ... door of room B x in [11, 12.6]
    - [[12.6, 10], [19, 10]]                             # ... door of room C x in [19, 20.6]
    - [[20.6, 10], [24, 10]]
    - [[8, 10], [8, 16]]                                 # storage | room B
    - [[16, 10], [16, 16]]                               # room B | room C
  regions:
    RoomA: [[0, 0], [8, 0], [8, 6], [0, 6]]
    RoomB: [[8, 10], [16, 10], [16, 16], [8, 16]]
    RoomC: [[16, 10], [24, 10], [24, 16], [16, 16]]
    CorridorD: [[8, 0], [24, 0], [24, 10], [0, 10], [0, 6], [8, 6]]
    Storage: [[0, 10], [8, 10], [8, 16], [0, 16]]
  furniture:
    - {box: [2.0, 1.5, 1.6, 0.8], height: 0.75}          # desk in room A
    - {box: [10.2, 14.6, 2.0, 1.0], height: 0.6}         # bed in room B
    - {box: [14.0, 14.6, 2.0, 1.0], height: 0.6}         # bed in room B
    - {box: [22.0, 14.6, 2.0, 1.0], height: 0.6}         # bed in room C
    - {box: [2.0, 14.0, 1.2, 2.4], height: 1.8}          # shelves in storage
    - {box: [14.0, 3.0, 2.0, 1.0], height: 0.9}          # counter on the platform
objects:
  - id: nurse_1
    class: nurse
    shape: person
    position: [4.0, 3.5]
    prior: {position: [4.0, 3.5]}
  - id: doctor_1
    class: doctor
    shape: person
    position: [20.0, 12.5]
    motion:                                              # C → B → C → B → C through the doors
      type: script                                       # [t, x, y], walking at 0.6 m/s
      keyframes: [[0, 20, 12.5], [40, 20, 12.5], [42.5, 19.8, 11], [46.2, 19.8, 8.8],
                  [59.5, 11.8, 8.8], [63.2, 11.8, 11], [65.7, 12, 12.5], [215.7, 12, 12.5],
                  [218.2, 11.8, 11], [221.9, 11.8, 8.8], [235.2, 19.8, 8.8], [238.9, 19.8, 11],
                  [241.4, 20, 12.5], [391.4, 20, 12.5], [393.9, 19.8, 11], [397.6, 19.8, 8.8],
                  [410.9, 11.8, 8.8], [414.6, 11.8, 11], [417.1, 12, 12.5], [567.1, 12, 12.5],
                  [569.6, 11.8, 11], [573.3, 11.8, 8.8], [586.6, 19.8, 8.8], [590.3, 19.8, 11],
                  [592.8, 20, 12.5]]
    prior: {position: [12.0, 12.5]}
  - id: can_b
    class: can
    shape: {cylinder: [0.25, 0.8]}
    position: [21.0, 2.0]
    prior: {position: [21.0, 2.0]}
  - id: can_a
    class: can
    shape: {cylinder: [0.25, 0.8]}
    position: [16.5, 7.0]
robot:
  model: kinematic
  start: [2.0, 8.0, 0.0]
  radius_m: 0.3
  camera: {width: 320, height: 240, fov_deg: 70, hz: 10, range_m: 8.0}
task:
  formula: "GF nurse@RoomA & GF doctor@(RoomB | RoomC) & GF can"
  reach_m: 1.0
  cycles: 2
  weights: {prefix: 1.0, suffix: 1.0}
limits: {max_time_s: 600}
