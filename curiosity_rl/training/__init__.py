"""Training loop pieces: configuration, run management."""
