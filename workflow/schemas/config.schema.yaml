$schema: "https://json-schema.org/draft/2020-12/schema"
title: quadpush workflow configuration
description: >
  Schema of config.yaml. Unknown keys are errors (additionalProperties: false), so a
  misspelt key stops the workflow with its path instead of being silently ignored.
  Ranges are [low, high] pairs; src/quadpush/config.py also checks low < high.
type: object
additionalProperties: false
required: [robots, simulation, objects, walker, pushing, evaluation]
$defs:
  ppo_train:
    type: object
    additionalProperties: false
    required: [num_envs, iterations, num_steps_per_env, save_interval, hidden_dims, init_noise_std, learning_rate, entropy_coef, num_learning_epochs, num_mini_batches, gamma, lam, desired_kl]
    properties:
      num_envs: {type: integer, minimum: 1}
      iterations: {type: integer, minimum: 1}
      num_steps_per_env: {type: integer, minimum: 1}
      save_interval: {type: integer, minimum: 1}
      hidden_dims: {type: array, items: {type: integer, minimum: 1}, minItems: 1}
      init_noise_std: {type: number, exclusiveMinimum: 0}
      # Optional floor on the action noise (rsl-rl's GaussianDistribution std_range); absent: none.
      min_noise_std: {type: number, exclusiveMinimum: 0}
      learning_rate: {type: number, exclusiveMinimum: 0}
      entropy_coef: {type: number, minimum: 0}
      num_learning_epochs: {type: integer, minimum: 1}
      num_mini_batches: {type: integer, minimum: 1}
      gamma: {type: number, exclusiveMinimum: 0, maximum: 1}
      lam: {type: number, exclusiveMinimum: 0, maximum: 1}
      desired_kl: {type: number, exclusiveMinimum: 0}
  walker_reward_overrides:
    type: object
    propertyNames: {enum: [track_lin_vel, track_ang_vel, tracking_sigma, lin_vel_z, ang_vel_xy, orientation, base_height, base_height_target_ratio, torques, joint_acc, action_rate, feet_air_time, air_time_target, stand_still, termination]}
    additionalProperties: {type: number}
  walker_rewards:
    allOf:
      - {$ref: "#/$defs/walker_reward_overrides"}
      - required: [track_lin_vel, track_ang_vel, tracking_sigma, lin_vel_z, ang_vel_xy, orientation, base_height, base_height_target_ratio, torques, joint_acc, action_rate, feet_air_time, air_time_target, stand_still, termination]
  range:
    type: array
    items: {type: number}
    minItems: 2
    maxItems: 2
    increasing: true
  int_range:
    type: array
    items: {type: integer}
    minItems: 2
    maxItems: 2
    increasing: true
  range_map:
    type: object
    additionalProperties: {$ref: "#/$defs/range"}
  family:
    type: object
    additionalProperties: false
    required: [id, ood_geometry, ood_physics]
    properties:
      id: {$ref: "#/$defs/range_map"}
      ood_geometry: {$ref: "#/$defs/range_map"}
      ood_physics: {$ref: "#/$defs/range_map"}
properties:
  training_processes: {type: integer, minimum: 1}
  robots:
    type: array
    minItems: 1
    uniqueItems: true
    items: {enum: [go1, anymal_c, spot]}
  simulation:
    type: object
    additionalProperties: false
    required: [colliders, timestep, decimation, backend, device, seed]
    properties:
      colliders: {enum: [primitive, original]}
      timestep: {type: number, exclusiveMinimum: 0, maximum: 0.02}
      decimation: {type: integer, minimum: 1}
      backend: {enum: [mujoco, warp]}
      device: {type: string, pattern: "^(cpu|cuda(:[0-9]+)?)$"}
      seed: {type: integer, minimum: 0}
      solver_iterations: {type: [integer, "null"], minimum: 1}
      ls_iterations: {type: [integer, "null"], minimum: 1}
      solver: {enum: [newton, cg, null]}
      solver_tolerance: {type: [number, "null"], exclusiveMinimum: 0}
      cone: {enum: [elliptic, pyramidal, null]}
      object_friction: {enum: [max, own]}
  objects:
    type: object
    additionalProperties: false
    required: [variants_per_suite, robot_scale, families, unseen, coacd, episode]
    properties:
      variants_per_suite: {type: integer, minimum: 1}
      robot_scale:
        type: object
        additionalProperties:
          type: object
          additionalProperties: false
          required: [size_scale, mass_scale]
          properties:
            size_scale: {type: number, exclusiveMinimum: 0}
            mass_scale: {type: number, exclusiveMinimum: 0}
      families:
        type: object
        additionalProperties: false
        required: [cuboid, cylinder]
        properties:
          cuboid:
            allOf:
              - {$ref: "#/$defs/family"}
              - properties:
                  id:
                    required: [size_x, size_y, size_z, mass, friction, com_offset]
                    propertyNames: {enum: [size_x, size_y, size_z, mass, friction, com_offset]}
                  ood_geometry:
                    propertyNames: {enum: [size_x, size_y, size_z]}
                  ood_physics:
                    propertyNames: {enum: [mass, friction]}
          cylinder:
            allOf:
              - {$ref: "#/$defs/family"}
              - properties:
                  id:
                    required: [radius, height, mass, friction, com_offset]
                    propertyNames: {enum: [radius, height, mass, friction, com_offset]}
                  ood_geometry:
                    propertyNames: {enum: [radius, height]}
                  ood_physics:
                    propertyNames: {enum: [mass, friction]}
      unseen:
        type: object
        additionalProperties: false
        required: [prototypes_per_shape, mass, friction, com_offset, shapes, meshes]
        properties:
          prototypes_per_shape: {type: integer, minimum: 1}
          mass: {$ref: "#/$defs/range"}
          friction: {$ref: "#/$defs/range"}
          com_offset: {$ref: "#/$defs/range"}
          shapes:
            type: object
            additionalProperties: false
            properties:
              chair:
                type: object
                additionalProperties: false
                required: [seat_width, seat_depth, seat_height, seat_thickness, leg_thickness, back_height, back_thickness]
                properties:
                  seat_width: {$ref: "#/$defs/range"}
                  seat_depth: {$ref: "#/$defs/range"}
                  seat_height: {$ref: "#/$defs/range"}
                  seat_thickness: {$ref: "#/$defs/range"}
                  leg_thickness: {$ref: "#/$defs/range"}
                  back_height: {$ref: "#/$defs/range"}
                  back_thickness: {$ref: "#/$defs/range"}
              l_block:
                type: object
                additionalProperties: false
                required: [length, width, arm_width, height]
                properties:
                  length: {$ref: "#/$defs/range"}
                  width: {$ref: "#/$defs/range"}
                  arm_width: {$ref: "#/$defs/range"}
                  height: {$ref: "#/$defs/range"}
              star_prism:
                type: object
                additionalProperties: false
                required: [outer_radius, inner_ratio, points, height]
                properties:
                  outer_radius: {$ref: "#/$defs/range"}
                  inner_ratio: {$ref: "#/$defs/range"}
                  points: {$ref: "#/$defs/int_range"}
                  height: {$ref: "#/$defs/range"}
          meshes:
            type: object
            additionalProperties:
              type: object
              additionalProperties: false
              required: [path]
              properties:
                path: {type: string, pattern: "\\.(obj|OBJ|stl|STL)$"}
                scale: {type: number, exclusiveMinimum: 0}
      coacd:
        type: object
        additionalProperties: false
        required: [threshold, max_convex_hull, preprocess_resolution, mcts_iterations, seed]
        properties:
          threshold: {type: number, exclusiveMinimum: 0, maximum: 1}
          max_convex_hull: {type: integer, minimum: 1}
          preprocess_resolution: {type: integer, minimum: 10}
          mcts_iterations: {type: integer, minimum: 1}
          seed: {type: integer, minimum: 0}
      episode:
        type: object
        additionalProperties: false
        required: [robot_distance, robot_heading_noise, goal_distance, goal_yaw_offset]
        properties:
          robot_distance: {$ref: "#/$defs/range"}
          robot_heading_noise: {type: number, minimum: 0}
          goal_distance: {$ref: "#/$defs/range"}
          goal_yaw_offset: {$ref: "#/$defs/range"}
  walker:
    type: object
    additionalProperties: false
    required: [episode_s, command_resample_s, zero_command_prob, action_clip, push, force, termination, rewards, robot_rewards, train, retrain, report]
    properties:
      train: {$ref: "#/$defs/ppo_train"}
      retrain:
        type: array
        items: {enum: [go1, anymal_c, spot]}
      report:
        type: object
        additionalProperties: false
        required: [num_envs, episode_s, seed]
        properties:
          num_envs: {type: integer, minimum: 1}
          episode_s: {type: number, exclusiveMinimum: 0}
          seed: {type: integer, minimum: 0}
      episode_s: {type: number, exclusiveMinimum: 0}
      command_resample_s: {type: number, exclusiveMinimum: 0}
      zero_command_prob: {type: number, minimum: 0, maximum: 1}
      action_clip: {type: number, exclusiveMinimum: 0}
      push:
        type: object
        additionalProperties: false
        required: [interval_s, max_velocity]
        properties:
          interval_s: {$ref: "#/$defs/range"}
          max_velocity: {type: number, minimum: 0}
      force:
        type: object
        additionalProperties: false
        required: [interval_s, max_per_kg, bound]
        properties:
          interval_s: {$ref: "#/$defs/range"}
          max_per_kg: {type: number, minimum: 0}
          bound: {enum: [axis, magnitude]}
      termination:
        type: object
        additionalProperties: false
        required: [min_height_ratio, max_tilt]
        properties:
          min_height_ratio: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
          max_tilt: {type: number, exclusiveMinimum: 0}
      rewards: {$ref: "#/$defs/walker_rewards"}
      robot_rewards:
        type: object
        propertyNames: {enum: [go1, anymal_c, spot]}
        additionalProperties: {$ref: "#/$defs/walker_reward_overrides"}
  pushing:
    type: object
    additionalProperties: false
    required: [high_level_decimation, episode_s, train_pool_size, reward_weights, reward_constants, termination, train, roa, student, retrain]
    properties:
      retrain:
        type: array
        items: {enum: [go1, anymal_c, spot]}
      train: {$ref: "#/$defs/ppo_train"}
      roa:
        type: object
        additionalProperties: false
        required: [latent_dim, teacher_rnn_hidden_dim, student_rnn_hidden_dim, reg_coef_schedule, student_rollout_every, adaptation_learning_rate]
        properties:
          latent_dim: {type: integer, minimum: 1}
          teacher_rnn_hidden_dim: {type: integer, minimum: 1}
          student_rnn_hidden_dim: {type: integer, minimum: 1}
          reg_coef_schedule: {type: array, items: {type: number, minimum: 0}, minItems: 4, maxItems: 4}
          student_rollout_every: {type: integer, minimum: 2}
          adaptation_learning_rate: {type: number, exclusiveMinimum: 0}
      student:
        type: object
        additionalProperties: false
        required: [iterations]
        properties:
          iterations: {type: integer, minimum: 0}
      high_level_decimation: {type: integer, minimum: 1}
      episode_s: {type: number, exclusiveMinimum: 0}
      train_pool_size: {type: integer, minimum: 1}
      reward_weights:
        type: object
        required: &weights [intrinsic, extrinsic, behind_box, toward_goal_velocity, progress, pose_precision, yaw_precision, settle, tangent_penalty, success_dwell, micro_precision, upright_dense, upright_threshold, termination]
        propertyNames: {enum: *weights}
        additionalProperties: {type: number}
      reward_constants:
        type: object
        additionalProperties: false
        required: [sigma_int, extrinsic_yaw_length, d_e, delta, sigma_xy, d_xy, sigma_psi, d_psi, sigma_v, d_s, d_t, K, sigma_m, d_m, tau, dwell_pos, dwell_yaw_deg]
        patternProperties:
          "^extrinsic_yaw_length$": {type: number, minimum: 0}
          "^K$": {type: integer, minimum: 1}
          "^(sigma_int|d_e|delta|sigma_xy|d_xy|sigma_psi|d_psi|sigma_v|d_s|d_t|sigma_m|d_m|tau|dwell_pos|dwell_yaw_deg)$": {type: number, exclusiveMinimum: 0}
      termination:
        type: object
        additionalProperties: false
        required: [object_tilt, max_goal_distance]
        properties:
          object_tilt: {type: number, exclusiveMinimum: 0}
          max_goal_distance: {type: number, exclusiveMinimum: 0}
  evaluation:
    type: object
    additionalProperties: false
    required: [policies, criteria, mcap_episodes]
    properties:
      policies:
        type: array
        minItems: 1
        uniqueItems: true
        items: {enum: [teacher, student]}
      criteria:
        type: object
        minProperties: 1
        additionalProperties:
          type: object
          additionalProperties: false
          required: [position, yaw_deg]
          properties:
            position: {type: number, exclusiveMinimum: 0}
            yaw_deg: {type: number, exclusiveMinimum: 0}
      mcap_episodes: {type: integer, minimum: 0}
