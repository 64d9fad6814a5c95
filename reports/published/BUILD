# The paper's published tables and claims as data (README.md here): read by
# the runner, the renderer and their tests from runfiles as
# reports/published/published.json.
package(default_visibility = ["//visibility:public"])

filegroup(
    name = "published",
    srcs = ["published.json"],
)
