#!/bin/sh
# A test that is one command line: its arguments (carnet_fuzz_target).
exec "$@"
