"""Deploying a student on a vehicle: the onboard step exported to ONNX and to C, parity and replay."""
