"""Datasets: LeRobot v3.0 writing, reading, validation, generation and HuggingFace-style loading."""
