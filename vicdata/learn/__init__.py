"""Students: behaviour cloning, a scikit-learn baseline, DAgger and PPO fine-tuning."""
