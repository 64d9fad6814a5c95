workspace(name = "carnet_bench")

# Offline workspace: nothing here is downloaded. The three stand-ins below are
# declared first so that they win over the http_archive entries of Bazel
# 4.2.3's built-in WORKSPACE suffix (this machine has no internet).
local_repository(name = "rules_cc", path = "third_party/rules_cc")

local_repository(name = "rules_java", path = "third_party/rules_java")

local_repository(name = "remote_coverage_tools", path = "third_party/remote_coverage_tools")

load("//third_party:system_libs.bzl", "libtorch_repository", "system_library")

# LibTorch: Debian's 1.13.1 CPU build by default. An official (e.g. CUDA)
# LibTorch is used with --repo_env=LIBTORCH_DIR=/path/to/libtorch.
libtorch_repository(name = "libtorch")

system_library(
    name = "absl",
    debian_package = "libabsl-dev",
    headers = ["absl/status/statusor.h"],
    pkg_config = [
        "absl_flags",
        "absl_flags_parse",
        "absl_status",
        "absl_statusor",
        "absl_strings",
        "absl_str_format",
        "absl_synchronization",
        "absl_time",
        "absl_hash",
        "absl_random_random",
    ],
)

system_library(
    name = "opencv",
    debian_package = "libopencv-dev",
    headers = ["opencv2/core.hpp", "opencv2/imgcodecs.hpp", "opencv2/imgproc.hpp"],
    include_dirs = ["/usr/include/opencv4"],
    libs = ["opencv_imgcodecs", "opencv_imgproc", "opencv_core"],
)

system_library(
    name = "mujoco",
    debian_package = "libmujoco-dev",
    headers = ["mujoco/mujoco.h"],
    libs = ["mujoco"],
)

system_library(
    name = "osmesa",
    debian_package = "libosmesa6-dev",
    headers = ["GL/osmesa.h"],
    pkg_config = ["osmesa"],
)

system_library(
    name = "eigen",
    debian_package = "libeigen3-dev",
    headers = ["Eigen/Core"],
    pkg_config = ["eigen3"],
)

system_library(
    name = "gtest",
    debian_package = "libgtest-dev",
    headers = ["gtest/gtest.h", "gmock/gmock.h"],
    libs = ["gmock", "gtest_main", "gtest"],
    extra_linkopts = ["-lpthread"],
)

system_library(
    name = "benchmark",
    debian_package = "libbenchmark-dev",
    headers = ["benchmark/benchmark.h"],
    libs = ["benchmark"],
    extra_linkopts = ["-lpthread"],
)

system_library(
    name = "nlohmann_json",
    debian_package = "nlohmann-json3-dev",
    headers = ["nlohmann/json.hpp"],
)

system_library(
    name = "glog",
    debian_package = "libgoogle-glog-dev",
    headers = ["glog/logging.h"],
    libs = ["glog"],
)

system_library(
    name = "xxhash",
    debian_package = "libxxhash-dev",
    headers = ["xxhash.h"],
    libs = ["xxhash"],
)

# rosbag storage (Udacity importer, //data:udacity_bag). Its pkg-config file
# needs pluginlib.pc, which Debian does not ship, so the libraries are listed.
# rosbag/bag.h includes Debian's (ament-style) pluginlib and class_loader,
# whose headers sit one directory down.
system_library(
    name = "rosbag",
    debian_package = "librosbag-storage-dev",
    headers = ["rosbag/bag.h", "rosbag/view.h", "ros/time.h", "ros/serialization.h", "pluginlib/class_loader.hpp"],
    include_dirs = [
        "/usr/include/pluginlib",
        "/usr/include/class_loader",
        "/usr/include/ament_index_cpp",
        "/usr/include/rcpputils",
        "/usr/include/rcutils",
    ],
    libs = [
        "rosbag_storage",
        "roslz4",
        "rostime",
        "roscpp_serialization",
        "cpp_common",
        "console_bridge",
        "boost_filesystem",
        "boost_system",
        "bz2",
        "lz4",
        "class_loader",
        "ament_index_cpp",
        "rcpputils",
        "rcutils",
        "tinyxml2",
    ],
)
