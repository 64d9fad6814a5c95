# Project build macros (defs.bzl).

exports_files(["run_args.sh"])
