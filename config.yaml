# Configuration of the whole workflow. Validated at load against
# workflow/schemas/config.schema.yaml; every rule receives only the keys it uses
# (as `params:`), so editing one section reruns only the jobs that read it.

# Robots to run. Names are registry keys (src/quadpush/robots/registry.py).
robots: [go1, anymal_c, spot]

# Simulation settings shared by every stage.
simulation:
  # "primitive" fits capsules/boxes to mesh colliders (fast, used for training);
  # "original" keeps the Menagerie collision meshes.
  colliders: primitive
  timestep: 0.005        # physics dt [s]
  decimation: 4          # physics steps per policy step (50 Hz control)
  # CPU backend: MuJoCo C, one MjModel/MjData per world. "warp": MuJoCo Warp.
  backend: mujoco
  seed: 0

# Objects: procedural families, suites and their variant tables.
objects:
  # Rows per (robot, suite, family) variant table = episodes per Table III cell.
  variants_per_suite: 500
  # Every range below is for the Go1 (12 kg). For other robots sizes are multiplied
  # by size_scale and masses by mass_scale (a 12 kg Go1 cannot push what a 50 kg Spot can).
  robot_scale:
    go1: {size_scale: 1.0, mass_scale: 1.0}
    anymal_c: {size_scale: 1.5, mass_scale: 3.0}
    spot: {size_scale: 1.6, mass_scale: 3.5}
  # In-distribution (training) ranges per family, [low, high]. Sizes are full extents [m].
  families:
    cuboid:
      id:
        size_x: [0.30, 0.55]
        size_y: [0.30, 0.55]
        size_z: [0.20, 0.35]
        mass: [1.0, 4.0]
        friction: [0.4, 0.8]
        com_offset: [-0.03, 0.03]   # per axis, [m] before size scaling
      # OOD ranges are outer bounds: samples come from the part outside the ID range.
      ood_geometry:
        size_x: [0.18, 0.80]
        size_y: [0.18, 0.80]
        size_z: [0.15, 0.45]
      ood_physics:
        mass: [0.5, 7.0]
        friction: [0.2, 1.1]
    cylinder:
      id:
        radius: [0.15, 0.28]
        height: [0.20, 0.35]
        mass: [1.0, 4.0]
        friction: [0.4, 0.8]
        com_offset: [-0.03, 0.03]
      ood_geometry:
        radius: [0.10, 0.40]
        height: [0.15, 0.45]
      ood_physics:
        mass: [0.5, 7.0]
        friction: [0.2, 1.1]
  # Unseen geometries: procedural shapes no training set contains, decomposed with CoACD.
  # Dimensions are sampled per prototype; each prototype is decomposed once and cached.
  unseen:
    prototypes_per_shape: 3
    mass: [1.0, 4.0]
    friction: [0.4, 0.8]
    com_offset: [-0.02, 0.02]   # from the mesh's own centre of mass, per axis [m]
    shapes:
      chair:
        seat_width: [0.38, 0.50]
        seat_depth: [0.38, 0.50]
        seat_height: [0.25, 0.35]
        seat_thickness: [0.03, 0.05]
        leg_thickness: [0.03, 0.05]
        back_height: [0.20, 0.35]
        back_thickness: [0.03, 0.05]
      l_block:
        length: [0.40, 0.60]
        width: [0.30, 0.45]
        arm_width: [0.12, 0.20]
        height: [0.20, 0.35]
      star_prism:
        outer_radius: [0.20, 0.30]
        inner_ratio: [0.45, 0.65]
        points: [5, 6]
        height: [0.20, 0.35]
    # OBJ/STL files that also become unseen objects, as {name: {path, scale}}; paths are
    # relative to the workflow directory. Each is decomposed with CoACD like the shapes.
    meshes: {}
  # CoACD settings (https://github.com/SarahWeiii/CoACD): concavity threshold and
  # hull budget trade collision fidelity for simulation cost.
  coacd:
    threshold: 0.08
    max_convex_hull: 12
    preprocess_resolution: 40
    mcts_iterations: 60
    seed: 0
  # Episode initial conditions (sampled per variant row, scaled by size_scale).
  episode:
    robot_distance: [0.45, 0.8]    # robot base to the object's bounding circle at reset [m]
    robot_heading_noise: 0.4       # robot yaw about "facing the object" [rad]
    goal_distance: [1.0, 2.0]      # object to goal [m]
    goal_yaw_offset: [-0.6, 0.6]   # goal yaw minus object yaw [rad]
