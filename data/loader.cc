#include "data/loader.h"

#include <ATen/ATen.h>

#include <array>
#include <condition_variable>
#include <cstdlib>
#include <map>
#include <mutex>
#include <thread>

#include "absl/strings/str_cat.h"
#include "core/seeding.h"
#include "core/status_macros.h"
#include "data/model_input.h"
#include "data/permutation.h"

namespace carnet::data {
namespace {

// Fixed-size float buffers for batch frames, reused so that a batch does not
// pay page faults on fresh memory. Buffers return here when the last tensor
// viewing them dies; at most `keep` idle buffers are retained.
class BufferPool : public std::enable_shared_from_this<BufferPool> {
 public:
  BufferPool(size_t floats, size_t keep) : floats_(floats), keep_(keep) {}
  ~BufferPool() {
    for (float* p : free_) std::free(p);
  }
  float* Acquire() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (!free_.empty()) {
        float* p = free_.back();
        free_.pop_back();
        return p;
      }
    }
    return static_cast<float*>(std::aligned_alloc(64, ((floats_ * sizeof(float) + 63) / 64) * 64));
  }
  void Release(float* p) {
    std::lock_guard<std::mutex> lock(mu_);
    if (free_.size() < keep_) {
      free_.push_back(p);
    } else {
      std::free(p);
    }
  }

 private:
  size_t floats_;
  size_t keep_;
  std::mutex mu_;
  std::vector<float*> free_;
};

}  // namespace

struct Loader::Impl {
  const Dataset* dataset = nullptr;
  std::vector<Window> samples;
  LoaderOptions options;
  int width = 0, height = 0;  // output frame size
  std::vector<int> sensor_columns;
  int throttle = 0, steer = 0, brake = 0;  // columns in the dataset's sensor row
  std::shared_ptr<BufferPool> pool;

  std::mutex mu;
  std::condition_variable cv;
  bool stop = false;
  int64_t next = 0;   // the batch Next() returns
  int64_t claim = 0;  // the next batch a worker prepares
  std::map<int64_t, absl::StatusOr<Batch>> ready;
  std::map<int64_t, std::shared_ptr<const std::vector<int64_t>>> orders;  // epoch -> permutation
  std::vector<std::thread> workers;

  int64_t BatchesPerEpoch() const {
    const int64_t n = static_cast<int64_t>(samples.size()), b = options.batch_size;
    return options.drop_last ? n / b : (n + b - 1) / b;
  }

  // The sample order of `epoch` (computed once, shared by the workers).
  std::shared_ptr<const std::vector<int64_t>> Order(int64_t epoch) {
    std::lock_guard<std::mutex> lock(mu);
    auto it = orders.find(epoch);
    if (it != orders.end()) return it->second;
    std::shared_ptr<std::vector<int64_t>> order;
    if (options.shuffle) {
      order = std::make_shared<std::vector<int64_t>>(SeededPermutation(
          static_cast<int64_t>(samples.size()), DeriveSeed(options.seed, absl::StrCat("epoch_", epoch))));
    } else {
      order = std::make_shared<std::vector<int64_t>>(samples.size());
      for (size_t i = 0; i < samples.size(); ++i) (*order)[i] = static_cast<int64_t>(i);
    }
    // Epochs the consumer has left behind are no longer needed.
    const int64_t current = next / BatchesPerEpoch();
    for (auto o = orders.begin(); o != orders.end();) o = o->first < current ? orders.erase(o) : std::next(o);
    orders[epoch] = order;
    return order;
  }

  absl::StatusOr<Batch> Build(int64_t position) {
    const int64_t per_epoch = BatchesPerEpoch();
    Batch batch;
    batch.position = position;
    batch.epoch = position / per_epoch;
    batch.index_in_epoch = position % per_epoch;
    const auto order = Order(batch.epoch);
    const int64_t begin = batch.index_in_epoch * options.batch_size;
    const int64_t end = std::min<int64_t>(begin + options.batch_size, static_cast<int64_t>(samples.size()));
    const int64_t b = end - begin;
    const int t_frames = options.window.num_frames;
    const int64_t s_cols = static_cast<int64_t>(sensor_columns.size());
    const int64_t out_pixels = int64_t{width} * height;

    float* frames = pool->Acquire();
    std::shared_ptr<BufferPool> keep = pool;
    batch.frames = at::from_blob(
        frames, {b, t_frames, 1, height, width}, [keep](void* p) { keep->Release(static_cast<float*>(p)); },
        at::TensorOptions().dtype(at::kFloat));
    batch.sensors = at::empty({b, t_frames, s_cols}, at::kFloat);
    batch.labels = at::empty({b}, at::kLong);
    float* sensors_out = batch.sensors.data_ptr<float>();
    int64_t* labels_out = batch.labels.data_ptr<int64_t>();

    const DatasetSchema& schema = dataset->schema();
    const bool resize = width != schema.width || height != schema.height;
    std::vector<uint8_t> raw(static_cast<size_t>(schema.width) * schema.height);
    std::vector<uint8_t> small(resize ? static_cast<size_t>(out_pixels) : 0);
    std::vector<float> row(schema.sensors.size());
    for (int64_t i = 0; i < b; ++i) {
      const Window& w = samples[(*order)[begin + i]];
      batch.windows.push_back(w);
      for (int k = 0; k < t_frames; ++k) {
        const int64_t step = FrameStep(w, options.window, k);
        RETURN_IF_ERROR(dataset->ReadGray(w.log, step, w.camera, raw.data()));
        RETURN_IF_ERROR(dataset->ReadSensors(w.log, step, row.data()));
        const uint8_t* src = raw.data();
        if (resize) {
          ResizeGray(raw.data(), schema.width, schema.height, small.data(), width, height);
          src = small.data();
        }
        GrayToUnit(src, out_pixels, frames + (i * t_frames + k) * out_pixels);
        float* srow = sensors_out + (i * t_frames + k) * s_cols;
        for (int64_t c = 0; c < s_cols; ++c) srow[c] = row[sensor_columns[c]];
        if (k == t_frames - 1) labels_out[i] = ActionClass(row[throttle], row[steer], row[brake], options.classes);
      }
    }
    return batch;
  }

  void Work() {
    std::unique_lock<std::mutex> lock(mu);
    while (true) {
      cv.wait(lock, [&] { return stop || claim < next + options.prefetch_batches; });
      if (stop) return;
      const int64_t position = claim++;
      lock.unlock();
      absl::StatusOr<Batch> batch = Build(position);
      lock.lock();
      ready.emplace(position, std::move(batch));
      cv.notify_all();
    }
  }

  void Start() {
    stop = false;
    for (int i = 0; i < options.num_threads; ++i) workers.emplace_back([this] { Work(); });
  }

  void Stop() {
    {
      std::lock_guard<std::mutex> lock(mu);
      stop = true;
    }
    cv.notify_all();
    for (auto& t : workers) t.join();
    workers.clear();
  }
};

Loader::Loader(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Loader::~Loader() { impl_->Stop(); }

absl::StatusOr<std::unique_ptr<Loader>> Loader::Create(const Dataset& dataset, std::vector<Window> samples,
                                                       LoaderOptions options) {
  if (options.batch_size < 1 || options.num_threads < 1 || options.prefetch_batches < 1) {
    return absl::InvalidArgumentError(absl::StrCat("loader: batch_size ", options.batch_size, ", num_threads ",
                                                   options.num_threads, " and prefetch_batches ",
                                                   options.prefetch_batches, " must all be >= 1"));
  }
  if (options.window.num_frames < 1 || options.window.delta < 1) {
    return absl::InvalidArgumentError(absl::StrCat("loader: window num_frames ", options.window.num_frames,
                                                   " and delta ", options.window.delta, " must be >= 1"));
  }
  auto impl = std::make_unique<Impl>();
  impl->dataset = &dataset;
  const DatasetSchema& schema = dataset.schema();
  impl->width = options.out_width > 0 ? options.out_width : schema.width;
  impl->height = options.out_height > 0 ? options.out_height : schema.height;
  for (const std::string& name : options.sensors) {
    ASSIGN_OR_RETURN(const int c, dataset.SensorIndex(name));
    impl->sensor_columns.push_back(c);
  }
  ASSIGN_OR_RETURN(impl->throttle, dataset.SensorIndex("throttle"));
  ASSIGN_OR_RETURN(impl->steer, dataset.SensorIndex("steer"));
  ASSIGN_OR_RETURN(impl->brake, dataset.SensorIndex("brake"));
  for (size_t i = 0; i < samples.size(); ++i) {
    const Window& w = samples[i];
    const int64_t last = FrameStep(w, options.window, options.window.num_frames - 1);
    if (w.log < 0 || w.log >= dataset.num_logs() || w.camera < 0 ||
        w.camera >= static_cast<int>(schema.cameras.size()) || w.first_step < 0 ||
        last >= dataset.log(w.log).num_steps) {
      return absl::InvalidArgumentError(absl::StrCat("loader: sample ", i, " (log ", w.log, ", camera ", w.camera,
                                                     ", steps ", w.first_step, "..", last,
                                                     ") is not inside the dataset ", dataset.dir()));
    }
  }
  impl->samples = std::move(samples);
  impl->options = std::move(options);
  if (impl->BatchesPerEpoch() == 0) {
    return absl::InvalidArgumentError(absl::StrCat("loader: ", impl->samples.size(), " samples give no batch of ",
                                                   impl->options.batch_size));
  }
  const size_t floats = static_cast<size_t>(impl->options.batch_size) * impl->options.window.num_frames *
                        impl->width * impl->height;
  impl->pool = std::make_shared<BufferPool>(floats, impl->options.prefetch_batches + impl->options.num_threads + 2);
  impl->Start();
  return std::unique_ptr<Loader>(new Loader(std::move(impl)));
}

absl::StatusOr<Batch> Loader::Next() {
  Impl& m = *impl_;
  std::unique_lock<std::mutex> lock(m.mu);
  m.cv.wait(lock, [&] { return m.ready.count(m.next) > 0; });
  auto node = m.ready.extract(m.next);
  ++m.next;
  m.cv.notify_all();
  return std::move(node.mapped());
}

int64_t Loader::position() const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  return impl_->next;
}

absl::Status Loader::Seek(int64_t position) {
  if (position < 0) return absl::InvalidArgumentError(absl::StrCat("loader: Seek(", position, ") < 0"));
  impl_->Stop();
  impl_->ready.clear();
  impl_->next = impl_->claim = position;
  impl_->Start();
  return absl::OkStatus();
}

int64_t Loader::batches_per_epoch() const { return impl_->BatchesPerEpoch(); }
int64_t Loader::num_samples() const { return static_cast<int64_t>(impl_->samples.size()); }
int Loader::out_width() const { return impl_->width; }
int Loader::out_height() const { return impl_->height; }

}  // namespace carnet::data
