"""The simulated robot: MuJoCo physics stepped per control period, disturbances, sensors, falls, ground truth, the log."""
