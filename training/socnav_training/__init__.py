"""Training of socnav's learned models (PyTorch), exported to ONNX for the Rust plugins."""
