# Project build macros (defs.bzl).
