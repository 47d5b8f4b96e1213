"""RRT*former sampler: training, ONNX export and smoke-test tools (see README.md)."""
