# The paper's second hospital (V-RPC, Fig. 6): a long corridor with wards on both sides, a flight of
# stairs across the corridor, a sleeping (lying, static) patient in ward A where the nurse works, and
# visitors walking up and down. Task: forever visit the nurse in ward A, the doctor in the lab and a
# trash can. Every loop crosses the stairs and passes the sleeping patient.
name: hospital_large
map:
  size: [40.0, 24.0]
  walls:
    - [[0, 0], [40, 0], [40, 24], [0, 24], [0, 0]]       # outer wall
    # north side of the corridor (y = 14): doors of ward A, ward B, ward C, lab
    - [[0, 14], [7, 14]]
    - [[8.6, 14], [14, 14]]
    - [[15.6, 14], [23, 14]]
    - [[24.6, 14], [31, 14]]
    - [[32.6, 14], [40, 14]]
    - [[10, 14], [10, 24]]                               # ward A | ward B
    - [[20, 14], [20, 24]]                               # ward B | ward C
    - [[30, 14], [30, 24]]                               # ward C | lab
    # south side of the corridor (y = 10): doors of ward D, pharmacy, ward E
    - [[0, 10], [9, 10]]
    - [[10.6, 10], [17, 10]]
    - [[18.6, 10], [33, 10]]
    - [[34.6, 10], [40, 10]]
    - [[12, 0], [12, 10]]                                # ward D | pharmacy
    - [[26, 0], [26, 10]]                                # pharmacy | ward E
  regions:
    WardA: [[0, 14], [10, 14], [10, 24], [0, 24]]
    WardB: [[10, 14], [20, 14], [20, 24], [10, 24]]
    WardC: [[20, 14], [30, 14], [30, 24], [20, 24]]
    Lab: [[30, 14], [40, 14], [40, 24], [30, 24]]
    Corridor: [[0, 10], [40, 10], [40, 14], [0, 14]]
    WardD: [[0, 0], [12, 0], [12, 10], [0, 10]]
    Pharmacy: [[12, 0], [26, 0], [26, 10], [12, 10]]
    WardE: [[26, 0], [40, 0], [40, 10], [26, 10]]
  terrain:
    - {type: stairs, polygon: [[19.0, 10.1], [22.0, 10.1], [22.0, 13.9], [19.0, 13.9]], steps: 6,
       rise: 0.08, direction: [1, 0], profile: up_down}
  furniture:
    - {box: [2.0, 22.6, 2.2, 1.0], height: 0.6}          # beds in ward A
    - {box: [6.0, 22.6, 2.2, 1.0], height: 0.6}
    - {box: [13.0, 22.6, 2.2, 1.0], height: 0.6}         # beds in ward B
    - {box: [17.0, 22.6, 2.2, 1.0], height: 0.6}
    - {box: [25.0, 22.6, 2.2, 1.0], height: 0.6}         # bed in ward C
    - {box: [35.0, 20.0, 4.0, 1.0], height: 0.9}         # lab bench
    - {box: [3.0, 2.0, 2.2, 1.0], height: 0.6}           # beds in ward D
    - {box: [19.0, 5.0, 5.0, 1.0], height: 1.1}          # pharmacy counter
    - {box: [33.0, 2.0, 2.2, 1.0], height: 0.6}          # bed in ward E
objects:
  - id: nurse_1
    class: nurse
    shape: person
    position: [6.5, 18.5]
    prior: {position: [6.5, 18.5]}
  - id: patient_1
    class: patient
    shape: person
    posture: lying
    position: [3.5, 17.0]
    prior: {position: [3.5, 17.0]}
  - id: doctor_1
    class: doctor
    shape: person
    position: {one_of: [[35.0, 17.5], [36.5, 22.0]]}
    prior: {position: [35.0, 17.5]}
  - id: can_1
    class: can
    shape: {cylinder: [0.25, 0.8]}
    position: [12.5, 10.6]
    prior: {position: [12.5, 10.6]}
  - id: can_2
    class: can
    shape: {cylinder: [0.25, 0.8]}
    position: [28.0, 13.3]
  - id: visitor_1
    class: visitor
    shape: person
    motion: {type: patrol, waypoints: [[5, 12], [30, 12.8]], speed: 0.7, pause: 3.0}
  - id: visitor_2
    class: visitor
    shape: person
    motion: {type: patrol, waypoints: [[37, 11.5], [24, 11.2]], speed: 0.9, pause: 2.0}
  - id: visitor_3
    class: visitor
    shape: person
    motion: {type: patrol, waypoints: [[12, 17], [18, 19], [14, 20]], speed: 0.5, pause: 4.0}
  - id: visitor_4
    class: visitor
    shape: person
    motion: {type: patrol, waypoints: [[27, 16], [27, 20]], speed: 0.6, pause: 5.0}
robot:
  model: kinematic
  start: [2.0, 12.0, 0.0]
  radius_m: 0.3
  camera: {width: 320, height: 240, fov_deg: 70, hz: 10, range_m: 8.0}
task:
  formula: "GF nurse@WardA & GF doctor@Lab & GF can"
  reach_m: 1.0
  cycles: 1
  weights: {prefix: 1.0, suffix: 1.0}
limits: {max_time_s: 900}
