# Configuration of the whole workflow. Validated at load against
# workflow/schemas/config.schema.yaml; every rule receives only the keys it uses
# (as `params:`), so editing one section reruns only the jobs that read it.

# Robots to run. Names are registry keys (src/quadpush/robots/registry.py).
robots: [go1, anymal_c, spot]

# Processes per training job (walker, teacher, student). Above 1, each job runs under
# torchrun, one process per GPU of one host (cuda:0..N-1 with backend warp; gloo on the
# CPU), splits its num_envs worlds between them and holds N of Snakemake's `gpu`
# resource. Changing it reruns nothing (README, "Training on a GPU, a cluster, several GPUs").
training_processes: 1

# Simulation settings shared by every stage.
simulation:
  # "primitive" fits capsules/boxes to mesh colliders (fast, used for training);
  # "original" keeps the Menagerie collision meshes.
  colliders: primitive
  timestep: 0.005        # physics dt [s]
  decimation: 4          # physics steps per policy step (50 Hz control)
  # CPU backend: MuJoCo C, one MjModel/MjData per world. "warp": MuJoCo Warp.
  backend: mujoco
  device: cpu            # torch device of training/evaluation: cpu, or cuda:N with backend warp
  seed: 0                # the worlds' draws; in training also torch's (initial weights, action noise)
  # Optional caps on the constraint solver's Newton and line-search iterations, for both
  # backends (default: the Menagerie models' 100 and 50, which every shipped policy used).
  # On a GPU every world of a batch iterates as long as its slowest one, so a cap of 10/10
  # made Go1 pushing physics 1.33x faster at 4,096 worlds under random commands, and a
  # Newton cap of 10 alone 1.15x in the states its teacher pushes in. The caps change the
  # physics, on MuJoCo C much more: under 10/10 nearly every Go1 and ANYmal-C evaluation
  # episode ended early, and a Newton cap of 10 alone cost Go1's teacher 8-9 points of ID
  # C1 (docs/benchmarks.md, "What the caps do to the CPU evaluation"). Retrain with a cap.
  # solver_iterations: 10
  # ls_iterations: 50     # the model's own; 10 is what broke MuJoCo C above
  # The solver's algorithm and tolerance, for both backends (default: the models' Newton
  # and 1e-8; MuJoCo Warp solves to at least 1e-6 whatever is set). On the GPU neither
  # pays: CG made Go1's pushing physics 4x slower, a tolerance of 1e-5 1.02x faster
  # (H100, 4,096 worlds; docs/benchmarks.md, "Solver settings at paper scale").
  # solver: newton        # or cg
  # solver_tolerance: 1.0e-8   # YAML reads 1e-8 without the ".0" as a string
  # The friction cones (default: the models' elliptic, which every shipped policy used).
  # Pyramidal cones made Go1's CPU evaluation cells about 1.4x faster and its GPU training
  # physics 1.82x (H100, 4,096 worlds), but cost the shipped teachers 5-12 points of ID C1
  # (docs/benchmarks.md, "What pyramidal friction cones do", "Pyramidal cones on the GPU").
  # cone: elliptic        # or pyramidal
  # Which friction the object's contacts take. "own" (used since 2026-12-23): the object's
  # colliders have contact priority, so every contact of the object takes its own sampled
  # coefficient, as the friction ranges below mean (and as a ground of 1.0 multiplied with
  # the object's gives in IsaacLab). "max" is MuJoCo's rule, the larger coefficient of the
  # two geoms: the floor's 1.0 then governs the object's sliding whatever its friction, and
  # a push at a Go1's trunk height tips half of its ID cylinders before sliding them
  # (python -m quadpush.benchmarks.tip_or_slide). ANYmal-C's shipped pushing policies
  # trained under "max"; Go1's (since 2026-12-25), Spot's teacher's last 1,618 iterations
  # and Spot's student under "own" (docs/modelling.md, "Simulation").
  object_friction: own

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

# Low-level walkers: velocity tracking, one per robot (IsaacLab / legged_gym velocity
# task conventions; docs/walkers.md explains each choice).
walker:
  episode_s: 20.0
  command_resample_s: 10.0
  zero_command_prob: 0.1          # share of commands that ask to stand still
  action_clip: 5.0
  push:                           # velocity kicks to the base (legged_gym style)
    interval_s: [2.0, 5.0]
    max_velocity: 0.5             # [m/s], per horizontal axis
  force:                          # sustained horizontal force on the base: an object's resistance
    interval_s: [1.0, 3.0]
    max_per_kg: 2.5               # [N per kg of robot mass], per horizontal axis
    bound: axis                   # axis: each axis within +-max_per_kg; magnitude: the planar force within max_per_kg
  termination:
    min_height_ratio: 0.5         # base below this share of standing height: fallen
    max_tilt: 1.0                 # [rad] base z axis from vertical: fallen
  rewards:                        # weights; every term but termination is multiplied by dt
    track_lin_vel: 1.5
    track_ang_vel: 0.75
    tracking_sigma: 0.25          # exp(-err^2 / sigma), legged_gym's tracking_sigma
    lin_vel_z: -2.0
    ang_vel_xy: -0.05
    orientation: -2.0
    base_height: 0.0              # on (base height - target)^2; 0: the walker picks its own height
    base_height_target_ratio: 1.0 # target as a share of the robot's standing height
    torques: -0.02                # on (torque / effort limit)^2 summed over joints
    joint_acc: -2.5e-7
    action_rate: -0.01
    feet_air_time: 0.5
    air_time_target: 0.3          # [s]
    stand_still: -0.5             # joint deviation from the default pose under a zero command
    termination: -10.0
  robot_rewards:                  # per-robot overrides of the weights above, e.g. {spot: {torques: -0.05}}
    # ANYmal-C walks low enough for its base to meet what it pushes (ID objects 0.30-0.525 m
    # tall). Left free, its walker of 1,000 GPU iterations walks at 0.49 m and its base passes
    # over the lower ones (docs/walkers.md, "Base height"); with it, all 1,000 walk at 0.36 m
    # (the walker shipped since 2026-12-21).
    anymal_c: {base_height: -50.0, base_height_target_ratio: 0.65}
  train:                          # PPO with rsl-rl-lib's OnPolicyRunner
    num_envs: 4096
    iterations: 1000
    num_steps_per_env: 24
    save_interval: 50             # checkpoint every this many iterations (resume after a kill)
    hidden_dims: [512, 256, 128]
    init_noise_std: 1.0
    learning_rate: 1.0e-3
    entropy_coef: 0.005
    num_learning_epochs: 5
    num_mini_batches: 4
    gamma: 0.99
    lam: 0.95
    desired_kl: 0.01
  # Use the walkers shipped in assets/pretrained/<robot>/ instead of training; robots
  # without a shipped walker, or listed in `retrain`, are trained.
  retrain: []
  report:                         # fixed, seeded evaluation of each walker
    # 256 episodes resolve a fall rate to 0.4 points (at 64 one fall is 1.6, against a 2%
    # target); 59-83 s a robot on 2 cores (2026-12-17). The first 64 commands are the 64 of before.
    num_envs: 256
    episode_s: 20.0
    seed: 1

# High-level pushing policy (Table I observations, Table II rewards).
pushing:
  high_level_decimation: 5        # walker steps per high-level step: 10 Hz
  episode_s: 20.0
  train_pool_size: 2048           # ID variants per family that training resets draw from
  reward_weights:                 # Table II
    intrinsic: 0.15
    extrinsic: 6.0
    behind_box: 1.0
    toward_goal_velocity: 2.0
    progress: 8.0
    pose_precision: 3.0
    yaw_precision: 2.5
    settle: 2.0
    tangent_penalty: 1.0
    success_dwell: 20.0
    micro_precision: 12.0
    upright_dense: 0.05
    upright_threshold: 2.0
    # Not in Table II: a one-off penalty when a world terminates (fall, object knocked over
    # or pushed away), not multiplied by dt. Without it a robot far from the goal earns
    # more by ending the episode (return ~0) than by staying (-41 to -45 on average
    # standing still, measured): a first CPU teacher learned to end every episode within
    # 0.5 s. -100 is more than twice what standing still costs (docs/modelling.md).
    termination: -100.0
  reward_constants:               # the paper leaves these unnamed; rationale per line
    sigma_int: 0.3      # [m] intrinsic kernel width: ~ a robot body length of approach
    # [m/rad] > 0 reads the extrinsic term's G_b, G_g as planar poses, a yaw error of 1 rad
    # counting as this many metres; 0 reads them as planar positions, as DESIGN.md fixes.
    # 1.0 because under 0 the reward pays a pusher that never turns the object most, and
    # Go1 teachers trained under 1.0 beat those trained under 0 (docs/modelling.md,
    # "Rewards"). Go1's shipped policies used 1.0, ANYmal-C's 0; Spot's teacher 0 for its first
    # 200 iterations and 1.0 after (not intended; docs/training_log.md), its student 1.0.
    extrinsic_yaw_length: 1.0
    d_e: 1.0            # [m] approach gate: shaping only once the robot is within reach
    delta: 0.05         # [m] progress clip per step: ~ 0.5 m/s at 10 Hz
    sigma_xy: 0.3       # [m] pose precision kernel: active well before C1
    d_xy: 0.6           # [m] pose precision gate
    sigma_psi: 0.35     # [rad] yaw precision kernel (~20 deg)
    d_psi: 0.4          # [m] yaw matters only near the goal
    sigma_v: 0.1        # [m/s] settle kernel
    d_s: 0.25           # [m] settle gate
    d_t: 0.5            # [m] tangent penalty gate
    K: 10               # [steps] dwell inside C1 before the dwell reward (1 s at 10 Hz)
    sigma_m: 0.05       # [m] micro precision kernel: the last centimetres
    d_m: 0.15           # [m] micro precision gate = C1 radius
    tau: 0.8            # upright threshold on cos(theta_up) (~37 deg)
    dwell_pos: 0.15     # [m] c_t counts steps inside C1 ...
    dwell_yaw_deg: 15.0 # ... position and yaw tolerances
  termination:
    object_tilt: 0.8    # [rad] object knocked over
    max_goal_distance: 4.0  # [m] object pushed far away from the goal (x size_scale)
  train:                # the teacher: PPO + ROA regularisation (rsl-rl-lib custom classes)
    num_envs: 4096
    iterations: 1500
    num_steps_per_env: 24
    save_interval: 50
    hidden_dims: [256, 128, 64]
    init_noise_std: 0.5
    # Optional floor on the action noise (rsl-rl's GaussianDistribution std_range): PPO shrinks
    # the noise as it converges, and a policy that has stopped exploring stops finding new
    # pushes (Spot's teacher twice, docs/training_log.md). Absent: no floor. At 0.15, Spot's
    # teacher resumed from iteration 1242 was level after 257 iterations and well above after
    # 418 (ID C1 53.2% / 39.4% against 32.0% / 26.2%; docs/training_log.md, twenty-sixth step),
    # after 750 (iteration 1992) 92.8% / 83.0% (twenty-ninth step), and after 1,157
    # (iteration 2399) 98.4% / 88.4% (thirtieth step); shipped with its student, both
    # trained under `--set pushing.train.min_noise_std=0.15`.
    # Set here since 2026-12-25 for every robot: Go1's paper-scale teacher (4,096 worlds, one
    # H100) stalled with its noise collapsed to [0.008, 0.015, 0.10] at ID C1 41.8% / 46.6%
    # by 30 minutes and stayed level to iteration 663; resumed under 0.15 (1,024 worlds, the
    # CPU) it reached 72.6% / 77.2% after 141 iterations (docs/training_log.md, thirty-second
    # and thirty-third steps). ANYmal-C's shipped policies trained without it (its noise reset
    # instead). From scratch under it at paper scale (one H100), Go1's teacher
    # reached ID C1 82.0% / 78.6% at iteration 416, 21.1 minutes of training, and 99.6% /
    # 97.6% (C2 99.4% / 96.8%) at iteration 591, 29.8 minutes: shipped with its student
    # (docs/training_log.md, thirty-fourth and thirty-fifth steps).
    min_noise_std: 0.15
    learning_rate: 1.0e-3
    entropy_coef: 0.005
    num_learning_epochs: 5
    num_mini_batches: 4
    gamma: 0.99
    lam: 0.95
    desired_kl: 0.01
  roa:                  # Fu et al. 2022; schedule [start, end, t0, T] in updates
    latent_dim: 8
    teacher_rnn_hidden_dim: 64
    student_rnn_hidden_dim: 256
    reg_coef_schedule: [0.0, 0.1, 300, 700]   # authors: [0, 0.1, 3000, 7000] over 10k+ updates
    student_rollout_every: 20
    adaptation_learning_rate: 1.0e-3
  student:              # adaptation-only iterations after the teacher: student acts, encoder learns
    iterations: 200
  # Use the teacher/student shipped in assets/pretrained/<robot>/ unless listed here
  # or the robot's walker trains (walker.retrain, or no walker shipped).
  retrain: []

# Evaluation suites and the paper outputs.
evaluation:
  policies: [teacher, student]
  criteria:             # success at the episode's end: position [m] and yaw [deg] tolerances
    C1: {position: 0.15, yaw_deg: 15.0}
    C2: {position: 0.10, yaw_deg: 10.0}
  mcap_episodes: 3      # episodes of each evaluation written as MCAP logs
