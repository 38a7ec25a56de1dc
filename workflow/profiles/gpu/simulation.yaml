# Merged over config.yaml by the gpu profile: train on MuJoCo Warp.
simulation:
  backend: warp
  device: cuda:0
