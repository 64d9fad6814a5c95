# The PyTorch reference of the training step (README.md here).
package(default_visibility = ["//visibility:public"])

exports_files(["train_step.py"])
