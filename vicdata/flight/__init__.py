"""Real-flight logs: MCAP ingestion into the dataset schema, export of sim rollouts to MCAP,
flight-like synthetic logs and sim-vs-flight comparison."""
