"""The scripted pilot: a deterministic expert that plays the same tools as a model."""
