name: head_on
duration: 700
start: {position: [300.0, 1000.0], psi_deg: 0.0}
mission: [{position: [1700.0, 1000.0]}]
tracking: {}
planner: !PgoaPlannerConfig {colreg: true}
moving_obstacles:
  - shape: [[-15, -4], [12, -4], [15, 0], [12, 4], [-15, 4]]
    motion: !ConstantVelocity {position: [1500.0, 1000.0], heading_deg: 180.0, speed: 2.0}
