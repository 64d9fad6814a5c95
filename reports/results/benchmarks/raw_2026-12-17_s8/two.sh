#!/usr/bin/env bash
/work/bench_s8/cold_ci.sh /work/s8_cold_new new8
/work/bench_s8/cold_ci.sh /work/s8_cold_old old8
