// Fuzz target: the Udacity rosbag importer (data/udacity_bag.h): Debian's
// rosbag_storage reading the bag's records and chunks, our message decoder,
// image decoding and the stamp alignment. Input member: "in.bag".
#include "absl/strings/str_cat.h"
#include "core/fuzz_target.h"
#include "data/dataset_writer.h"
#include "data/udacity_bag.h"
#include "data/udacity_bag_testing.h"

namespace carnet::data {
namespace {

absl::Status Run(const fuzz::Bundle& input, const std::string& scratch) {
  if (absl::Status st = fuzz::WriteBundle(input, scratch); !st.ok()) return st;
  UdacityBagOptions options;
  options.cameras = {"center", "left"};
  options.size = 4;
  absl::StatusOr<std::unique_ptr<DatasetWriter>> writer = DatasetWriter::Create(
      scratch + "/out", UdacitySchema({"front", "left"}, options.size), {"udacity_bag", "", 0});
  if (!writer.ok()) return writer.status();
  ImportStats stats;
  if (absl::Status st = ImportUdacityBag(scratch + "/in.bag", "bag", options, **writer, &stats); !st.ok()) return st;
  return (*writer)->Finish();
}

absl::StatusOr<std::vector<fuzz::Bundle>> Seeds(const std::string& scratch) {
  std::vector<fuzz::Bundle> seeds;
  for (uint32_t compression : {0u, 1u, 2u}) {  // uncompressed, bz2, lz4
    testing::TestBagSpec spec;
    spec.compression = compression;
    const std::string dir = absl::StrCat(scratch, "/bag", compression);
    if (absl::Status st = fuzz::WriteBundle({}, dir); !st.ok()) return st;
    if (!testing::WriteTestBag(dir + "/in.bag", spec)) return absl::InternalError("cannot write a seed bag");
    absl::StatusOr<fuzz::Bundle> bundle = fuzz::ReadBundleDir(dir);
    if (!bundle.ok()) return bundle.status();
    seeds.push_back(*std::move(bundle));
  }
  return seeds;
}

}  // namespace
}  // namespace carnet::data

carnet::fuzz::Target MakeTarget() { return {carnet::data::Run, carnet::data::Seeds}; }

CARNET_FUZZ_TARGET(MakeTarget)
