"""Batch-first control math: rotations, gain schedule, impedance law, actuator, reward.

Every function takes arrays with a leading batch axis; the dm_control task calls
them with a batch of one and the batched stepper with many.
"""
