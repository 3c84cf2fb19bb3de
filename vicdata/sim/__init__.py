"""Simulation: MJCF model of vehicle + wall, physics stepping, the dm_control task and the batched stepper."""
