"""The tracker's factor graph: keys, noise models and factors, each with one home."""
