# Parity fixtures of the reference PyTorch implementation (README.md here):
# tests read them from their runfiles as testdata/golden/<file>.pt.
package(default_visibility = ["//visibility:public"])

filegroup(
    name = "golden",
    srcs = glob(["*.pt"]),
)
